"""Involute geometry of a standard spur pair: radii, tooth angles, mesh-cycle bounds, contact ratio.

Conventions (Zheng et al. 2022, Section 2.2 and Appendix C):

* The mesh position alpha is the action angle of pinion tooth 1, alpha = alpha_F1,p. One mesh cycle
  is R0 = [beta1, beta4], of length 2 pi / z_p. Tooth pair 1 is at the pitch point at beta1 and
  moves towards the pinion tip; tooth pair 2 (the next pinion tooth, one pitch behind) has the
  action angle alpha - 2 pi / z_p.
* The action angle of a contact at pressure angle alpha_k is alpha_F = tan(alpha_k) - theta_b. The
  product ``roll = tan(alpha_k)`` is the roll angle: the distance of the contact from the body's
  base-circle tangency point on the line of action, divided by the base radius.
* On the common line of action the roll lengths add up:
  R_bp roll_p + R_bg roll_g = (R_bp + R_bg) tan(alpha_n).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .pair import GearBody, GearPair

__all__ = [
    "BodyGeometry",
    "MeshGeometry",
    "body_geometry",
    "mesh_geometry",
    "inv",
    "fillet_half_angle",
    "undercut_limit",
    "rolls_at",
    "action_angle",
    "moment_arm",
    "body_inertia",
    "equivalent_mass",
]


def inv(x):
    """Involute function inv(x) = tan x - x [rad]."""
    return np.tan(x) - x


@dataclass(frozen=True)
class BodyGeometry:
    """Radii [m] and tooth angles [rad] of one gear body."""

    teeth: int
    pitch_radius: float
    base_radius: float
    tip_radius: float
    root_radius: float
    tip_pressure_angle: float
    base_half_angle: float  # theta_b = pi/(2 z) + inv(alpha_n)
    tip_half_angle: float  # theta_b - inv(alpha_a); <= 0 means a pointed tooth
    fillet_half_angle: float  # theta_f, half tooth angle at the root circle (junction arc)
    bore_radius: float

    @property
    def root_to_bore_ratio(self) -> float:
        """h = R_f / R_int, the ring ratio of the fillet foundation."""
        return self.root_radius / self.bore_radius

    @property
    def junction_arc(self) -> float:
        """S_f = 2 theta_f R_f [m], arc length of the tooth-foundation junction."""
        return 2.0 * self.fillet_half_angle * self.root_radius


def undercut_limit(pair: GearPair) -> float:
    """Height [m] below the pitch line of the lowest point of the generating rack's straight flank.

    A standard gear is undercut when R_p sin^2(alpha_n) is smaller than this height. With
    c* = 0.25 and rho* = 0.38 it is 1.0 m, the classical z_min = 2 / sin^2(alpha_n) = 17.1 at 20 deg.
    """
    return pair.module * ((1.0 + pair.tip_clearance) - pair.rack_tip_radius * (1.0 - math.sin(pair.pressure_angle)))


def fillet_half_angle(pair: GearPair, teeth: int) -> float:
    """Half tooth angle theta_f [rad] at the root circle, from the generating rack.

    The tooth-foundation junction is taken as the arc of the root circle between the two points where
    the trochoidal fillets meet the root circle. A standard rack of addendum (1 + c*) m and tip
    radius rho* m cuts a bottom land equal to its tip flat,
    w = pi m / 2 - 2 (1 + c*) m tan(alpha_n) - 2 rho* m tan(pi/4 - alpha_n / 2)  (>= 0),
    and, because the rack rolls on the pitch circle, that flat spans the angle w / R_p on the gear.
    The tooth therefore meets the root circle over 2 theta_f = 2 pi / z - w / R_p.

    The paper leaves the fillet undefined (MODEL.md section 2); this definition is a parameter of
    the pair (``fillet_half_angle`` of a body overrides it).
    """
    m, a = pair.module, pair.pressure_angle
    flat = math.pi * m / 2 - 2 * (1 + pair.tip_clearance) * m * math.tan(a)
    flat -= 2 * pair.rack_tip_radius * m * math.tan(math.pi / 4 - a / 2)
    flat = max(flat, 0.0)
    return math.pi / teeth - flat / (m * teeth)


def body_geometry(pair: GearPair, body: GearBody) -> BodyGeometry:
    """Radii and tooth angles of one body (MODEL.md section 2)."""
    m, a = pair.module, pair.pressure_angle
    rp = m * body.teeth / 2.0
    rb = rp * math.cos(a)
    ra = rp + body.addendum * m
    rf = rp - (1.0 + pair.tip_clearance) * m
    alpha_a = math.acos(rb / ra)
    theta_b = math.pi / (2 * body.teeth) + float(inv(a))
    theta_f = body.fillet_half_angle if body.fillet_half_angle is not None else fillet_half_angle(pair, body.teeth)
    return BodyGeometry(
        teeth=body.teeth,
        pitch_radius=rp,
        base_radius=rb,
        tip_radius=ra,
        root_radius=rf,
        tip_pressure_angle=alpha_a,
        base_half_angle=theta_b,
        tip_half_angle=theta_b - float(inv(alpha_a)),
        fillet_half_angle=theta_f,
        bore_radius=body.bore_radius,
    )


@dataclass(frozen=True)
class MeshGeometry:
    """Mesh-cycle bounds and contact ratio of a pair (Appendix C, Eq. 2.23)."""

    pinion: BodyGeometry
    gear: BodyGeometry
    pressure_angle: float
    centre_distance: float
    beta1: float
    beta2: float
    beta3: float
    beta4: float
    start_roll_pinion: float  # roll angle of the pinion at the start of active profile (gear tip)
    start_roll_gear_end: float  # roll angle of the gear where the pinion tip leaves

    @property
    def cycle(self) -> float:
        """Length of the mesh cycle ||R0|| = beta4 - beta1 = 2 pi / z_p [rad]."""
        return self.beta4 - self.beta1

    @property
    def contact_ratio(self) -> float:
        """Involute contact ratio eps* = 1 + (beta3 - beta2) / ||R0|| (Eq. 2.23)."""
        return 1.0 + (self.beta3 - self.beta2) / self.cycle

    @property
    def pinion_tooth_range(self) -> tuple[float, float]:
        """Action angles of a pinion tooth at the start and end of theoretical contact [rad]."""
        return self.beta2 - self.cycle, self.beta3


def mesh_geometry(pair: GearPair) -> MeshGeometry:
    """Involute mesh geometry on the standard centre distance (Appendix C, Eq. C.1)."""
    gp = body_geometry(pair, pair.pinion)
    gg = body_geometry(pair, pair.gear)
    a = pair.pressure_angle
    zp = pair.pinion.teeth
    ratio = gg.base_radius / gp.base_radius
    beta1 = a - math.pi / (2 * zp)
    beta2 = (1 + ratio) * math.tan(a) - ratio * math.tan(gg.tip_pressure_angle) - gp.base_half_angle + 2 * math.pi / zp
    beta3 = gp.tip_pressure_angle - math.pi / (2 * zp) + float(inv(gp.tip_pressure_angle)) - float(inv(a))
    beta4 = a + 3 * math.pi / (2 * zp)
    start_roll_pinion = beta2 - 2 * math.pi / zp + gp.base_half_angle
    end_roll_pinion = beta3 + gp.base_half_angle
    end_roll_gear = (
        (gp.base_radius + gg.base_radius) * math.tan(a) - gp.base_radius * end_roll_pinion
    ) / gg.base_radius
    return MeshGeometry(
        pinion=gp,
        gear=gg,
        pressure_angle=a,
        centre_distance=gp.pitch_radius + gg.pitch_radius,
        beta1=beta1,
        beta2=beta2,
        beta3=beta3,
        beta4=beta4,
        start_roll_pinion=start_roll_pinion,
        start_roll_gear_end=end_roll_gear,
    )


def rolls_at(mesh: MeshGeometry, pinion_action_angle):
    """Roll angles (tan of the pressure angle) of the pinion and gear at one contact.

    Parameters
    ----------
    pinion_action_angle : array_like
        Action angle alpha_F,p of the pinion tooth [rad].

    Returns
    -------
    roll_pinion, roll_gear : ndarray
        tan(alpha_k,p) and tan(alpha_k,g) from R_bp roll_p + R_bg roll_g = (R_bp + R_bg) tan(alpha_n).
    """
    rbp, rbg = mesh.pinion.base_radius, mesh.gear.base_radius
    roll_p = np.asarray(pinion_action_angle, dtype=float) + mesh.pinion.base_half_angle
    roll_g = ((rbp + rbg) * math.tan(mesh.pressure_angle) - rbp * roll_p) / rbg
    return roll_p, roll_g


def action_angle(body: BodyGeometry, roll):
    """Action angle alpha_F = tan(alpha_k) - theta_b [rad] of a contact with roll angle ``roll``."""
    return np.asarray(roll, dtype=float) - body.base_half_angle


def moment_arm(body: BodyGeometry, alpha_f):
    """Moment arm u_F = R_b / cos(alpha_F) - R_f [m].

    The height above the root circle at which the line of action crosses the tooth centre line
    (MODEL.md section 2).
    """
    return body.base_radius / np.cos(alpha_f) - body.root_radius


def body_inertia(body: BodyGeometry, density: float, face_width: float) -> float:
    """Polar moment of inertia J [kg m^2] of a gear body about its axis.

    Solid annulus from the bore R_int to the root circle R_f, plus the toothed ring R_f..R_a counted
    as half filled (teeth and spaces are about equally wide): J = pi rho L / 2 [(R_f^4 - R_int^4) +
    (R_a^4 - R_f^4) / 2]. The paper gives only the density (Table E.1), not its inertia model.
    """
    rf, ra, ri = body.root_radius, body.tip_radius, body.bore_radius
    return math.pi * density * face_width / 2 * ((rf**4 - ri**4) + 0.5 * (ra**4 - rf**4))


def equivalent_mass(mesh: MeshGeometry, density: float, face_width: float) -> float:
    """m_e = J_p J_g / (J_g R_bp^2 + J_p R_bg^2) [kg] of a meshing pair (Eq. 3.7).

    Parameters
    ----------
    mesh : MeshGeometry
    density : float
        Material density rho [kg/m^3].
    face_width : float
        Face width L [m].
    """
    jp = body_inertia(mesh.pinion, density, face_width)
    jg = body_inertia(mesh.gear, density, face_width)
    return jp * jg / (jg * mesh.pinion.base_radius**2 + jp * mesh.gear.base_radius**2)
