"""Mesh-stiffness waveform, its Fourier content, torque tables and the equivalent mass.

Zheng et al. (2022), Eqs. 3.1-3.3, 3.7 and 4.1.
"""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import dataclass, field

import numpy as np

from .capacity import warn_implausible_load
from .geometry import equivalent_mass
from .loadshare import ModelOptions, PairModel, build_model
from .pair import GearPair

__all__ = [
    "MeshStiffness",
    "StiffnessTable",
    "mesh_stiffness",
    "stiffness_table",
    "fourier_content",
    "natural_frequency",
    "mesh_positions",
    "unloaded_transmission_error",
]


MAX_POINTS = 100_000  # mesh positions per cycle (about 0.3 GB of working memory, measured on B-1.37)
MAX_DFT_TERMS = 10_000_000  # harmonics x positions of fourier_content's DFT matrix (160 MB of complex numbers)


def mesh_positions(model: PairModel, points: int) -> np.ndarray:
    """Uniform mesh positions alpha_s = beta1 + s (beta4 - beta1) / P, s = 1..P [rad] (Eq. 4.1)."""
    if not 8 <= points <= MAX_POINTS:
        raise ValueError(
            f"points P must be in [8, {MAX_POINTS}] (got {points}): each mesh position holds about 3 kB "
            f"of load-sharing work, so {MAX_POINTS} positions take about 0.3 GB and a few seconds"
        )
    s = np.arange(1, points + 1)
    return model.mesh.beta1 + s * model.pitch / points


def check_harmonics(points: int, harmonics: int) -> None:
    """The number N of harmonics that ``points`` P samples give exactly (N < P/2), within the DFT's
    memory bound; raises ValueError naming the limit."""
    if not 1 <= harmonics < points / 2:
        raise ValueError(f"harmonics N must be in [1, P/2) = [1, {points / 2:g}) (got {harmonics})")
    if harmonics * points > MAX_DFT_TERMS:
        raise ValueError(
            f"harmonics N = {harmonics} at P = {points} positions is a DFT of {harmonics * points:.3g} terms; the "
            f"limit is {MAX_DFT_TERMS:.0e} (160 MB): N <= {MAX_DFT_TERMS // points} at this P"
        )


def fourier_content(stiffness: np.ndarray, harmonics: int):
    """Mean K0 and harmonics (K_n, psi_n) of one mesh cycle sampled at Eq. 4.1's points (Eq. 3.3).

    With x_s = 2 pi s / P the phase within the cycle, K(x) = K0 + sum K_n cos(n x - psi_n); the DFT
    over the P uniform samples is exact for every harmonic n < P / 2.

    Returns
    -------
    k0 : float
        Mean stiffness [N/m].
    amplitude, phase : ndarray
        K_n [N/m] and psi_n [rad] for n = 1..harmonics.
    """
    points = len(stiffness)
    check_harmonics(points, harmonics)
    x = 2 * math.pi * np.arange(1, points + 1) / points
    n = np.arange(1, harmonics + 1)
    c = (np.exp(-1j * np.outer(n, x)) @ stiffness) / points
    return float(np.mean(stiffness)), 2 * np.abs(c), -np.angle(c)


def truncated_series(samples: np.ndarray, harmonics: int) -> np.ndarray:
    """f_N(x_s) = f_0 + sum_{n <= N} f_n cos(n x_s - psi_n) [units of ``samples``]: the Fourier series
    of one cycle's P uniform samples (:func:`fourier_content`'s DFT, x_s = 2 pi s / P, s = 1..P)
    cut after ``harmonics`` terms, at the same points."""
    samples = np.asarray(samples, dtype=float)
    mean, amplitude, phase = fourier_content(samples, harmonics)
    x = 2 * math.pi * np.arange(1, len(samples) + 1) / len(samples)
    n = np.arange(1, harmonics + 1)
    return mean + (amplitude[:, None] * np.cos(np.outer(n, x) - phase[:, None])).sum(axis=0)


def truncated_transmission_error(result: MeshStiffness, harmonics: int) -> np.ndarray:
    """The loaded STE [m] at the result's positions as a model of N = ``harmonics`` harmonics
    carries it: Delta_N = epsilon_N + W / K_N.

    The FMU holds K_m and epsilon as Fourier series of N terms (its parameter ``harmonics``, 4 by
    default, of the table's 8) and its quasi-static DTE, ``static_transmission_error``, is
    epsilon + s b + W / K_m (Eq. 3.7 at rest): without the backlash offset s b, this. The loaded
    STE Delta = epsilon + W / K_m (:func:`unloaded_transmission_error`) has corners where the
    number of loaded pairs changes, which a few harmonics round off with over- and undershoots, so
    the peak-to-peak of Delta_N differs from Delta's (13 % more on a relieved pair at N = 4). W
    [N] is the result's own: (Delta - epsilon) K_m, the same at every position.
    """
    stiffness = np.asarray(result.mesh_stiffness, dtype=float).ravel()
    approach = np.asarray(result.approach, dtype=float).ravel()
    epsilon = np.asarray(result.unloaded_transmission_error, dtype=float).ravel()
    if epsilon.size == 0:
        epsilon = np.zeros_like(approach)
    load = float(np.mean((approach - epsilon) * stiffness))
    return truncated_series(epsilon, harmonics) + load / truncated_series(stiffness, harmonics)


def natural_frequency(mean_stiffness: float, mass: float) -> float:
    """f_n = sqrt(K0 / m_e) / (2 pi) [Hz]."""
    return math.sqrt(max(mean_stiffness, 0.0) / mass) / (2 * math.pi)


@dataclass(frozen=True)
class MeshStiffness:
    """Mesh stiffness of one pair at one torque over one mesh cycle (SI units).

    ``load_share`` has one array per tooth pair that carries load somewhere in the cycle, in the
    order of ``tooth_offset``: offset j is the pair whose pinion tooth has the action angle
    alpha - j 2 pi / z_p (0 is the paper's pair 1, 1 its pair 2; 2 is a third pair, -1 the pair
    ahead of pair 1). ``to_dict`` is the JSON of ``gear-fmu stiffness --json``, under the same names
    except where said.

    Attributes
    ----------
    pair : str
        The pair's name.
    torque : float
        Pinion torque T [N m].
    etc : bool
        With extended tooth contact.
    foundation, plane : str
        The fillet-foundation model ("series", "sainsot", "rigid") and the plane ("strain", "stress").
    involute_contact_ratio, extended_contact_ratio : float
        epsilon_alpha of the involutes, and the contact ratio with ETC at this torque.
    contact_bounds : tuple of float
        phi_1, phi_2 [rad]: where the pair's loaded contact starts and ends.
    mesh_position : ndarray
        alpha [rad] over one mesh cycle.
    mesh_stiffness : ndarray
        K_m0(alpha, T) [N/m].
    load_share : tuple of ndarray
        rho_j per tooth pair of ``tooth_offset`` (JSON ``load_share``, a list of lists).
    approach : ndarray
        The loaded STE Delta [m] (JSON ``static_transmission_error``).
    mean_stiffness : float
        K0 [N/m].
    harmonic_amplitude, harmonic_phase : ndarray
        K_n [N/m] and psi_n [rad] of the orders 1..N (JSON ``harmonics``: {order, amplitude, phase}).
    equivalent_mass : float
        m_e [kg].
    natural_frequency : float
        sqrt(K0 / m_e) / 2 pi [Hz].
    elapsed_seconds : float
        Wall time [s].
    beta : tuple of float
        beta_1..beta_4 [rad], the action angles of the mesh cycle's involute events
        (:mod:`model.geometry`): tooth pair 1 at the pitch point, tooth 2 entering, tooth 1
        leaving, and the cycle's end beta_1 + 2 pi / z_p.
    tooth_offset : tuple of int
        The tooth pairs that carry load somewhere in the cycle (see above).
    pairs_in_contact : ndarray
        Loaded tooth pairs at each position.
    unloaded_transmission_error : ndarray
        epsilon [m] per position (zero without modifications).

    The JSON adds ``ste_peak_to_peak`` and ``ste_peak_to_peak_truncated`` (the properties) [m].
    """

    pair: str
    torque: float
    etc: bool
    foundation: str
    plane: str
    involute_contact_ratio: float
    extended_contact_ratio: float
    contact_bounds: tuple[float, float]  # phi_1, phi_2 [rad]
    mesh_position: np.ndarray  # alpha [rad]
    mesh_stiffness: np.ndarray  # K_m0(alpha, T) [N/m]
    load_share: tuple[np.ndarray, ...]  # rho_j, one per entry of tooth_offset
    approach: np.ndarray  # loaded mesh approach Delta (static transmission error) [m]
    mean_stiffness: float
    harmonic_amplitude: np.ndarray
    harmonic_phase: np.ndarray
    equivalent_mass: float
    natural_frequency: float
    elapsed_seconds: float = 0.0
    beta: tuple[float, float, float, float] = field(default=(0.0, 0.0, 0.0, 0.0))
    tooth_offset: tuple[int, ...] = (0, 1)
    pairs_in_contact: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    unloaded_transmission_error: np.ndarray = field(default_factory=lambda: np.zeros(0))  # epsilon [m] per position

    def share_of(self, offset: int) -> np.ndarray:
        """Load share of the tooth pair with ``offset`` (zeros if it carries no load in the cycle)."""
        if offset in self.tooth_offset:
            return self.load_share[self.tooth_offset.index(offset)]
        return np.zeros_like(self.mesh_position)

    @property
    def static_transmission_error(self) -> np.ndarray:
        """Loaded static transmission error along the line of action [m]: the approach Delta."""
        return self.approach

    @property
    def ste_peak_to_peak(self) -> float:
        """Peak-to-peak of the loaded static transmission error over the cycle [m]."""
        return float(np.max(self.approach) - np.min(self.approach))

    @property
    def ste_peak_to_peak_truncated(self) -> float:
        """Peak-to-peak [m] of the loaded STE as a model of this result's harmonics carries it
        (:func:`truncated_transmission_error`): what an FMU with ``harmonics`` = N shows."""
        ste = truncated_transmission_error(self, len(self.harmonic_amplitude))
        return float(np.max(ste) - np.min(ste))

    @property
    def max_pairs_in_contact(self) -> int:
        return int(np.max(self.pairs_in_contact)) if len(self.pairs_in_contact) else 0

    def to_dict(self) -> dict:
        """JSON-ready mapping (the CLI contract of ``gear-fmu stiffness --json``)."""
        return {
            "pair": self.pair,
            "torque": self.torque,
            "etc": self.etc,
            "foundation": self.foundation,
            "plane": self.plane,
            "involute_contact_ratio": self.involute_contact_ratio,
            "extended_contact_ratio": self.extended_contact_ratio,
            "contact_bounds": list(self.contact_bounds),
            "beta": list(self.beta),
            "mean_stiffness": self.mean_stiffness,
            "harmonics": [
                {"order": i + 1, "amplitude": float(a), "phase": float(ph)}
                for i, (a, ph) in enumerate(zip(self.harmonic_amplitude, self.harmonic_phase))
            ],
            "equivalent_mass": self.equivalent_mass,
            "natural_frequency": self.natural_frequency,
            "mesh_position": self.mesh_position.tolist(),
            "mesh_stiffness": self.mesh_stiffness.tolist(),
            "tooth_offset": list(self.tooth_offset),
            "load_share": [r.tolist() for r in self.load_share],
            "pairs_in_contact": self.pairs_in_contact.tolist(),
            "static_transmission_error": self.approach.tolist(),
            "unloaded_transmission_error": self.unloaded_transmission_error.tolist(),
            "ste_peak_to_peak": self.ste_peak_to_peak,
            "ste_peak_to_peak_truncated": self.ste_peak_to_peak_truncated,
            "elapsed_seconds": self.elapsed_seconds,
        }


def _as_model(pair_or_model: GearPair | PairModel, options: ModelOptions | None) -> PairModel:
    if isinstance(pair_or_model, PairModel):
        if options is not None and options != pair_or_model.options:
            raise ValueError("options were given together with a prebuilt PairModel that has other options")
        return pair_or_model
    return build_model(pair_or_model, options)


_ROWS_PER_SOLVE = 20_000  # torques x positions solved together at most


def _evaluate(model: PairModel, alpha: np.ndarray, torque: float):
    """Stiffness, load shares, pairs in contact and approach at positions alpha for T >= 0 [N m].

    Returns (k, offsets, shares (n, P), pairs_in_contact, approach, bounds).
    """
    return _evaluate_many(model, alpha, [torque])[0]


def _evaluate_many(model: PairModel, alpha: np.ndarray, torques) -> list:
    """:func:`_evaluate` at several torques; the loaded ones are solved together (one vectorised
    bound search and one load-sharing solve over torques x positions)."""
    rbp = model.mesh.pinion.base_radius
    torques = [float(t) for t in torques]
    loads = np.array(torques) / rbp
    a_in, a_out = model.contact_intervals(loads)
    out = [None] * len(torques)
    loaded = np.nonzero(loads > 0.0)[0]
    if len(loaded):
        offsets = model.candidate_offsets(
            float(alpha.min()), float(alpha.max()), (float(np.min(a_in[loaded])), float(np.max(a_out[loaded])))
        )
        chunk = max(1, _ROWS_PER_SOLVE // len(alpha))  # torques per solve, to bound its memory
        for first in range(0, len(loaded), chunk):
            rows = loaded[first : first + chunk]
            w = loads[rows]
            sol = model.share(alpha, w[:, None], offsets, interval=(a_in[rows, None], a_out[rows, None]), keep=True)
            for k, i in enumerate(rows):
                out[i] = _summarise(
                    model,
                    offsets,
                    sol.force[k],
                    sol.deflection[k],
                    sol.approach[k],
                    w[k],
                    model.bounds_of((float(a_in[i]), float(a_out[i]))),
                    loaded=True,
                )
    for i in np.nonzero(loads <= 0.0)[0]:
        offsets = model.candidate_offsets(float(alpha.min()), float(alpha.max()))
        off = np.asarray(offsets)
        # T = 0, the limit T -> 0+: only the teeth with the smallest gap touch (all teeth on the
        # theoretical path without relief), and the approach is that gap (the unloaded transmission
        # error of the relief). With the constant Hertz law the problem is then linear, so any load
        # (1 N) among those teeth gives the limiting shares; with the load-dependent law
        # delta_h ~ F^0.9 dominates the linear terms as F -> 0, so they share equally and the secant
        # stiffness tends to zero (K_h ~ F^0.1).
        gap = model.tooth_gap(alpha[..., None] - off * model.pitch)
        approach = np.min(gap, axis=-1)
        touching = gap <= approach[..., None]
        if model.options.hertz == "constant":
            c = model.compliance_matrix(alpha, off)
            force, _ = model._solve(c, np.where(touching, 0.0, np.inf), 1.0)
            deflection = model.deflection(c, force)
        else:
            force = touching / np.count_nonzero(touching, axis=-1, keepdims=True)
            deflection = None
        out[i] = _summarise(
            model,
            offsets,
            force,
            deflection,
            approach,
            1.0,
            model.bounds_of((float(a_in[i]), float(a_out[i]))),
            loaded=False,
        )
    return out


def unloaded_transmission_error(approach, load: float, stiffness) -> np.ndarray:
    """The unloaded transmission error epsilon [m] that makes W / K_m + epsilon the loaded approach.

    The mesh force of the dynamics (Zheng et al. 2022, Eqs. 3.4 and 3.6) is K_m N(q - epsilon) +
    c (q' - epsilon'): epsilon is the rigid-body approach the teeth need before the mesh carries
    load. With n loaded pairs, unloaded gaps g_j (relief, ETC separation, deviations) and the
    paper's stiffness K_m = sum k_j, k_j = F_j / delta_j (Eq. 3.1), compatibility gives each loaded
    pair delta_j = Delta - g_j, so W = sum F_j = sum k_j (Delta - g_j) and

        Delta = (W + sum k_j g_j) / sum k_j = W / K_m + epsilon,   epsilon = sum k_j g_j / sum k_j,

    the equivalent excitation of Velex and Maatar (J. Sound Vib. 191, 1996). It is exact at the
    solution, so epsilon = Delta - W / K_m, and the quasi-static DTE of the dynamics reproduces the
    loaded STE Delta at the table torques. With the transmission-error definition K = W / Delta
    it is zero. At W = 0 (the limit T -> 0+) it is the approach itself: the smallest unloaded gap.

    Parameters
    ----------
    approach : array_like
        Loaded approach Delta per position [m].
    load : float
        W = T / R_bp [N]; 0 for the unloaded limit.
    stiffness : array_like
        K_m per position [N/m] (the paper's definition), or None for the transmission-error one.
        Where it is 0 (no pair carries the load, as a spall can leave it without ETC) epsilon is
        NaN: undefined.
    """
    approach = np.asarray(approach, dtype=float)
    if stiffness is None:
        return np.zeros_like(approach)
    if load == 0.0:
        return approach.copy()
    stiffness = np.asarray(stiffness, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):  # K_m = 0: no pair loaded, epsilon undefined
        return np.where(stiffness > 0.0, approach - load / stiffness, np.nan)


def _summarise(model: PairModel, offsets, force, deflection, approach, w: float, bounds, loaded: bool):
    """(k, offsets loaded somewhere, shares, pairs in contact, approach, bounds, epsilon) of one
    torque's solution."""
    off = np.asarray(offsets)
    paper = model.options.stiffness_definition == "paper"
    if deflection is None:
        k = np.zeros(force.shape[:-1])
    elif paper:
        with np.errstate(invalid="ignore", divide="ignore"):
            k = np.sum(np.where(force > 0, force / deflection, 0.0), axis=-1)
    elif loaded:
        k = w / approach
    else:  # the loaded teeth deflect alike; the gap they share is not an elastic approach
        k = w / np.max(np.where(force > 0, deflection, -np.inf), axis=-1)
    epsilon = unloaded_transmission_error(approach, w if loaded else 0.0, k if paper else None)
    shares = force / w
    carries = np.any(shares > 0.0, axis=0)
    report = tuple(int(j) for j in off[carries])
    pairs = np.count_nonzero(shares > 0.0, axis=-1)
    return k, report, tuple(shares[:, i] for i in np.nonzero(carries)[0]), pairs, approach, bounds, epsilon


def mesh_stiffness(
    pair_or_model: GearPair | PairModel,
    torque: float = 170.0,
    points: int = 100,
    harmonics: int = 4,
    options: ModelOptions | None = None,
) -> MeshStiffness:
    """Mesh stiffness over one cycle, its Fourier content and the pair's natural frequency.

    Parameters
    ----------
    pair_or_model : GearPair or PairModel
        The pair, or a prebuilt model (reuse it across torques: the ring series is then summed once).
    torque : float
        Pinion torque T >= 0 [N m]. T = 0 gives the limit T -> 0+ (see ``_evaluate``).
    points : int
        Mesh positions P per cycle (Eq. 4.1, default 100).
    harmonics : int
        Number N of harmonics K_n, psi_n (default 4, < P/2).
    options : ModelOptions, optional
        Model switches (ETC, foundation, Hertz law, plane, stiffness definition).

    Returns
    -------
    MeshStiffness
    """
    if (
        isinstance(torque, (bool, np.bool_))
        or not isinstance(torque, numbers.Real)
        or not (math.isfinite(torque) and torque >= 0.0)
    ):
        raise ValueError(f"torque must be a finite number >= 0 N.m (got {torque!r})")
    model = _as_model(pair_or_model, options)
    started = time.perf_counter()
    alpha = mesh_positions(model, points)
    check_harmonics(points, harmonics)  # before any work
    evaluated = _evaluate(model, alpha, float(torque))
    warn_implausible_load(model.pair, float(torque), model.mesh)  # after the solve: a failed one says only why
    return _result(model, alpha, float(torque), evaluated, harmonics, started)


def _result(
    model: PairModel, alpha: np.ndarray, torque: float, evaluated, harmonics: int, started: float
) -> MeshStiffness:
    """The MeshStiffness of one torque from its :func:`_evaluate` tuple."""
    k, offsets, rho, pairs, approach, bounds, epsilon = evaluated
    k0, amp, phase = fourier_content(k, harmonics)
    me = equivalent_mass(model.mesh, model.pair.density, model.pair.face_width)
    mg = model.mesh
    ecr = 1.0 + (bounds[1] - bounds[0]) / model.pitch
    elapsed = time.perf_counter() - started
    return MeshStiffness(
        pair=model.pair.name,
        torque=float(torque),
        etc=model.options.etc,
        foundation=model.options.foundation,
        plane=model.plane,
        involute_contact_ratio=mg.contact_ratio,
        extended_contact_ratio=ecr,
        contact_bounds=bounds,
        mesh_position=alpha,
        mesh_stiffness=k,
        load_share=rho,
        approach=approach,
        mean_stiffness=k0,
        harmonic_amplitude=amp,
        harmonic_phase=phase,
        equivalent_mass=me,
        natural_frequency=natural_frequency(k0, me),
        elapsed_seconds=elapsed,
        beta=(mg.beta1, mg.beta2, mg.beta3, mg.beta4),
        tooth_offset=offsets,
        pairs_in_contact=pairs,
        unloaded_transmission_error=epsilon,
    )


@dataclass(frozen=True)
class StiffnessTable:
    """Fourier content of the mesh stiffness over a grid of torques (for the FMU to interpolate)."""

    pair: str
    etc: bool
    torque: np.ndarray  # [N m], strictly increasing
    mean_stiffness: np.ndarray  # K0(T) [N/m]
    amplitude: np.ndarray  # K_n(T), shape (len(torque), N) [N/m]
    phase: np.ndarray  # psi_n(T) [rad], unwrapped along T
    extended_contact_ratio: np.ndarray
    equivalent_mass: float
    base_radius_pinion: float
    base_radius_gear: float
    teeth_pinion: int
    teeth_gear: int
    # The unloaded transmission error epsilon(x) = e0 + sum (e_n,c cos n x + e_n,s sin n x) [m]
    # per torque (unloaded_transmission_error): mean (len(torque),), cosine and sine (len(torque), N).
    ute_mean: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ute_cosine: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    ute_sine: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    @property
    def cosine(self) -> np.ndarray:
        """K_n cos(psi_n): interpolating these (not amplitude and phase) is smooth through K_n = 0."""
        return self.amplitude * np.cos(self.phase)

    @property
    def sine(self) -> np.ndarray:
        """K_n sin(psi_n)."""
        return self.amplitude * np.sin(self.phase)


def stiffness_table(
    pair_or_model: GearPair | PairModel,
    torques,
    points: int = 100,
    harmonics: int = 4,
    options: ModelOptions | None = None,
) -> StiffnessTable:
    """Fourier content of the mesh stiffness at each torque of a strictly increasing grid [N m]."""
    torques = np.asarray(torques, dtype=float)
    if torques.ndim != 1 or len(torques) < 2 or not np.all(np.diff(torques) > 0) or torques[0] < 0:
        raise ValueError("torques must be a strictly increasing grid of at least 2 values >= 0 N.m")
    model = _as_model(pair_or_model, options)
    started = time.perf_counter()
    alpha = mesh_positions(model, points)
    check_harmonics(points, harmonics)  # before any work
    evaluated = _evaluate_many(model, alpha, torques)
    warn_implausible_load(model.pair, float(torques[-1]), model.mesh)  # after the solve: a failed one says only why
    results = [_result(model, alpha, float(t), e, harmonics, started) for t, e in zip(torques, evaluated)]
    phase = np.unwrap(np.array([r.harmonic_phase for r in results]), axis=0)
    ute = [fourier_content(r.unloaded_transmission_error, harmonics) for r in results]
    return StiffnessTable(
        pair=model.pair.name,
        etc=model.options.etc,
        torque=torques,
        mean_stiffness=np.array([r.mean_stiffness for r in results]),
        amplitude=np.array([r.harmonic_amplitude for r in results]),
        phase=phase,
        extended_contact_ratio=np.array([r.extended_contact_ratio for r in results]),
        equivalent_mass=results[0].equivalent_mass,
        base_radius_pinion=model.mesh.pinion.base_radius,
        base_radius_gear=model.mesh.gear.base_radius,
        teeth_pinion=model.pair.pinion.teeth,
        teeth_gear=model.pair.gear.teeth,
        ute_mean=np.array([u[0] for u in ute]),
        ute_cosine=np.array([u[1] * np.cos(u[2]) for u in ute]),
        ute_sine=np.array([u[1] * np.sin(u[2]) for u in ute]),
    )
