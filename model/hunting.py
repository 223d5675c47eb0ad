r"""Tooth-by-tooth deviations over the hunting period: the loaded STE, K_m and epsilon of every pair.

With per-tooth flank deviations e_p[i], e_g[k] (``GearBody.flank_deviations``, or drawn for an ISO
1328-1 tolerance class by :mod:`model.tolerances`) the mesh no longer
repeats every mesh cycle. The pinion tooth of the pair with offset j in mesh cycle m is
i = (m + j) mod z_p, the gear tooth k = (m + j) mod z_g (tooth 0 meets tooth 0 in cycle 0), and
that pair's unloaded gap grows by e_p[i] + e_g[k] (the paper's e_{j,p}, e_{j,g}: Eqs. 2.17-2.20,
material missing closes the pair later). The pattern repeats after L = lcm(z_p, z_g) mesh cycles,
the hunting period; z_p z_g / gcd(z_p, z_g) = L.

The faults of single teeth and bodies (run-out, spalls, profile slope and form deviations, root
cracks) are :mod:`model.faults`: each gives the gap or compliance it adds to a pair.

Each cycle is solved as a whole (every candidate tooth in the load sharing, no precomputed contact
interval: the ends of the extended contact differ from tooth to tooth), all cycles together. The
stiffness, the unloaded transmission error epsilon = Delta - W / K_m and the loaded STE Delta come
out per position as for one cycle (:mod:`model.mesh`). The spectrum is in orders of the gear's
revolution: the mesh order is z_g, deviations add shaft orders and sidebands z_g n +- k.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from .faults import crack_compliance, profile_gap, runout_gap, spalled
from .loadshare import ModelOptions, PairModel
from .mesh import _as_model, _summarise, mesh_positions
from .pair import GearPair
from .tolerances import body_flank_deviations

__all__ = [
    "HuntingPeriod",
    "hunting_period",
    "hunting_cycles",
    "runout_gap",
    "spalled",
    "crack_compliance",
    "profile_gap",
    "band_limited_knots",
    "mesh_synchronous_content",
]


MAX_HUNTING_POSITIONS = 500_000  # positions over the whole period (about 2 kB each, measured on B-1.37)


def hunting_cycles(teeth_pinion: int, teeth_gear: int) -> int:
    """Mesh cycles in the hunting period, lcm(z_p, z_g) = z_p z_g / gcd(z_p, z_g).

    >>> hunting_cycles(50, 50), hunting_cycles(25, 50), hunting_cycles(17, 23)
    (50, 50, 391)
    """
    return teeth_pinion * teeth_gear // math.gcd(teeth_pinion, teeth_gear)


@dataclass(frozen=True)
class HuntingPeriod:
    """The loaded mesh over one hunting period at one torque (SI units), cycle by cycle.

    Arrays have shape (cycles, points): row m is mesh cycle m at the positions of Eq. 4.1.
    """

    pair: str
    torque: float
    cycles: int
    teeth_gear: int
    mesh_position: np.ndarray  # alpha within a cycle [rad], (points,)
    mesh_stiffness: np.ndarray  # K_m [N/m]
    static_transmission_error: np.ndarray  # Delta [m]
    unloaded_transmission_error: np.ndarray  # epsilon [m]
    pairs_in_contact: np.ndarray

    @property
    def gear_angle(self) -> np.ndarray:
        """Gear rotation [rad] of every sample, (cycles, points): 2 pi / z_g per mesh cycle."""
        points = self.mesh_position.size
        s = np.arange(self.cycles)[:, None] + np.arange(1, points + 1)[None, :] / points
        return 2 * math.pi / self.teeth_gear * s

    @property
    def unloaded_positions(self) -> int:
        """Positions at which no tooth pair carries the load (K_m = 0, the STE undefined): without
        ETC, a spall in single contact leaves no pair in its theoretical interval."""
        return int(np.count_nonzero(self.pairs_in_contact == 0))

    @property
    def ste_peak_to_peak(self) -> float:
        """Peak-to-peak of the loaded STE over the whole period [m]."""
        return float(np.ptp(self.static_transmission_error))

    def spectrum(self, quantity: str = "static_transmission_error"):
        """(orders per gear revolution, amplitudes) of ``quantity`` over the period (exact DFT of the
        uniform samples; the period is cycles / z_g gear revolutions)."""
        values = np.asarray(getattr(self, quantity)).ravel()
        amplitude = 2 * np.abs(np.fft.rfft(values)) / values.size
        amplitude[0] /= 2
        revolutions = self.cycles / self.teeth_gear
        return np.arange(amplitude.size) / revolutions, amplitude

    def to_dict(self) -> dict:
        orders, amplitude = self.spectrum()
        keep = amplitude > 1e-3 * amplitude[1:].max() if amplitude.size > 1 else amplitude > 0
        keep[0] = False
        return {
            "pair": self.pair,
            "torque": self.torque,
            "cycles": self.cycles,
            "gear_angle": self.gear_angle.ravel().tolist(),
            "mesh_stiffness": self.mesh_stiffness.ravel().tolist(),
            "static_transmission_error": self.static_transmission_error.ravel().tolist(),
            "unloaded_transmission_error": self.unloaded_transmission_error.ravel().tolist(),
            "ste_peak_to_peak": self.ste_peak_to_peak,
            "spectrum": [{"order": float(o), "amplitude": float(a)} for o, a in zip(orders[keep], amplitude[keep])],
        }


def hunting_period(
    pair_or_model: GearPair | PairModel, torque: float = 170.0, points: int = 100, options: ModelOptions | None = None
) -> HuntingPeriod:
    """The loaded mesh over the hunting period with the pair's per-tooth flank deviations (given or
    drawn for a tolerance class), profile slope and form deviations, run-out, spalls and root cracks.

    Parameters
    ----------
    pair_or_model : GearPair or PairModel
    torque : float
        Pinion torque T > 0 [N m].
    points : int
        Mesh positions per mesh cycle (Eq. 4.1).
    """
    if isinstance(torque, bool) or not isinstance(torque, numbers.Real) or not (math.isfinite(torque) and torque > 0.0):
        raise ValueError(f"torque must be a finite number > 0 N.m (got {torque!r})")
    model = _as_model(pair_or_model, options)
    zp, zg = model.pair.pinion.teeth, model.pair.gear.teeth
    cycles = hunting_cycles(zp, zg)
    if points * cycles > MAX_HUNTING_POSITIONS:
        raise ValueError(
            f"the hunting period of {cycles} mesh cycles at {points} positions each is {points * cycles} "
            f"positions; the limit is {MAX_HUNTING_POSITIONS} (about 1 GB of load-sharing work): points <= "
            f"{MAX_HUNTING_POSITIONS // cycles}"
        )
    alpha = mesh_positions(model, points)
    offsets = model.candidate_offsets(float(alpha.min()), float(alpha.max()))
    off = np.asarray(offsets)
    m = np.arange(cycles)[:, None]
    e_p, e_g = (body_flank_deviations(model.pair, b) for b in (model.pair.pinion, model.pair.gear))
    extra = (e_p[(m + off) % zp] + e_g[(m + off) % zg])[:, None, :]  # (cycles, 1, n)
    extra = extra + runout_gap(model, alpha, cycles)[..., None]  # (cycles, points, n)
    profile = profile_gap(model, alpha, cycles, offsets)
    if profile is not None:
        extra = extra + profile
    extra = np.where(spalled(model, alpha, cycles, offsets), np.inf, extra)
    w = float(torque) / model.mesh.pinion.base_radius
    sol = model.share(
        alpha, w, offsets, extra_gap=extra, extra_compliance=crack_compliance(model, alpha, cycles, offsets)
    )
    k = np.empty((cycles, points))
    epsilon = np.empty_like(k)
    pairs = np.empty((cycles, points), dtype=int)
    for i in range(cycles):
        k[i], _, _, pairs[i], _, _, epsilon[i] = _summarise(
            model, offsets, sol.force[i], sol.deflection[i], sol.approach[i], w, (math.nan, math.nan), loaded=True
        )
    return HuntingPeriod(
        pair=model.pair.name,
        torque=float(torque),
        cycles=cycles,
        teeth_gear=zg,
        mesh_position=alpha,
        mesh_stiffness=k,
        static_transmission_error=sol.approach,
        unloaded_transmission_error=epsilon,
        pairs_in_contact=pairs,
    )


def _hunting_spectrum(samples, cycles: int, harmonics: int) -> tuple[np.ndarray, int]:
    """The complex Fourier coefficients C_k, k = 0..harmonics L, of f(X) = sum_k C_k e^{i k X / L}
    (and conjugates) sampled over the hunting period: ``samples`` flat, cycle by cycle, the i-th at
    X_i = (i + 1) 2 pi / P (Eq. 4.1's positions s = 1..P, as :func:`model.mesh.fourier_content`
    places them). The DFT F_k = sum_i f_i e^{-2 pi i k i / (L P)} of f_i = f(X_i) is
    L P C_k e^{i k 2 pi / (L P)}, exact for k < L P / 2."""
    values = np.asarray(samples, dtype=float).ravel()
    total = values.size
    if cycles < 1 or total % cycles:
        raise ValueError(f"{total} samples do not tile {cycles} mesh cycles")
    points = total // cycles
    top = harmonics * cycles
    if not (1 <= harmonics and 2 * top < total):
        raise ValueError(f"mesh order {harmonics} needs more than {2 * harmonics} positions per cycle (got {points})")
    k = np.arange(top + 1)
    spectrum = np.fft.rfft(values)[: top + 1] / total * np.exp(-2j * np.pi * k / total)
    return spectrum, top


def band_limited_knots(samples, cycles: int, harmonics: int = 8, knots_per_cycle: int = 32) -> np.ndarray:
    """A hunting-period signal band-limited to mesh order ``harmonics``, and its first two
    derivatives, at evenly spaced knots: the FMU's tabulated K_m and epsilon over the hunting period.

    Parameters
    ----------
    samples : array_like
        f at the positions of :func:`hunting_period`, (cycles, P) or flat: the i-th at mesh phase
        X_i = (i + 1) 2 pi / P [rad], 2 pi per mesh cycle (the FMU's phase, 0 at Eq. 4.1's s = 0).
    cycles : int
        L, the mesh cycles of the period.
    harmonics : int
        The band limit in mesh orders N: the terms e^{i k X / L} with k <= N L are kept, which is
        the FMU's Fourier truncation of an ideal pair (k = n L, n <= N) plus every shaft order and
        sideband below it.
    knots_per_cycle : int
        M knots per mesh cycle, at X_j = j h, h = 2 pi / M, j = 0..M L - 1; M > 2 N.

    Returns
    -------
    ndarray, shape (M L, 3)
        f(X_j), h f'(X_j) and h^2 f''(X_j) (the derivatives in X, exact for the band-limited series:
        the spectrum times i k / L and -(k / L)^2), the data of the kernel's Hermite interpolants.
    """
    spectrum, top = _hunting_spectrum(samples, cycles, harmonics)
    if not 2 * harmonics < knots_per_cycle:
        raise ValueError(f"knots_per_cycle must exceed 2 N = {2 * harmonics} (got {knots_per_cycle})")
    count = knots_per_cycle * cycles
    h = 2 * math.pi / knots_per_cycle
    omega = np.arange(top + 1) / cycles * h  # k h / L: the phase a term turns per knot
    full = np.zeros(count // 2 + 1, dtype=complex)
    out = np.empty((count, 3))
    for column, factor in enumerate((np.ones_like(omega), 1j * omega, -(omega**2))):
        full[: top + 1] = spectrum * factor * count
        out[:, column] = np.fft.irfft(full, n=count)
    return out


def mesh_synchronous_content(samples, cycles: int, harmonics: int = 8) -> tuple[float, np.ndarray, np.ndarray]:
    """The mesh-order part of a hunting-period signal: its mean, and the cosine and sine
    coefficients of the mesh harmonics n = 1..N (the terms k = n L of :func:`band_limited_knots`),
    in the layout of :class:`model.mesh.StiffnessTable` (K_n cos psi_n, K_n sin psi_n). For teeth
    without deviations it is the one-cycle Fourier content of :func:`model.mesh.fourier_content`."""
    spectrum, _ = _hunting_spectrum(samples, cycles, harmonics)
    c = spectrum[cycles * np.arange(1, harmonics + 1)]
    return float(spectrum[0].real), 2 * c.real, -2 * c.imag
