"""Stepped frequency sweeps of the gear-mesh FMU (Zheng et al. 2022, Sections 4.1, 5.2 and 6.2).

The mesh frequency is stepped from fmin to fmax (up) and back (down) by changing the FMU's
``gear_speed`` input, fm = z_g omega_g / (2 pi). The state carries over from one frequency to the
next (no re-initialisation), which is what makes the jump and the hysteresis near resonance
visible. At each frequency:

1. a transient of ``transient_cycles`` mesh cycles, one communication step per cycle (the FMU
   sub-steps internally, so the step size does not change the trajectory);
2. ``recorded_cycles`` whole cycles with ``samples_per_cycle`` communication steps each, sampling
   the DTE q and the contact state;
3. the amplitudes A_1..A_3 of the mesh harmonics of q by an exact DFT over those whole cycles,
   A_rms = sqrt(A_1^2 + A_2^2 + A_3^2) (Section 5.2), the plain rms of the oscillating part of q,
   and flags for tooth separation and back-flank contact.

Two paths drive the same slave code and kernel:

* ``via="fmu"`` (default): the built FMU through fmpy's FMI 2.0 API, the validation path;
* ``via="direct"``: the FMU's slave class instantiated in this process with the same tables,
  without the FMI layer, for speed: each frequency point (transient and recorded cycles) is one
  call of the kernel's ``sweep_point``, the same kernel steps as the FMU path, bit for bit.

Defaults (``SweepSettings``): 600 steps from 500 to 3500 Hz (the paper's sweep), 40 transient and
10 recorded cycles, 16 samples per cycle; ``tests/test_sweep.py`` shows the curve has converged
for them.
"""

from __future__ import annotations

import csv
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from gear_fmu.analysis.harmonics import confirmed_jumps, harmonic_amplitudes, jump_frequencies
from gear_fmu.analysis.steppers import DirectStepper, FmuStepper, Stepper
from gear_fmu.fmu_info import tables_from_fmu

__all__ = [
    "SweepSettings",
    "Branch",
    "SweepResult",
    "run_sweep",
    "sweep_branch",
    "steady_orbit",
    "write_csv",
]


# Bounds on a sweep's work: the default sweep integrates 6e4 cycles in a few seconds, about 15 000
# mesh cycles a second through fmpy; 2e7 cycles are about 20 minutes. Each recorded sample keeps a
# DTE and a contact state (16 bytes).
MAX_SWEEP_CYCLES = 20_000_000
MAX_SWEEP_SAMPLES = 20_000_000


@dataclass(frozen=True)
class SweepSettings:
    """Settings of a stepped sweep.

    Attributes
    ----------
    fmin, fmax : float
        Mesh-frequency range [Hz], 0 < fmin < fmax.
    steps : int
        Frequencies per branch (uniform, endpoints included), >= 2.
    direction : {"up", "down", "both"}
        "both" runs up, then down from the end state of the up branch.
    transient_cycles : int
        Mesh cycles run before recording at each frequency (>= 0).
    recorded_cycles : int
        Whole mesh cycles recorded for the DFT (>= 1).
    samples_per_cycle : int
        Communication steps per recorded cycle (>= 8; the DFT needs > 6 for A_3).
    """

    fmin: float = 500.0
    fmax: float = 3500.0
    steps: int = 600
    direction: str = "both"
    transient_cycles: int = 40
    recorded_cycles: int = 10
    samples_per_cycle: int = 16

    def __post_init__(self):
        if not (math.isfinite(self.fmin) and math.isfinite(self.fmax) and 0.0 < self.fmin < self.fmax):
            raise ValueError(f"need 0 < fmin < fmax (got fmin = {self.fmin} Hz, fmax = {self.fmax} Hz)")
        if not 2 <= self.steps <= 100_000:
            raise ValueError(f"steps must be in [2, 100000] (got {self.steps})")
        if self.direction not in ("up", "down", "both"):
            raise ValueError(f"direction must be 'up', 'down' or 'both' (got {self.direction!r})")
        if not 0 <= self.transient_cycles <= 100_000:
            raise ValueError(f"transient_cycles must be in [0, 100000] (got {self.transient_cycles})")
        if not 1 <= self.recorded_cycles <= 10_000:
            raise ValueError(f"recorded_cycles must be in [1, 10000] (got {self.recorded_cycles})")
        if not 8 <= self.samples_per_cycle <= 1024:
            raise ValueError(f"samples_per_cycle must be in [8, 1024] (got {self.samples_per_cycle})")
        branches = 2 if self.direction == "both" else 1
        cycles = self.steps * (self.transient_cycles + self.recorded_cycles) * branches
        if cycles > MAX_SWEEP_CYCLES:
            raise ValueError(
                f"the sweep would integrate {cycles:.3g} mesh cycles ({self.steps} steps x ({self.transient_cycles} "
                f"transient + {self.recorded_cycles} recorded) x {branches} branch(es)); the limit is "
                f"{MAX_SWEEP_CYCLES:.0e}, about 20 minutes through the FMU: fewer steps or cycles"
            )
        samples = self.steps * self.recorded_cycles * self.samples_per_cycle * branches
        if samples > MAX_SWEEP_SAMPLES:
            raise ValueError(
                f"the sweep would record {samples:.3g} samples ({self.steps} steps x {self.recorded_cycles} cycles x "
                f"{self.samples_per_cycle} per cycle x {branches} branch(es)); the limit is {MAX_SWEEP_SAMPLES:.0e} "
                f"(0.3 GB): fewer recorded cycles or samples per cycle"
            )

    def frequencies(self, direction: str) -> np.ndarray:
        f = np.linspace(self.fmin, self.fmax, self.steps)
        return f if direction == "up" else f[::-1]


@dataclass
class Branch:
    """One sweep direction; arrays indexed like ``mesh_frequency``. In the JSON (``gear-fmu sweep
    --json``) a branch is ``up`` or ``down``, each attribute a list under its own name.

    Attributes
    ----------
    direction : str
        "up" or "down".
    mesh_frequency : ndarray
        The swept mesh frequencies f_m [Hz], in the order stepped.
    arms : ndarray
        A_rms = sqrt(A_1^2 + A_2^2 + A_3^2) [m] of the recorded DTE (Section 5.2).
    rms : ndarray
        The plain rms of q - mean over the record [m].
    amplitudes : ndarray
        (n, 3): the amplitudes A_1, A_2, A_3 [m] of mesh orders 1-3 (exact DFT over whole cycles).
    mean_dte : ndarray
        The mean DTE [m].
    separation : ndarray
        bool: the teeth apart at some recorded sample.
    back_contact : ndarray
        bool: the back flank in contact at some recorded sample.
    """

    direction: str
    mesh_frequency: np.ndarray
    arms: np.ndarray
    rms: np.ndarray
    amplitudes: np.ndarray  # (n, 3): A_1, A_2, A_3 [m]
    mean_dte: np.ndarray
    separation: np.ndarray  # bool: teeth apart at some recorded sample
    back_contact: np.ndarray  # bool: back-flank contact at some recorded sample

    @property
    def jumps(self) -> list[float]:
        """Frequencies [Hz] where this branch's A_rms changes by a factor 1.5 within 1 %
        (``harmonics.jump_frequencies``), on this branch alone: on a coarse grid a narrow peak or a
        steep flank shows as one too. :meth:`SweepResult.jumps` keeps those the other direction's
        hysteresis confirms."""
        return jump_frequencies(self.mesh_frequency, self.arms)

    @classmethod
    def empty(cls, direction: str) -> Branch:
        """A branch that was not run (``--direction up`` has an empty down branch)."""
        z = np.empty(0)
        return cls(direction, z, z, z, np.empty((0, 3)), z, z.astype(bool), z.astype(bool))

    def to_dict(self) -> dict:
        return {
            "mesh_frequency": self.mesh_frequency.tolist(),
            "arms": self.arms.tolist(),
            "rms": self.rms.tolist(),
            "amplitudes": self.amplitudes.tolist(),
            "mean_dte": self.mean_dte.tolist(),
            "separation": self.separation.tolist(),
            "back_contact": self.back_contact.tolist(),
        }


@dataclass
class SweepResult:
    """A sweep of one pair at one torque (SI units); ``to_dict`` is the JSON of ``gear-fmu sweep --json``.

    Attributes
    ----------
    pair : str
        The pair's name.
    torque : float
        Pinion torque T [N m].
    etc : bool
        With extended tooth contact.
    natural_frequency : float
        f_n = sqrt(K0 / m_e) / 2 pi [Hz] at the torque (``natural_frequency``).
    settings : SweepSettings
        What was swept (``settings``; its cycle counts also as ``transient_cycles``,
        ``recorded_cycles``, ``samples_per_cycle``).
    via : str
        "direct" (in process) or "fmu" (through fmpy).
    up, down : Branch or None
        The branches stepped up and down (``up``, ``down``; an empty list each where not swept).
    elapsed_seconds : float
        Wall time of the sweep [s].

    The JSON adds ``jump_up`` and ``jump_down``: :meth:`jumps` of each direction [Hz].
    """

    pair: str
    torque: float
    etc: bool
    natural_frequency: float
    settings: SweepSettings
    via: str
    up: Branch | None = None
    down: Branch | None = None
    elapsed_seconds: float = 0.0

    def branches(self) -> list[Branch]:
        return [b for b in (self.up, self.down) if b is not None]

    def jumps(self, direction: str) -> list[float]:
        """Frequencies [Hz] where the ``direction`` ("up" or "down") branch jumps between coexisting
        steady states: its jumps that the other branch confirms (``harmonics.confirmed_jumps``);
        with one direction swept, all of its jumps. The JSON's ``jump_up`` and ``jump_down``."""
        branch = getattr(self, direction)
        if branch is None:
            return []
        other = self.down if direction == "up" else self.up
        if other is None:
            return branch.jumps
        return confirmed_jumps(branch.mesh_frequency, branch.arms, other.mesh_frequency, other.arms)

    def to_dict(self) -> dict:
        out = {
            "pair": self.pair,
            "torque": self.torque,
            "etc": self.etc,
            "natural_frequency": self.natural_frequency,
            "via": self.via,
            "transient_cycles": self.settings.transient_cycles,
            "recorded_cycles": self.settings.recorded_cycles,
            "samples_per_cycle": self.settings.samples_per_cycle,
            "settings": asdict(self.settings),
            "elapsed_seconds": self.elapsed_seconds,
        }
        for direction in ("up", "down"):
            branch = getattr(self, direction) or Branch.empty(direction)
            out[direction] = branch.to_dict()
            out[f"jump_{direction}"] = self.jumps(direction)
        return out

    def rows(self) -> list[dict]:
        """Tidy rows, one per direction and frequency."""
        rows = []
        for b in self.branches():
            for i, f in enumerate(b.mesh_frequency):
                rows.append(
                    {
                        "pair": self.pair,
                        "torque": self.torque,
                        "etc": self.etc,
                        "via": self.via,
                        "direction": b.direction,
                        "mesh_frequency": float(f),
                        "arms": float(b.arms[i]),
                        "rms": float(b.rms[i]),
                        "a1": float(b.amplitudes[i, 0]),
                        "a2": float(b.amplitudes[i, 1]),
                        "a3": float(b.amplitudes[i, 2]),
                        "separation": bool(b.separation[i]),
                        "back_contact": bool(b.back_contact[i]),
                    }
                )
        return rows


def write_csv(rows: list[dict], path) -> Path:
    """Write tidy rows (``SweepResult.rows``) as CSV with a header; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path


# Set by run_sweep itself: the torque, the ETC choice and the swept gear speed.
SWEEP_CONTROLLED = {
    "pinion_torque": "the sweep's torque argument (--torque)",
    "etc_enabled": "the etc argument (--no-etc)",
    "gear_speed": "the sweep itself",
}


def sweep_branch(
    stepper: Stepper, settings: SweepSettings, direction: str, progress: Callable[[], None] | None = None
) -> Branch:
    """Run one branch on a running mesh, carrying its state along."""
    freqs = settings.frequencies(direction)
    spc, rec = settings.samples_per_cycle, settings.recorded_cycles
    n = spc * rec
    amps = np.empty((len(freqs), 3))
    rms = np.empty(len(freqs))
    mean = np.empty(len(freqs))
    sep = np.zeros(len(freqs), dtype=bool)
    back = np.zeros(len(freqs), dtype=bool)
    q = np.empty(n)
    contact = np.empty(n, dtype=np.int64)
    run_point = getattr(stepper, "run_point", None)  # a whole point in one kernel call, where the stepper has one
    for i, f in enumerate(freqs):
        stepper.set_speed(2 * math.pi * f / stepper.teeth_gear)
        period = 1.0 / f
        if run_point is not None:
            run_point(period, settings.transient_cycles, spc, q, contact)
        else:
            for _ in range(settings.transient_cycles):
                stepper.step(period)
            h = period / spc
            for j in range(n):
                stepper.step(h)
                q[j], _, contact[j] = stepper.sample()
        amps[i] = harmonic_amplitudes(q, spc)
        mean[i] = q.mean()
        rms[i] = math.sqrt(np.mean((q - mean[i]) ** 2))
        sep[i] = bool(np.any(contact == 0))
        back[i] = bool(np.any(contact == -1))
        if progress is not None:
            progress()
    return Branch(direction, freqs, np.sqrt(np.sum(amps**2, axis=1)), rms, amps, mean, sep, back)


def _progress_bar(total: int, enabled: bool):
    if not enabled:
        return None, None
    from tqdm import tqdm

    bar = tqdm(total=total, unit="freq", desc="sweep", leave=False)
    return bar, bar.update


def table_natural_frequency(tables: dict, torque: float, etc: bool = True) -> float:
    """f_n = sqrt(K0 / m_e) / (2 pi) [Hz] of an FMU's tables at |T| = ``torque`` [N m] (K0 interpolated
    linearly in |T|, as the FMU does)."""
    k0 = float(np.interp(abs(torque), tables["torque"], tables["etc" if etc else "no_etc"]["mean"]))
    return math.sqrt(k0 / tables["equivalent_mass"]) / (2 * math.pi)


def resonance_range(natural_frequency: float) -> tuple[float, float]:
    """The default sweep range [Hz] around f_n: 0.2 f_n cut to one significant digit, up to 1.2 f_n
    rounded up to two, so the primary resonance and its superharmonics f_n/2, f_n/3, f_n/4 lie inside
    (B-1.37 at 170 N.m, f_n = 2908 Hz: 500-3500 Hz).

    >>> resonance_range(2908.0)
    (500.0, 3500.0)
    >>> resonance_range(13134.0)  # pair A at 170 N.m
    (2000.0, 16000.0)"""
    if not (math.isfinite(natural_frequency) and natural_frequency > 0.0):
        raise ValueError(f"the natural frequency must be finite and > 0 Hz (got {natural_frequency})")
    low = 0.2 * natural_frequency
    low_scale = 10.0 ** math.floor(math.log10(low))
    if low / low_scale < 1.0:  # log10 rounded up to a whole number just below a power of ten
        low_scale /= 10.0
    high = 1.2 * natural_frequency
    high_scale = 10.0 ** (math.floor(math.log10(high)) - 1)
    if high / high_scale < 10.0:
        high_scale /= 10.0
    return math.floor(low / low_scale) * low_scale, math.ceil(high / high_scale - 1e-9) * high_scale


def misses_resonance(fmin: float, fmax: float, natural_frequency: float) -> bool:
    """True when [fmin, fmax] [Hz] leaves out all of f_n/4 .. 1.2 f_n: no primary nor superharmonic
    resonance in the sweep."""
    return fmax < 0.25 * natural_frequency or fmin > 1.2 * natural_frequency


def run_sweep(
    source,
    torque: float = 170.0,
    settings: SweepSettings | None = None,
    via: str = "fmu",
    etc: bool = True,
    parameters: dict | None = None,
    progress: bool = False,
) -> SweepResult:
    """Sweep a gear-mesh FMU (path) or its tables (dict) at a constant pinion torque [N m].

    Parameters
    ----------
    source : path or dict
        A gear-mesh FMU, or the tables dict of one (``via="direct"`` only).
    torque : float
        Pinion torque T [N m], finite.
    settings : SweepSettings
    via : {"fmu", "direct"}
    etc : bool
        FMU parameter ``etc_enabled``.
    parameters : dict, optional
        Further FMU parameters by name (damping_ratio, half_backlash, harmonics, ...).
    progress : bool
        Show a progress bar (on a terminal).
    """
    settings = settings or SweepSettings()
    if via not in ("fmu", "direct"):
        raise ValueError(f"via must be 'fmu' or 'direct' (got {via!r})")
    if not math.isfinite(torque):
        raise ValueError(f"torque must be finite (got {torque})")
    tables = source if isinstance(source, dict) else tables_from_fmu(source)
    first = settings.frequencies("down" if settings.direction == "down" else "up")[0]
    for name in SWEEP_CONTROLLED:
        if name in (parameters or {}):
            raise ValueError(f"{name} cannot be given as an FMU parameter here: it is set by {SWEEP_CONTROLLED[name]}")
    params = dict(parameters or {})
    params.update(
        pinion_torque=float(torque), etc_enabled=bool(etc), gear_speed=2 * math.pi * first / int(tables["teeth_gear"])
    )
    stepper: FmuStepper | DirectStepper
    if via == "fmu":
        if isinstance(source, dict):
            raise ValueError("via='fmu' needs the path of an FMU, not its tables")
        stepper = FmuStepper(source, params)
    else:
        stepper = DirectStepper(tables, params)
    fn = table_natural_frequency(tables, torque, etc)
    result = SweepResult(
        pair=tables["pair"], torque=float(torque), etc=bool(etc), natural_frequency=fn, settings=settings, via=via
    )
    directions = ["up", "down"] if settings.direction == "both" else [settings.direction]
    bar, tick = _progress_bar(settings.steps * len(directions), progress)
    started = time.perf_counter()
    try:
        for direction in directions:
            setattr(result, direction, sweep_branch(stepper, settings, direction, tick))
    finally:
        stepper.close()
        if bar is not None:
            bar.close()
    result.elapsed_seconds = time.perf_counter() - started
    return result


def steady_orbit(
    source,
    torque: float,
    frequencies,
    settings: SweepSettings | None = None,
    via: str = "direct",
    etc: bool = True,
    cycles: int = 4,
    samples_per_cycle: int = 64,
    parameters: dict | None = None,
) -> np.ndarray:
    """Steady-state phase-portrait orbits (q, q') reached along a stepped-up sweep.

    The mesh is stepped up from ``settings.fmin`` through the sorted target ``frequencies`` with the
    sweep's frequency spacing, so each orbit lies on the up branch (Fig. 6.10).

    Returns
    -------
    ndarray, shape (len(frequencies), cycles * samples_per_cycle, 2)
    """
    settings = settings or SweepSettings()
    tables = source if isinstance(source, dict) else tables_from_fmu(source)
    targets = np.sort(np.asarray(frequencies, dtype=float))
    spacing = (settings.fmax - settings.fmin) / (settings.steps - 1)
    params = dict(parameters or {})
    params.update(
        pinion_torque=float(torque),
        etc_enabled=bool(etc),
        gear_speed=2 * math.pi * settings.fmin / int(tables["teeth_gear"]),
    )
    stepper = FmuStepper(source, params) if via == "fmu" else DirectStepper(tables, params)
    out = np.empty((len(targets), cycles * samples_per_cycle, 2))
    try:
        f = settings.fmin
        for i, target in enumerate(targets):
            path = np.arange(f, target, spacing).tolist() + [target]
            for fi in path:
                stepper.set_speed(2 * math.pi * fi / stepper.teeth_gear)
                for _ in range(settings.transient_cycles):
                    stepper.step(1.0 / fi)
            f = target
            h = 1.0 / (target * samples_per_cycle)
            for j in range(cycles * samples_per_cycle):
                stepper.step(h)
                q, v, _ = stepper.sample()
                out[i, j] = q, v
    finally:
        stepper.close()
    return out
