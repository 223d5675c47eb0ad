r"""Tooth-by-tooth deviations over the hunting period: the loaded STE, K_m and epsilon of every pair.

With per-tooth flank deviations e_p[i], e_g[k] (``GearBody.flank_deviations``, or drawn for an ISO
1328-1 tolerance class by :mod:`model.tolerances`) the mesh no longer
repeats every mesh cycle. The pinion tooth of the pair with offset j in mesh cycle m is
i = (m + j) mod z_p, the gear tooth k = (m + j) mod z_g (tooth 0 meets tooth 0 in cycle 0), and
that pair's unloaded gap grows by e_p[i] + e_g[k] (the paper's e_{j,p}, e_{j,g}: Eqs. 2.17-2.20,
material missing closes the pair later). The pattern repeats after L = lcm(z_p, z_g) mesh cycles,
the hunting period; z_p z_g / gcd(z_p, z_g) = L.

**Run-out.** A body whose teeth are centred e = F_r / 2 off its axis (``GearBody.runout`` F_r, the
ISO 1328-2 radial runout of that eccentricity, and ``runout_phase`` phi, the angle from tooth 0's
centre line to the offset, counted in the direction of rotation) carries all its flanks by the
vector d = e (cos psi, sin psi) in the fixed frame of :mod:`model.separation`. To first order in
e, a rigid translation d moves a flank along its normal at the contact by d . t, with
t = (sin alpha_n, cos alpha_n) the line of action (the pinion flank's outward normal; the gear's is
-t). Every pair's gap therefore grows by the same

    g_e = (d_g - d_p) . t.

Tooth 0's centre line has the angle Theta - theta_b of its flank's base point (Theta as in
:mod:`model.separation`): for the pinion, psi_p = alpha + m 2 pi / z_p - alpha_n + phi_p at mesh
position alpha of cycle m, so d_p . t = e_p sin(theta_p + phi_p) with theta_p = alpha + m 2 pi / z_p
the pinion's rotation; for the gear, turning clockwise, psi_g = Theta_g - theta_bg - phi_g. Both
components of d count: the radial one changes the centre distance (its share of t is sin alpha_n),
the tangential one shifts the flanks along the pitch circle (cos alpha_n), so the STE of one
eccentric body swings by e = F_r / 2 once per revolution, not by F_r sin alpha_n, the radial part
alone. Neglected: the second order, e^2 over the radii of curvature (1e-9 m for 20 um on B-1.37),
which also holds the line of action and the contact ratio where they were.

**A spall.** A pit on one tooth's drive flank (``GearBody.spall_tooth``, between the diameters
``spall_diameters``) carries no load: while that tooth's contact lies in it, its pair's gap is
infinite. The contact is where the unloaded pair touches (:meth:`PairModel.contact_rolls`): where
the unmodified flanks meet (the conjugate point on the theoretical path, in the extended zones the
mating tip corner on the flank or the body's own tip corner), or on a relieved pair the closest
points of the modified profiles. A spall over the whole flank is the tooth missing.

**Profile slope and form deviations.** ``GearBody.profile_slope_deviation`` f_Ha and
``profile_form_deviation`` f_fa (ISO 1328-1), one value for all teeth or one per tooth, remove
material along the active profile, from its start s_N (the start of the active profile) to the
tip s_a, L = s_a - s_N, u = (s - s_N) / L - 1/2 in [-1/2, 1/2]:

    D(s) = f_Ha u + f_fa (4 u^2 - 1/3),

a line of end-to-end rise f_Ha and a parabola of range f_fa, both of zero mean over u (a mean
would be a pitch deviation, which ``flank_deviations`` carries) and orthogonal to each other. s is
the roll length of the measured point, as a profile trace and a relief (:mod:`model.modification`)
count it, and D continues beyond the ends.

Their gap is taken to second order in the deviation's slope, where the involutes touch (on the
theoretical path; for steep reliefs the conjugate point alone is microns off, see
:mod:`model.flank_contact`). Near the conjugate point (rolls s_p, s_g) let sigma be the distance
along the common tangent, towards the pinion's tip. The unmodified flanks part as
kappa sigma^2 / 2 with the relative curvature kappa = 1/s_p + 1/s_g (an involute's radius of
curvature is its roll length). Along a flank, the arc length is s^2 / (2 R_b), so
ds/dsigma = q = R_b / s (the gear's roll falls as sigma grows) and d^2 s / dsigma^2 = -q^2 / s.
Removing D(s) along the normal moves a point of roll s to roll s - D, so the material removed at
the unmodified parameter s is d = D - D' D to second order. The gap along the tangent is then

    g(sigma) = d_0 + D_1 sigma + (kappa + D_2) sigma^2 / 2,
    d_0 = d_p + d_g,
    D_1 = D_p' q_p - D_g' q_g,
    D_2 = D_p'' q_p^2 - D_p' q_p^2 / s_p + D_g'' q_g^2 - D_g' q_g^2 / s_g,

and the pair closes at its minimum, sigma* = -D_1 / (kappa + D_2), held on the flanks (the
touching point cannot pass a tip): g = d_0 - D_1^2 / (2 (kappa + D_2)). The first-order gap d_0
alone overstates 10 um of slope on B-1.37 by up to 48 nm near the start of the active profile,
where q_p is largest, and 10 um of form by 0.75 um; the second-order gap agrees with the exact
contact of the same flank written as a relief (:mod:`model.flank_contact`) to 0.1 nm and 12 nm
(0.12 %) respectively (tests/test_hunting.py). :mod:`model.validation` keeps kappa + D_2 above
kappa / 2. Elsewhere the gap is d_0 at the two points where the unloaded pair touches
(:meth:`PairModel.contact_rolls`): in the extended zones a tip corner, which has no tangent to
tilt; on a relieved stretch the closest points of the modified profiles, which a steep relief
moves by up to a millimetre from the conjugate point (taking D there instead was 0.39 um off for
10 um of slope under 20 um of tip relief), and whose relief slope, tens of times the deviation's,
leaves the deviation's own shift of the contact a higher order.

**A root crack.** A cracked tooth (``GearBody.crack_tooth``, ``crack_depth`` q, ``crack_angle``
nu) has the beam compliance of :func:`model.stiffness.cracked_tooth_compliance` (Chen and Shao
2011) instead of the whole tooth's: each pair it belongs to gains the difference on its own
compliance C_jj, at that pair's load point; the fillet foundation and its coupling stay. Where the
cracked tooth meshes alone, the stiffness obeys 1/K_m = 1/K_m,whole + Delta C exactly.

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

from .loadshare import ModelOptions, PairModel
from .mesh import _as_model, _summarise, mesh_positions
from .modification import relief_breaks, roll_length
from .pair import GearPair
from .separation import _flank_base_angles
from .stiffness import cracked_tooth_compliance, tooth_compliance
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


def runout_gap(model: PairModel, alpha, cycles: int) -> np.ndarray:
    """g_e [m] of the module docstring: the gap every tooth pair gains from both bodies' run-out,
    at mesh positions ``alpha`` [rad] of mesh cycles 0 .. cycles - 1, shape (cycles, len(alpha))."""
    mesh, pair = model.mesh, model.pair
    gp = mesh.pinion
    action = np.asarray(alpha, dtype=float)[None, :] + np.arange(cycles)[:, None] * 2 * math.pi / gp.teeth
    theta_p, theta_g = _flank_base_angles(mesh, action + gp.base_half_angle)  # of pinion and gear tooth 0
    an = mesh.pressure_angle
    t = (math.sin(an), math.cos(an))

    def along_t(body, centre_line, turning):
        """d . t of one body; ``turning`` +1 counter-clockwise (the pinion), -1 clockwise (the gear)."""
        psi = centre_line + turning * body.runout_phase
        return 0.5 * body.runout * (np.cos(psi) * t[0] + np.sin(psi) * t[1])

    return along_t(pair.gear, theta_g - mesh.gear.base_half_angle, -1.0) - along_t(
        pair.pinion, theta_p - gp.base_half_angle, 1.0
    )


def spalled(model: PairModel, alpha, cycles: int, offsets) -> np.ndarray:
    """(cycles, len(alpha), len(offsets)): True where the pair of that offset touches a spall."""
    pair = model.pair
    alpha = np.asarray(alpha, dtype=float)
    off = np.asarray(offsets)
    m = np.arange(cycles)[:, None, None]
    rolls = model.contact_rolls(alpha[:, None] - off * model.pitch)  # (points, n) each
    out = np.zeros((cycles, alpha.size, off.size), dtype=bool)
    for body, geometry, roll in zip((pair.pinion, pair.gear), (model.mesh.pinion, model.mesh.gear), rolls):
        if body.spall_tooth is not None:
            tooth = (m + off) % body.teeth == body.spall_tooth
            s_from, s_to = (roll_length(geometry.base_radius, d / 2) for d in body.spall_diameters)
            out |= tooth & (roll >= s_from) & (roll <= s_to)
    return out


def profile_gap(model: PairModel, alpha, cycles: int, offsets) -> np.ndarray | None:
    """(cycles, len(alpha), len(offsets)) [m]: the gap the profile slope and form deviations add to
    each pair, to second order on the theoretical path (module docstring); ``None`` when no body has any."""
    pair, mesh = model.pair, model.mesh
    bodies = ((pair.pinion, mesh.pinion, mesh.start_roll_pinion), (pair.gear, mesh.gear, mesh.start_roll_gear_end))
    if not any(any(b.profile_deviations("slope")) or any(b.profile_deviations("form")) for b, _, _ in bodies):
        return None
    off = np.asarray(offsets)
    m = np.arange(cycles)[:, None, None]
    action = np.asarray(alpha, dtype=float)[:, None] - off * model.pitch
    rolls = model.contact_rolls(action)  # (points, n) each
    lo, hi = mesh.pinion_tooth_range
    # the tangent model of two smooth touching flanks: on the theoretical path, not on a relief's corner
    on_path = (action >= lo) & (action <= hi)
    for relief, roll in zip((model.relief_pinion, model.relief_gear), rolls):
        for corner in relief_breaks(relief):
            on_path &= roll != corner
    parts = []
    for (body, geometry, start_roll), roll in zip(bodies, rolls):
        s_start = geometry.base_radius * start_roll
        s_tip = roll_length(geometry.base_radius, geometry.tip_radius)
        length = s_tip - s_start
        u = (roll - s_start) / length - 0.5
        tooth = (m + off) % body.teeth
        slope = np.asarray(body.profile_deviations("slope"))[tooth]
        form = np.asarray(body.profile_deviations("form"))[tooth]
        value = slope * u + form * (4.0 * u * u - 1.0 / 3.0)  # D
        first = (slope + 8.0 * form * u) / length  # D' = dD/ds
        second = 8.0 * form / length**2  # D''
        # the tangent model holds where the involutes touch; elsewhere (a tip corner, maybe below the
        # base circle) any finite roll keeps its arithmetic quiet, and d0 is taken instead
        touch_roll = np.where(on_path & (roll > 0.0), roll, s_tip)
        parts.append((touch_roll, s_tip, geometry.base_radius / touch_roll, value - first * value, first, second))
    (s_p, tip_p, q_p, d_p, d1_p, d2_p), (s_g, tip_g, q_g, d_g, d1_g, d2_g) = parts
    d0 = d_p + d_g
    kappa = 1.0 / s_p + 1.0 / s_g
    slope_sum = d1_p * q_p - d1_g * q_g  # D_1
    bend = d2_p * q_p**2 - d1_p * q_p**2 / s_p + d2_g * q_g**2 - d1_g * q_g**2 / s_g  # D_2
    curvature = kappa + bend
    sigma = np.clip(-slope_sum / curvature, -(tip_g - s_g) / q_g, (tip_p - s_p) / q_p)
    touching = d0 + slope_sum * sigma + 0.5 * curvature * sigma**2
    return np.where(on_path, touching, d0)


def crack_compliance(model: PairModel, alpha, cycles: int, offsets) -> np.ndarray | None:
    """(cycles, len(alpha), len(offsets)) [m/N]: the compliance a cracked tooth adds to its pair
    (cracked minus whole beam, at the pair's load point), 0 elsewhere; ``None`` without a crack."""
    pair, mesh = model.pair, model.mesh
    if pair.pinion.crack_tooth is None and pair.gear.crack_tooth is None:
        return None
    off = np.asarray(offsets)
    m = np.arange(cycles)[:, None, None]
    action = np.asarray(alpha, dtype=float)[:, None] - off * model.pitch
    (a_p, _), (a_g, _) = model._points(action)
    out = np.zeros((cycles, action.shape[0], off.size))
    args = (pair.youngs_modulus, pair.poisson_ratio, pair.face_width)
    for body, geometry, load_point in ((pair.pinion, mesh.pinion, a_p), (pair.gear, mesh.gear, a_g)):
        if body.crack_tooth is not None:
            extra = cracked_tooth_compliance(
                geometry, load_point, *args, body.crack_depth, body.crack_angle
            ) - tooth_compliance(geometry, load_point, *args)
            out = out + np.where((m + off) % body.teeth == body.crack_tooth, extra, 0.0)
    return out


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
