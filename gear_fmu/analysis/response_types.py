"""What a frequency response is asked for and what it gives: its settings, the periodic orbits, the
special points among them, and the whole result (:mod:`gear_fmu.analysis.response` computes them).

Every quantity is in SI units: q [m], dq/dt [m/s], frequencies [Hz]; a result's ``to_dict`` is its
JSON form (``gear-fmu response --json``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["ResponseSettings", "Orbit", "SpecialPoint", "ResponseResult", "least_on_orbit"]


def least_on_orbit(values: np.ndarray) -> float:
    """The least value of a smooth periodic record over its period [the record's unit]: its least
    sample refined by the parabola through it and its two neighbours (the record wraps round).

    With N equal samples per cycle the least sample misses the minimum of a harmonic A cos x by up to
    A (1 - cos(pi / N)) (2 % of A at N = 16). The parabola's vertex, b - (a - c)^2 / (8 (a - 2 b + c))
    for the samples a, b, c, misses it by A (delta^2 s^2 - delta^4) / 8 to leading order, with s =
    2 pi / N the spacing and delta the minimum's offset from the middle sample; at most
    (3/8) A (pi / N)^4, at delta = s / 2 (5.6e-4 of A at N = 16, 1.4e-7 at N = 128). Where the three
    samples do not curve upwards (a kink, a flat record) the least sample is returned as it is.
    """
    values = np.asarray(values, dtype=float)
    i = int(np.argmin(values))
    a, b, c = float(values[i - 1]), float(values[i]), float(values[(i + 1) % len(values)])
    curvature = a - 2.0 * b + c
    if not curvature > 0.0:
        return b
    return min(b, b - (a - c) ** 2 / (8.0 * curvature))


@dataclass(frozen=True)
class ResponseSettings:
    """Settings of a continuation.

    Attributes
    ----------
    fmin, fmax : float
        Mesh-frequency range [Hz], 0 < fmin < fmax; the continuation starts at fmin and ends where
        the branch leaves the range.
    cycles : int
        Mesh cycles per period of the orbits (1; 2 for period-doubled orbits). A hunting-period
        FMU multiplies it by its L cycles.
    samples_per_cycle : int
        Samples of q per mesh cycle for the harmonics (8 to 1024).
    contact_samples_per_cycle : int
        Samples per mesh cycle of the record the contact margins and flags come from (8 to 4096;
        a second record of the orbit where it exceeds ``samples_per_cycle``). On B-1.37 at
        170 N.m the first contact loss is at 2594.73 Hz (1024 samples); the least sample of 16 put it
        at 2598.4 Hz and the parabola through it at 2596.2 Hz, the parabola on 128 (the default) at
        2594.7 Hz (``tests/test_response.py``).
    step, min_step, max_step : float
        Arclength steps in the scaled unknowns (the initial step, and its bounds).
    tolerance : float
        Newton converges when the scaled correction is below it.
    max_points : int
        At most this many orbits.
    """

    fmin: float = 500.0
    fmax: float = 3500.0
    cycles: int = 1
    samples_per_cycle: int = 16
    contact_samples_per_cycle: int = 128
    step: float = 0.01
    min_step: float = 1e-5
    max_step: float = 0.05
    tolerance: float = 1e-9
    max_points: int = 5000

    def __post_init__(self):
        if not (math.isfinite(self.fmin) and math.isfinite(self.fmax) and 0.0 < self.fmin < self.fmax):
            raise ValueError(f"need 0 < fmin < fmax (got fmin = {self.fmin} Hz, fmax = {self.fmax} Hz)")
        if not (isinstance(self.cycles, int) and 1 <= self.cycles <= 64):
            raise ValueError(f"cycles must be an integer in [1, 64] (got {self.cycles!r})")
        if not 8 <= self.samples_per_cycle <= 1024:
            raise ValueError(f"samples_per_cycle must be in [8, 1024] (got {self.samples_per_cycle})")
        if not 8 <= self.contact_samples_per_cycle <= 4096:
            raise ValueError(f"contact_samples_per_cycle must be in [8, 4096] (got {self.contact_samples_per_cycle})")
        if not (0.0 < self.min_step <= self.step <= self.max_step <= 1.0):
            raise ValueError(
                f"need 0 < min_step <= step <= max_step <= 1 (got {self.min_step}, {self.step}, {self.max_step})"
            )
        if not (1e-14 <= self.tolerance <= 1e-3):
            raise ValueError(f"tolerance must be in [1e-14, 1e-3] (got {self.tolerance})")
        if not 2 <= self.max_points <= 100_000:
            raise ValueError(f"max_points must be in [2, 100000] (got {self.max_points})")


@dataclass(frozen=True)
class Orbit:
    """One periodic orbit: its start state at x = 0 and what it looks like (SI units). In the JSON of
    ``gear-fmu response --json`` the orbits of a branch are columns under the same names (``stable``
    and ``arms`` included; ``multipliers`` as [re, im] pairs).

    Attributes
    ----------
    mesh_frequency : float
        f_m [Hz].
    dte, dte_rate : float
        q [m] and dq/dt [m/s] at the mesh phase x = 0: the orbit's start state.
    multipliers : tuple of complex
        The Floquet multipliers, the eigenvalues of the monodromy matrix, the larger modulus first.
    amplitudes : tuple of float
        A_1, A_2, A_3 [m], mesh orders 1-3 over the orbit's period.
    mean_dte : float
        The mean of q [m].
    rms : float
        The plain rms of q - mean [m].
    separation : bool
        The teeth apart somewhere on the orbit: a sample apart, or ``contact_margin`` < 0.
    back_contact : bool
        The back flank in contact somewhere: a sample on it, or ``back_margin`` > 0.
    contact_margin : float
        min (u - b) over the orbit [m], u = q - epsilon (< 0: the drive flank let go), from the
        contact record refined by :func:`least_on_orbit`.
    cycles : int
        Mesh cycles per period of the orbit (2 for a period-doubled one).
    subharmonic : float
        The amplitude of q at f_m / 2 [m] (0 unless ``cycles`` is even).
    back_margin : float
        max (-u - b) over the orbit [m] (> 0: the back flank touches).
    """

    mesh_frequency: float  # [Hz]
    dte: float  # q at x = 0 [m]
    dte_rate: float  # dq/dt at x = 0 [m/s]
    multipliers: tuple[complex, complex]  # Floquet multipliers
    amplitudes: tuple[float, float, float]  # A_1, A_2, A_3 [m]
    mean_dte: float  # [m]
    rms: float  # [m], the plain rms of q - mean
    separation: bool  # teeth apart somewhere on the orbit: at a sample, or contact_margin < 0
    back_contact: bool  # back flank in contact somewhere: at a sample, or back_margin > 0
    contact_margin: float  # min over the orbit of u - b [m] (< 0: the drive flank let go), see least_on_orbit
    cycles: int = 1  # mesh cycles per period of the orbit
    subharmonic: float = 0.0  # amplitude of q at f_m / 2 [m] (period-doubled orbits; 0 for cycles = 1)
    back_margin: float = -math.inf  # max over the orbit of -u - b [m] (> 0: the back flank touches)

    @property
    def arms(self) -> float:
        """A_rms = sqrt(A_1^2 + A_2^2 + A_3^2) [m] (Section 5.2)."""
        return math.sqrt(sum(a * a for a in self.amplitudes))

    @property
    def arms_with_subharmonic(self) -> float:
        """sqrt(A_rms^2 + A_1/2^2) [m]: A_rms with the f_m / 2 order of a period-doubled orbit."""
        return math.sqrt(self.arms**2 + self.subharmonic**2)

    @property
    def stable(self) -> bool:
        """Every Floquet multiplier inside the unit circle."""
        return max(abs(m) for m in self.multipliers) < 1.0

    def to_dict(self) -> dict:
        return {
            "mesh_frequency": self.mesh_frequency,
            "arms": self.arms,
            "amplitudes": list(self.amplitudes),
            "mean_dte": self.mean_dte,
            "rms": self.rms,
            "stable": self.stable,
            "multipliers": [[m.real, m.imag] for m in self.multipliers],
            "separation": self.separation,
            "back_contact": self.back_contact,
            "contact_margin": self.contact_margin,
            "back_margin": self.back_margin,
            "cycles": self.cycles,
            "subharmonic": self.subharmonic,
            "dte": self.dte,
            "dte_rate": self.dte_rate,
        }


@dataclass(frozen=True)
class SpecialPoint:
    """A special point of a branch: the orbit located there is ``orbits[index]`` of the result,
    between the two orbits whose indicator had opposite signs. The JSON has the same names.

    Attributes
    ----------
    kind : str
        "fold" (df_m/ds = 0), "period-doubling" (a multiplier at -1), "torus" (a complex pair on the
        unit circle), "grazing" (min(u - b) = 0: the drive flank's first contact loss) or
        "back-contact" (max(-u - b) = 0: the back flank starts or stops touching).
    mesh_frequency : float
        f_m of the located orbit [Hz].
    arms : float
        Its A_rms [m].
    index : int
        Its position in ``ResponseResult.orbits``.
    """

    kind: str  # "fold", "period-doubling", "torus", "grazing" or "back-contact"
    mesh_frequency: float  # [Hz]
    arms: float  # [m], interpolated
    index: int

    def to_dict(self) -> dict:
        return {"kind": self.kind, "mesh_frequency": self.mesh_frequency, "arms": self.arms, "index": self.index}


@dataclass
class ResponseResult:
    """A continuation of one pair at one torque; ``to_dict`` is the JSON of ``gear-fmu response
    --json``, under the same names except where said.

    Attributes
    ----------
    pair : str
        The pair's name.
    torque : float
        Pinion torque T [N m].
    etc : bool
        With extended tooth contact.
    natural_frequency : float
        f_n [Hz] at the torque.
    settings : ResponseSettings
        What the continuation was asked for.
    via : str
        "direct" or "fmu".
    orbits : list of Orbit
        Every orbit in arclength order, the special points' orbits among them; the JSON has them
        as ``branches`` instead (:meth:`branches`: runs of one stability, each ``stable`` with the
        orbits' columns).
    special_points : list of SpecialPoint
        Folds, period doublings, tori, grazing and back-contact points (``special_points``).
    integrated_cycles : int
        Mesh cycles the period maps integrated.
    elapsed_seconds : float
        Wall time [s].
    stopped : str
        Why the continuation ended.
    """

    pair: str
    torque: float
    etc: bool
    natural_frequency: float
    settings: ResponseSettings
    via: str
    orbits: list[Orbit] = field(default_factory=list)
    special_points: list[SpecialPoint] = field(default_factory=list)
    integrated_cycles: int = 0  # mesh cycles the period maps integrated
    elapsed_seconds: float = 0.0
    stopped: str = ""  # why the continuation ended

    def branches(self) -> list[dict]:
        """The orbits split where stability changes: [{"stable", "orbits"}] in arclength order (the
        two ends of a change share no orbit)."""
        out: list[dict] = []
        for orbit in self.orbits:
            if not out or out[-1]["stable"] != orbit.stable:
                out.append({"stable": orbit.stable, "orbits": []})
            out[-1]["orbits"].append(orbit)
        return out

    def folds(self) -> list[float]:
        """The fold frequencies [Hz], in arclength order."""
        return [p.mesh_frequency for p in self.special_points if p.kind == "fold"]

    def to_dict(self) -> dict:
        return {
            "pair": self.pair,
            "torque": self.torque,
            "etc": self.etc,
            "natural_frequency": self.natural_frequency,
            "via": self.via,
            "settings": {k: getattr(self.settings, k) for k in self.settings.__dataclass_fields__},
            "branches": [{"stable": b["stable"], **_columns(b["orbits"])} for b in self.branches()],
            "special_points": [p.to_dict() for p in self.special_points],
            "integrated_cycles": self.integrated_cycles,
            "elapsed_seconds": self.elapsed_seconds,
            "stopped": self.stopped,
        }


def _columns(orbits: list[Orbit]) -> dict:
    rows = [o.to_dict() for o in orbits]
    return {key: [r[key] for r in rows] for key in rows[0] if key != "stable"}
