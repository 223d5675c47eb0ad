r"""Profile modification: tip and root relief of each body as a gap along the line of action.

Notation of ISO 21771 (Section 4.2, profile modifications): the tip relief C_a starts at the
diameter d_Ca and reaches its amount at the tip circle d_a; the root relief C_f starts at d_Cf and
grows towards the root. Both are material removed normal to the involute, that is along the line of
action, so they add directly to the unloaded normal gap of the tooth pair they belong to.

Along the flank, the natural coordinate is the roll length s = sqrt(r^2 - R_b^2) = R_b tan(alpha_r),
the distance of the contact from the base-circle tangency point on the line of action. Over the
relieved length the amount grows with the fraction of that length covered, raised to the power e
(1 linear, 2 parabolic):

    tip:   C(s) = C_a ((s - s_Ca) / (s_a - s_Ca))^e          for s > s_Ca,
    root:  C(s) = C_f ((s_Cf - s) / (s_Cf - s_N))^e          for s < s_Cf,

with s_a the roll length of the tip circle and s_N that of the start of the active profile (the
lowest point the mating tip reaches on the theoretical path). ISO 21771 references C_f to the
root form diameter; the active profile is used here because the fillet below it never meets the
mate on the theoretical path. Below s_N, where only the mating tip corner can touch in extended
contact, the same polynomial continues. Above the tip circle s is held at s_a: the contact there is
the body's own tip corner, which carries the full C_a.

Pinion tip relief and gear root relief act on the recess side (the end of contact), gear tip
relief and pinion root relief on the approach side. Where a relieved pair really touches, and so
its gap, is :mod:`model.flank_contact`: the smallest distance between the modified profiles. The
first-order rule of earlier versions, the sum of both reliefs at the conjugate point (kept as
``ModelOptions(relief_contact="conjugate")``), overstates a steep relief's gap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .geometry import BodyGeometry, MeshGeometry
from .pair import GearBody, GearPair

__all__ = [
    "Relief",
    "RELIEF_SHAPES",
    "body_relief",
    "pair_reliefs",
    "active_start_diameters",
    "highest_single_contact_diameters",
    "relief_at",
    "relief_breaks",
    "roll_length",
]

RELIEF_SHAPES = {"linear": 1, "parabolic": 2}


@dataclass(frozen=True)
class Relief:
    """One body's profile modification as a function of the roll length (all lengths in m)."""

    tip_amount: float = 0.0  # C_a
    tip_start: float = 0.0  # s_Ca
    tip_end: float = 1.0  # s_a
    tip_exponent: int = 1
    root_amount: float = 0.0  # C_f
    root_start: float = 0.0  # s_Cf
    root_end: float = 0.0  # s_N
    root_exponent: int = 1

    @property
    def active(self) -> bool:
        return self.tip_amount > 0.0 or self.root_amount > 0.0


def roll_length(base_radius: float, radius) -> np.ndarray:
    """Roll length s = sqrt(r^2 - R_b^2) [m] of the involute point at radius r (0 inside the base circle)."""
    r = np.asarray(radius, dtype=float)
    return np.sqrt(np.maximum(r * r - base_radius**2, 0.0))


def relief_at(relief: Relief, s) -> np.ndarray:
    """Material removed [m] at roll length ``s`` [m] (module docstring)."""
    s = np.asarray(s, dtype=float)
    out = np.zeros_like(s)
    if relief.tip_amount > 0.0:
        frac = (np.minimum(s, relief.tip_end) - relief.tip_start) / (relief.tip_end - relief.tip_start)
        out = out + relief.tip_amount * np.maximum(frac, 0.0) ** relief.tip_exponent
    if relief.root_amount > 0.0:
        frac = (relief.root_start - np.maximum(s, 0.0)) / (relief.root_start - relief.root_end)
        out = out + relief.root_amount * np.maximum(frac, 0.0) ** relief.root_exponent
    return out


def relief_breaks(relief: Relief) -> tuple[float, ...]:
    """Roll lengths [m] where a linear relief starts: corners of the modified profile (the slope
    jumps there), so a flank's closest point to the mate may sit exactly on one."""
    out = []
    if relief.tip_amount > 0.0 and relief.tip_exponent == 1:
        out.append(relief.tip_start)
    if relief.root_amount > 0.0 and relief.root_exponent == 1:
        out.append(relief.root_start)
    return tuple(out)


def _required(diameter: float | None) -> float:
    """A relief's start diameter [m], which model.validation requires with every amount."""
    if diameter is None:
        raise ValueError("a relief amount needs its start diameter")
    return diameter


def body_relief(body: GearBody, geom: BodyGeometry, active_start_roll: float) -> Relief:
    """The :class:`Relief` of one body.

    Parameters
    ----------
    body : GearBody
        Supplies C_a, d_Ca, C_f, d_Cf and the shapes.
    geom : BodyGeometry
        Base and tip radii.
    active_start_roll : float
        Roll angle tan(alpha) of the start of the active profile on this body [rad].
    """
    rb = geom.base_radius
    kw: dict = {}
    if body.tip_relief > 0.0:
        kw.update(
            tip_amount=body.tip_relief,
            tip_start=float(roll_length(rb, _required(body.tip_relief_start_diameter) / 2)),
            tip_end=float(roll_length(rb, geom.tip_radius)),
            tip_exponent=RELIEF_SHAPES[body.tip_relief_shape],
        )
    if body.root_relief > 0.0:
        kw.update(
            root_amount=body.root_relief,
            root_start=float(roll_length(rb, _required(body.root_relief_start_diameter) / 2)),
            root_end=rb * active_start_roll,
            root_exponent=RELIEF_SHAPES[body.root_relief_shape],
        )
    return Relief(**kw)


def active_start_diameters(mesh: MeshGeometry) -> tuple[float, float]:
    """Diameters [m] of the start of the active profile (SAP) on the pinion and on the gear."""
    dp = 2 * mesh.pinion.base_radius * math.hypot(1.0, mesh.start_roll_pinion)
    dg = 2 * mesh.gear.base_radius * math.hypot(1.0, mesh.start_roll_gear_end)
    return dp, dg


def pair_reliefs(pair: GearPair, mesh: MeshGeometry) -> tuple[Relief, Relief]:
    """Reliefs of the pinion and of the gear of a pair."""
    return (
        body_relief(pair.pinion, mesh.pinion, mesh.start_roll_pinion),
        body_relief(pair.gear, mesh.gear, mesh.start_roll_gear_end),
    )


def highest_single_contact_diameters(mesh: MeshGeometry) -> tuple[float, float]:
    """Diameters [m] of the highest point of single-tooth contact (HPSTC) on the pinion and the gear.

    On the theoretical path a body's tooth touches first at the start of its active profile
    (roll length s_N) and is alone from one base pitch p_b = 2 pi R_b / z later: the HPSTC roll
    length is s_N + p_b (as long as the contact ratio is below 2). A "long" tip relief starts there.
    """
    out = []
    for body, start_roll in ((mesh.pinion, mesh.start_roll_pinion), (mesh.gear, mesh.start_roll_gear_end)):
        s = body.base_radius * start_roll + 2 * math.pi * body.base_radius / body.teeth
        out.append(2 * math.hypot(body.base_radius, s))
    return out[0], out[1]
