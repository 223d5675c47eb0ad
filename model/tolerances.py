r"""ISO 1328-1:2013 flank tolerance classes, and single pitch deviations drawn within one.

The standard gives each tolerance in micrometres from the reference diameter d and the normal
module m_n in millimetres, for the flank tolerance class A (1 finest to 11), with a step of sqrt 2
between neighbouring classes (its Section 5.2.2 and Formula (5)):

    f_pT = (0.001 d + 0.4 m_n + 5) sqrt(2)^(A - 5)   [um]   single pitch tolerance,

rounded (5.2.3) to 1 um above 10 um, to 0.5 um from 5 to 10 um and to 0.1 um below 5 um.

**The draw** (:func:`pitch_deviations`): the single pitch deviations of the z teeth are
f_p,i = f_pT (u_i - mean(u)) / max(1, max_i |u_i - mean(u)|), with u_i independent and uniform on
[-1, 1] from ``numpy.random.default_rng(seed)``. Centring closes the pitches around the revolution
(sum f_p,i = 0, as the actual pitches must add up to the circumference), and the rescaling, applied
only when the centring pushed a value past f_pT, keeps every deviation within the class.

**Along the line of action** (:func:`flank_deviations_from_pitch`): pitch deviations are measured
on the reference circle in the transverse plane, and a flank's position along the line of action
is on the base circle, p_b = p cos(alpha_n). Tooth i stands behind its nominal place by the
cumulative pitch deviation F_p,i = f_p,1 + ... + f_p,i (F_p,0 = 0: tooth 0 is the reference), so
its drive flank closes later by e_i = F_p,i cos(alpha_n), the sign of ``GearBody.flank_deviations``
(positive: material missing).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "TOLERANCE_CLASSES",
    "single_pitch_tolerance",
    "pitch_deviations",
    "flank_deviations_from_pitch",
    "body_flank_deviations",
]

TOLERANCE_CLASSES = range(1, 12)


def _round_iso1328(value_um: float) -> float:
    """The rounding of ISO 1328-1:2013, 5.2.3 [um]."""
    if value_um > 10.0:
        return float(round(value_um))
    if value_um >= 5.0:
        return round(value_um * 2.0) / 2.0
    return round(value_um, 1)


def single_pitch_tolerance(reference_diameter: float, module: float, tolerance_class: int) -> float:
    """f_pT [m] of ISO 1328-1:2013 Formula (5), rounded as 5.2.3 says (module docstring).

    Parameters
    ----------
    reference_diameter, module : float
        d = m_n z and m_n [m].
    tolerance_class : int
        Flank tolerance class A, 1 to 11.

    >>> single_pitch_tolerance(0.15, 0.003, 5), single_pitch_tolerance(0.15, 0.003, 6)  # B-1.37's pinion
    (6.5e-06, 9e-06)
    """
    if tolerance_class not in TOLERANCE_CLASSES:
        raise ValueError(f"tolerance_class must be an integer in [1, 11] (got {tolerance_class!r})")
    d, m = reference_diameter * 1e3, module * 1e3
    value = (0.001 * d + 0.4 * m + 5.0) * math.sqrt(2.0) ** (tolerance_class - 5)
    return _round_iso1328(value) * 1e-6


def pitch_deviations(teeth: int, tolerance: float, seed: int) -> np.ndarray:
    """Single pitch deviations f_p,i [m] of ``teeth`` teeth within +-``tolerance`` [m], closing to
    zero around the revolution (module docstring); the same ``seed`` gives the same teeth."""
    u = np.random.default_rng(seed).uniform(-1.0, 1.0, teeth)
    u = u - u.mean()
    return tolerance * u / max(1.0, float(np.max(np.abs(u))))


def flank_deviations_from_pitch(pitch: np.ndarray, pressure_angle: float) -> np.ndarray:
    """e_i [m] along the line of action of teeth whose single pitch deviations are ``pitch``
    (f_p,i is the pitch from tooth i - 1 to tooth i; module docstring): F_p,i cos(alpha_n)."""
    cumulative = np.concatenate([[0.0], np.cumsum(np.asarray(pitch, dtype=float)[1:])])
    return cumulative * math.cos(pressure_angle)


def body_flank_deviations(pair, body) -> np.ndarray:
    """The per-tooth deviations e_i [m] of ``body`` (``pair.pinion`` or ``pair.gear``): its
    ``flank_deviations`` as given, or drawn for its ``tolerance_class`` with its ``deviation_seed``
    (d = m_n z), or zeros for ideal teeth."""
    if body.flank_deviations:
        return np.asarray(body.flank_deviations, dtype=float)
    if body.tolerance_class is None:
        return np.zeros(body.teeth)
    tolerance = single_pitch_tolerance(pair.module * body.teeth, pair.module, body.tolerance_class)
    return flank_deviations_from_pitch(
        pitch_deviations(body.teeth, tolerance, body.deviation_seed), pair.pressure_angle
    )
