"""The whole frequency response of the mesh: periodic orbits by shooting, continued in frequency.

A stepped sweep (:mod:`gear_fmu.analysis.sweep`) follows whichever stable branch its direction leads it
along and jumps where that branch ends. Here the periodic orbits themselves are the unknowns, so
the unstable branch between the jumps and the folds where they happen come out too (the picture of
Kahraman and Singh, J. Sound Vib. 142 (1990) 49-75, drawn there by harmonic balance).

**Period map.** The mesh equation is periodic in the mesh phase x (period 2 pi for a Fourier FMU,
2 pi L over L mesh cycles for a hunting-period one), and at a mesh frequency f_m the phase turns
at x' = 2 pi f_m. Starting at x = 0 from z0 = (q, dq/dt), ``cycles`` mesh periods T = cycles / f_m
later the mesh is at P(z0, f_m): the same kernel step as the FMU's doStep of T, from the state an
FMU initialised with ``static_start = false``, ``initial_dte = q``, ``initial_dte_rate = dq/dt``
and ``initial_mesh_phase = 0`` holds. A periodic orbit is a fixed point, P(z0, f_m) = z0.

**Shooting.** Newton's method on R(z0, f_m) = P(z0, f_m) - z0 with the Jacobian by forward
differences (relative step 1e-7 of the scaled unknowns). The contact edges make P piecewise smooth;
the kernel locates each edge on the cubic Hermite interpolant of u = q - epsilon, so a perturbed
start crosses the same edges at shifted times and the difference quotient includes the saltation
of each crossing (the jump of the flow's Jacobian there) without writing it down. Where an orbit
grazes an edge, P is not differentiable; the continuation then takes smaller steps through it.

**Stability.** The monodromy matrix M = dP/dz0 at the orbit: its eigenvalues are the Floquet
multipliers mu, and the orbit is stable when every |mu| < 1. For a linear damped mesh they are
exp((-zeta w_n +- i w_d) T) (``tests/test_response.py``).

**Continuation.** Pseudo-arclength (Keller 1977) on y = (q / q_s, (dq/dt) / v_s, f_m / f_n) with
q_s the static deflection, v_s = 2 pi f_n q_s: predictor y + ds t along the unit tangent t (the
cross product of the two rows of dR/dy, oriented like the previous one), corrector on
[R(y); t . (y - y_pred)] = 0 by quasi-Newton steps from the last orbit's Jacobian with Broyden's
rank-one updates of its inverse, the step ds grown or halved by the corrector's iterations.

**Special points**, where an indicator changes sign between consecutive orbits, each located on
the curve by regula falsi (Illinois) in the arclength and inserted among the orbits:

* fold (saddle-node): df_m/ds (one real multiplier crosses +1 there);
* period doubling: det(M + I) (a real multiplier crosses -1);
* torus (Neimark-Sacker): |mu| - 1 of a complex pair;
* grazing: the least margin of contact over the orbit, min (u - b) on the drive flank (the first
  contact loss on the branch), from the orbit's samples refined by a parabola through the least
  one (:func:`gear_fmu.analysis.response_types.least_on_orbit`);
* back contact: the largest overlap of the back flank, max (-u - b) = -min (u - b) - 2 b (where the
  back flank starts or stops touching along the branch).

**Period-doubled orbits** (:func:`doubled_branch`): at a period doubling P^2 has a pitchfork; the
doubled branch leaves along the eigenvector of the multiplier -1 and is continued on P^2.

The harmonics A_1..A_3 and A_rms come from ``samples_per_cycle`` samples of q over the orbit's
period by the same exact DFT as the sweep (:func:`gear_fmu.analysis.harmonics.harmonic_amplitudes`), so a
stable orbit and a settled sweep point at the same frequency give the same numbers.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from gear_fmu.analysis.harmonics import harmonic_amplitudes
from gear_fmu.analysis.period_map import DirectPeriodMap, FmuPeriodMap, check_parameters, period_map
from gear_fmu.analysis.response_types import Orbit, ResponseResult, ResponseSettings, SpecialPoint, least_on_orbit
from gear_fmu.analysis.sweep import table_natural_frequency
from gear_fmu.fmu_info import tables_from_fmu

__all__ = [
    "ResponseSettings",
    "Orbit",
    "SpecialPoint",
    "ResponseResult",
    "DirectPeriodMap",
    "FmuPeriodMap",
    "period_map",
    "shoot",
    "continue_orbits",
    "frequency_response",
    "orbits_at",
    "doubled_branch",
]


# ------------------------------------------------------------------ shooting and continuation


@dataclass(frozen=True)
class _Scales:
    dte: float  # [m]
    rate: float  # [m/s]
    frequency: float  # [Hz]

    def unknowns(self, q: float, v: float, f: float) -> np.ndarray:
        return np.array([q / self.dte, v / self.rate, f / self.frequency])

    def values(self, y: np.ndarray) -> tuple[float, float, float]:
        return float(y[0] * self.dte), float(y[1] * self.rate), float(y[2] * self.frequency)


_DIFFERENCE = 1e-7  # forward-difference step of the scaled unknowns


_CORRECTOR_ITERATIONS = 12  # corrector iterations before the step is halved


def _evaluation_errors() -> tuple[type[BaseException], ...]:
    from fmpy.fmi1 import FMICallException

    from gear_fmu.systems.host import FMUInitializationError

    return (RuntimeError, FMICallException, FMUInitializationError)


_EVALUATION_ERRORS = _evaluation_errors()  # what a period map raises for a start it cannot run
_EASY, _HARD = 6, 10  # corrector iterations below which the step grows, above which it shrinks


def _residual(pmap, z: np.ndarray, scales: _Scales, cycles: int) -> np.ndarray:
    """R(z) = P(z0, f) - z0, scaled (2)."""
    q, v, f = scales.values(z)
    end_q, end_v = pmap.end_state(q, v, f, cycles)
    return np.array([(end_q - q) / scales.dte, (end_v - v) / scales.rate])


def _residual_and_jacobian(pmap, y: np.ndarray, scales: _Scales, cycles: int) -> tuple[np.ndarray, np.ndarray]:
    """R(y) (scaled, 2) and dR/dy (2 x 3) by forward differences."""
    r = _residual(pmap, y, scales, cycles)
    jac = np.empty((2, 3))
    for j in range(3):
        z = y.copy()
        h = _DIFFERENCE * max(1.0, abs(y[j]))
        z[j] += h
        jac[:, j] = (_residual(pmap, z, scales, cycles) - r) / h
    return r, jac


def shoot(
    pmap,
    frequency: float,
    guess: tuple[float, float],
    scales: _Scales,
    cycles: int = 1,
    tolerance: float = 1e-9,
    max_iterations: int = 30,
) -> tuple[np.ndarray, np.ndarray]:
    """The periodic orbit at a fixed mesh frequency [Hz] by Newton from ``guess`` (q [m], dq/dt [m/s]):
    the scaled unknowns y and dR/dy there. Raises RuntimeError if Newton does not converge."""
    y = scales.unknowns(guess[0], guess[1], frequency)
    for _ in range(max_iterations):
        r, jac = _residual_and_jacobian(pmap, y, scales, cycles)
        step = np.linalg.solve(jac[:, :2], -r)
        y[:2] += step
        if np.max(np.abs(step)) < tolerance:
            return y, jac
    raise RuntimeError(f"shooting did not converge at {frequency:g} Hz in {max_iterations} Newton iterations")


def _tangent(jac: np.ndarray, previous: np.ndarray | None) -> np.ndarray:
    """The unit null vector of dR/dy (the cross product of its rows), along ``previous`` (or +f)."""
    a, b = jac[0], jac[1]
    t = np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])
    t /= np.linalg.norm(t)
    if previous is None:
        return t if t[2] > 0 else -t
    return t if np.dot(t, previous) >= 0 else -t


def _monodromy(jac: np.ndarray) -> np.ndarray:
    """dP/dz0 from dR/dy (R = P - z, the scaling a similarity that leaves the eigenvalues)."""
    return jac[:, :2] + np.eye(2)


def _eigenvalues(m: np.ndarray) -> tuple[complex, complex]:
    """The eigenvalues of a 2 x 2 matrix, the larger modulus first: tr/2 +- sqrt((tr/2)^2 - det)."""
    half = 0.5 * float(m[0, 0] + m[1, 1])
    det = float(m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0])
    root = complex(half * half - det) ** 0.5
    a, b = half + root, half - root
    return (a, b) if abs(a) >= abs(b) else (b, a)


def _orbit(pmap, y: np.ndarray, jac: np.ndarray, scales: _Scales, settings: ResponseSettings, cycles: int) -> Orbit:
    q, v, f = scales.values(y)
    mu = _eigenvalues(_monodromy(jac))
    samples, margin, contact = pmap.samples(q, v, f, cycles, settings.samples_per_cycle)
    if settings.contact_samples_per_cycle > settings.samples_per_cycle:  # a finer record for the contact
        _, margin, contact = pmap.samples(q, v, f, cycles, settings.contact_samples_per_cycle)
    least = least_on_orbit(margin)  # min(u - b) between the samples too
    back = -least - 2.0 * pmap.half_backlash  # max(-u - b): where u is least
    amplitudes = harmonic_amplitudes(samples, settings.samples_per_cycle)  # mesh orders 1..3 over whole cycles
    mean = float(samples.mean())
    subharmonic = 0.0
    if cycles % 2 == 0:  # order 1/2: bin cycles / 2 of the DFT over the record
        j = np.arange(len(samples))
        subharmonic = float(2.0 * abs(np.exp(-1j * np.pi * j / settings.samples_per_cycle) @ samples) / len(samples))
    return Orbit(
        mesh_frequency=f,
        dte=q,
        dte_rate=v,
        multipliers=(complex(mu[0]), complex(mu[1])),
        amplitudes=tuple(float(a) for a in amplitudes),  # type: ignore[arg-type]
        mean_dte=mean,
        rms=float(np.sqrt(np.mean((samples - mean) ** 2))),
        separation=bool(np.any(contact == 0)) or least < 0.0,
        back_contact=bool(np.any(contact == -1)) or back > 0.0,
        contact_margin=least,
        cycles=cycles,
        subharmonic=subharmonic,
        back_margin=back,
    )


def _correct(
    pmap,
    scales: _Scales,
    cycles: int,
    settings: ResponseSettings,
    jac: np.ndarray,
    row: np.ndarray,
    anchor: np.ndarray,
    sigma: float,
) -> tuple[np.ndarray | None, int]:
    """Solve R(z) = 0 and row . (z - anchor) = sigma from z = anchor + sigma row: quasi-Newton, the
    Jacobian ``jac`` of a nearby orbit (with ``row`` it is regular), its inverse updated by
    Broyden's good rank-one formula after each step. (z, iterations), or (None, iterations)."""
    try:
        inverse = np.linalg.inv(np.vstack([jac, row]))
    except np.linalg.LinAlgError:
        return None, 0
    z = anchor + sigma * row
    try:
        r = _residual(pmap, z, scales, cycles)
    except _EVALUATION_ERRORS:  # a start the FMU refuses or a period that diverges: no step
        return None, 0
    value = np.array([r[0], r[1], np.dot(row, z - anchor) - sigma])
    for iterations in range(1, _CORRECTOR_ITERATIONS + 1):
        step = -inverse @ value
        z = z + step
        if not np.all(np.isfinite(z)):
            return None, iterations
        if np.max(np.abs(step)) < settings.tolerance:
            return z, iterations
        try:
            r = _residual(pmap, z, scales, cycles)
        except _EVALUATION_ERRORS:
            return None, iterations
        new = np.array([r[0], r[1], np.dot(row, z - anchor) - sigma])
        change = inverse @ (new - value)
        denominator = float(step @ change)
        if denominator != 0.0:
            inverse += np.outer(step - change, step @ inverse) / denominator
        value = new
    return None, _CORRECTOR_ITERATIONS


@dataclass
class _Point:
    """An orbit on the curve with what the continuation needs of it."""

    y: np.ndarray  # scaled unknowns
    jac: np.ndarray  # dR/dy
    tangent: np.ndarray
    orbit: Orbit


def _point(
    pmap, y: np.ndarray, previous: np.ndarray | None, scales: _Scales, settings: ResponseSettings, cycles: int
) -> _Point:
    _, jac = _residual_and_jacobian(pmap, y, scales, cycles)
    return _Point(y, jac, _tangent(jac, previous), _orbit(pmap, y, jac, scales, settings, cycles))


def continue_orbits(
    pmap, scales: _Scales, settings: ResponseSettings, guess: tuple[float, float], cycles: int
) -> tuple[list[_Point], str]:
    """Pseudo-arclength continuation from the orbit at settings.fmin: the points, and why it stopped."""
    y, _ = shoot(pmap, settings.fmin, guess, scales, cycles, settings.tolerance)
    return _continue([_point(pmap, y, None, scales, settings, cycles)], pmap, scales, settings, cycles)


def _continue(
    points: list[_Point], pmap, scales: _Scales, settings: ResponseSettings, cycles: int, stop=None
) -> tuple[list[_Point], str]:
    """Continue from the last of ``points`` along its tangent; ``stop(point)`` may end it with a
    reason (a string)."""
    ds = settings.step
    lo, hi = settings.fmin / scales.frequency, settings.fmax / scales.frequency
    while len(points) < settings.max_points:
        last = points[-1]
        z, iterations = _correct(pmap, scales, cycles, settings, last.jac, last.tangent, last.y, ds)
        if z is None or np.linalg.norm(z - last.y) > 2.0 * ds:  # a jump to another branch is no step
            ds *= 0.5
            if ds < settings.min_step:
                return points, f"the corrector failed at {last.orbit.mesh_frequency:.1f} Hz"
            continue
        if not lo <= z[2] <= hi:  # the last orbit at the end of the range it left
            end = settings.fmax if z[2] > hi else settings.fmin
            q, v, _ = scales.values(z)
            y, _ = shoot(pmap, end, (q, v), scales, cycles, settings.tolerance)
            points.append(_point(pmap, y, last.tangent, scales, settings, cycles))
            return points, f"left the frequency range at {end:g} Hz"
        points.append(_point(pmap, z, last.tangent, scales, settings, cycles))
        reason = stop(points[-1]) if stop is not None else None
        if reason:
            return points, reason
        if iterations <= _EASY:
            ds = min(ds * 1.5, settings.max_step)
        elif iterations >= _HARD:
            ds = max(ds * 0.5, settings.min_step)
    return points, f"reached max_points = {settings.max_points}"


# What changes sign at each kind of special point, from a point on the curve.
_VERTICAL = 1e-6  # |df/ds| below which a branch counts as vertical: no fold from round-off


def _fold_indicator(point: _Point) -> float:
    slope = float(point.tangent[2])  # df/ds
    return slope if abs(slope) > _VERTICAL else math.nan


def _doubling_indicator(point: _Point) -> float:
    return float(np.real(np.prod(np.array(point.orbit.multipliers) + 1.0)))  # det(M + I)


def _torus_indicator(point: _Point) -> float:
    mu = point.orbit.multipliers[0]
    return abs(mu) - 1.0 if mu.imag != 0.0 else math.nan  # a complex pair on the unit circle


def _grazing_indicator(point: _Point) -> float:
    return point.orbit.contact_margin


def _back_contact_indicator(point: _Point) -> float:
    return point.orbit.back_margin


INDICATORS = {
    "fold": _fold_indicator,
    "period-doubling": _doubling_indicator,
    "torus": _torus_indicator,
    "grazing": _grazing_indicator,
    "back-contact": _back_contact_indicator,
}
_LOCATE_ITERATIONS = 8  # regula falsi steps on a special point


def _locate(pmap, a: _Point, b: _Point, indicator, scales: _Scales, settings: ResponseSettings, cycles: int) -> _Point:
    """The point between a and b on the curve where ``indicator`` is zero: the Illinois variant of
    regula falsi in sigma = t_a . (y - y_a), each trial a corrected orbit on the curve; the
    bracketing point nearer the root when a trial fails (a grazing point is not differentiable)."""
    ga, gb = indicator(a), indicator(b)
    lo, hi = 0.0, float(np.dot(a.tangent, b.y - a.y))
    best = a if abs(ga) < abs(gb) else b
    side = 0
    for _ in range(_LOCATE_ITERATIONS):
        sigma = lo + ga / (ga - gb) * (hi - lo)
        z, _ = _correct(pmap, scales, cycles, settings, a.jac, a.tangent, a.y, sigma)
        if z is None:
            break
        trial = _point(pmap, z, a.tangent, scales, settings, cycles)
        g = indicator(trial)
        if not math.isfinite(g):
            break
        best = trial
        if g == 0.0 or abs(hi - lo) < settings.tolerance:
            break
        if (g > 0) == (ga > 0):
            lo, ga = sigma, g
            if side == -1:
                gb *= 0.5
            side = -1
        else:
            hi, gb = sigma, g
            if side == 1:
                ga *= 0.5
            side = 1
    return best


def _special_points(
    pmap, points: list[_Point], scales: _Scales, settings: ResponseSettings, cycles: int
) -> tuple[list[_Point], list[SpecialPoint]]:
    """The special points between consecutive points, each located on the curve and inserted
    there: (all points in arclength order, the special points with their index among them)."""
    merged: list[_Point] = []
    found: list[SpecialPoint] = []
    for i, a in enumerate(points):
        merged.append(a)
        if i + 1 == len(points):
            break
        b = points[i + 1]
        located = []
        for kind, indicator in INDICATORS.items():
            ga, gb = indicator(a), indicator(b)
            if math.isfinite(ga) and math.isfinite(gb) and ga * gb < 0:
                at = _locate(pmap, a, b, indicator, scales, settings, cycles)
                located.append((float(np.dot(a.tangent, at.y - a.y)), kind, at))
        for _, kind, at in sorted(located, key=lambda item: item[0]):
            if at is not a and at is not b:
                merged.append(at)
            found.append(SpecialPoint(kind, at.orbit.mesh_frequency, at.orbit.arms, len(merged) - 1))
    return merged, found


def _setup(source, torque: float, settings: ResponseSettings, via: str, etc: bool, parameters: dict | None):
    """(tables, f_n, the period map, scales, cycles per orbit) of a source at a torque."""
    if not (math.isfinite(torque) and torque != 0.0):
        raise ValueError(f"the torque must be finite and nonzero N.m (got {torque}): the orbits need a loaded mesh")
    check_parameters(parameters)
    tables = source if isinstance(source, dict) else tables_from_fmu(source)
    fn = table_natural_frequency(tables, torque, etc)
    pmap = period_map(source, torque, etc, via, parameters)
    hunting = int(tables["hunting"]["cycles"]) if "hunting" in tables else 1
    k0 = float(np.interp(abs(torque), tables["torque"], tables["etc" if etc else "no_etc"]["mean"]))
    static = pmap.half_backlash + abs(torque) / tables["base_radius_pinion"] / k0
    return tables, fn, pmap, _Scales(static, 2 * math.pi * fn * static, fn), settings.cycles * hunting


def orbits_at(
    source,
    torque: float,
    frequencies,
    starts,
    settings: ResponseSettings | None = None,
    via: str = "direct",
    etc: bool = True,
    parameters: dict | None = None,
) -> list[Orbit]:
    """The periodic orbit at each mesh frequency [Hz] of ``frequencies``, shot (Newton at fixed
    frequency) from the start state of the matching orbit of ``starts`` (an :class:`Orbit` of a
    continuation, or a (q [m], dq/dt [m/s]) pair): the orbits of one branch at chosen frequencies."""
    settings = settings or ResponseSettings()
    _, _, pmap, scales, cycles = _setup(source, torque, settings, via, etc, parameters)
    out = []
    try:
        for f, start in zip(frequencies, starts, strict=True):
            guess = (start.dte, start.dte_rate) if isinstance(start, Orbit) else tuple(start)
            y, jac = shoot(pmap, float(f), guess, scales, cycles, settings.tolerance)
            out.append(_orbit(pmap, y, jac, scales, settings, cycles))
    finally:
        pmap.close()
    return out


def _traced(
    source, torque: float, settings: ResponseSettings, via: str, etc: bool, parameters: dict | None, curve
) -> ResponseResult:
    """A continuation run on a fresh period map: ``curve(pmap, scales, cycles)`` gives the points and
    why it stopped; the special points are located on them and the result assembled."""
    started = time.perf_counter()
    tables, fn, pmap, scales, cycles = _setup(source, torque, settings, via, etc, parameters)
    try:
        points, stopped = curve(pmap, scales, cycles)
        points, special = _special_points(pmap, points, scales, settings, cycles)
    finally:
        pmap.close()
    return ResponseResult(
        pair=str(tables["pair"]),
        torque=float(torque),
        etc=bool(etc),
        natural_frequency=fn,
        settings=settings,
        via=via,
        orbits=[p.orbit for p in points],
        special_points=special,
        integrated_cycles=pmap.integrated_cycles,
        elapsed_seconds=time.perf_counter() - started,
        stopped=stopped,
    )


_UNBOUNDED = 20.0  # static deflections: a doubled branch grown past this has no nonlinearity to bound it


def doubled_branch(
    source,
    torque: float,
    response: ResponseResult,
    point: SpecialPoint,
    settings: ResponseSettings | None = None,
    via: str = "direct",
    etc: bool = True,
    parameters: dict | None = None,
) -> ResponseResult:
    """Switch at the period-doubling ``point`` of ``response`` onto the branch of period-doubled
    orbits and continue it (the orbits span 2 ``response.settings.cycles`` mesh cycles).

    At the point, P has the multiplier -1 with eigenvector v, so P^2 has a pitchfork there: the
    period-1 orbit goes on as a fixed point of P^2, and the doubled branch leaves it along (v, 0) in
    (z, f_m), whichever side of f_m it then turns to. The first doubled orbit is the corrected
    point on P^2 at arclength ``settings.step`` along (v, 0); the continuation then goes on as
    usual and stops where the branch leaves the range or rejoins the period-1 branch (the orbit is
    again a fixed point of P, at another period doubling). The special points are those of P^2."""
    if point.kind != "period-doubling":
        raise ValueError(f"a doubled branch starts at a period-doubling point (got a {point.kind})")
    base = response.settings
    settings = settings or dataclasses.replace(base, cycles=2 * base.cycles)
    if settings.cycles != 2 * base.cycles:
        raise ValueError(f"the doubled orbits span {2 * base.cycles} cycles (settings.cycles is {settings.cycles})")
    orbit = response.orbits[point.index]

    def curve(pmap, scales: _Scales, cycles: int):
        single = cycles // 2
        y = scales.unknowns(orbit.dte, orbit.dte_rate, orbit.mesh_frequency)
        _, jac = _residual_and_jacobian(pmap, y, scales, single)
        values, vectors = np.linalg.eig(_monodromy(jac))
        v = np.real(vectors[:, int(np.argmin(np.abs(values + 1.0)))])
        row = np.array([v[0], v[1], 0.0]) / np.linalg.norm(v)
        _, jac2 = _residual_and_jacobian(pmap, y + settings.step * row, scales, cycles)  # off the pitchfork
        z, _ = _correct(pmap, scales, cycles, settings, jac2, row, y, settings.step)
        if z is None:
            raise RuntimeError(f"no period-doubled orbit next to the period doubling at {point.mesh_frequency:.1f} Hz")

        def ended(p: _Point) -> str | None:
            r = _residual(pmap, p.y, scales, single)
            if np.max(np.abs(r)) < 1e3 * settings.tolerance:
                return f"rejoined the period-1 branch at {p.orbit.mesh_frequency:.1f} Hz"
            if max(abs(p.orbit.dte), p.orbit.subharmonic) > _UNBOUNDED * scales.dte:
                return (
                    f"the doubled orbits grew past {_UNBOUNDED:g} static deflections at {p.orbit.mesh_frequency:.1f} Hz "
                    "without saturating (the back flank makes a large-amplitude mesh linear, and a linear "
                    "parametric resonance has no bound)"
                )
            return None

        first = _point(pmap, z, row, scales, settings, cycles)
        return _continue([first], pmap, scales, settings, cycles, stop=ended)

    return _traced(source, torque, settings, via, etc, parameters, curve)


def frequency_response(
    source,
    torque: float,
    settings: ResponseSettings | None = None,
    via: str = "direct",
    etc: bool = True,
    parameters: dict | None = None,
) -> ResponseResult:
    """The periodic orbits of the mesh from ``settings.fmin`` to ``settings.fmax`` at ``torque``
    [N m], stable and unstable, with their folds, period doublings, tori and grazing points.

    ``source`` is an FMU path (``via="direct"`` or ``"fmu"``) or its tables (``via="direct"``);
    ``parameters`` are further FMU parameters (damping_ratio, half_backlash, harmonics, ...)."""
    settings = settings or ResponseSettings()

    def curve(pmap, scales: _Scales, cycles: int):
        guess = (math.copysign(scales.dte, torque), 0.0)  # the static deflection
        return continue_orbits(pmap, scales, settings, guess, cycles)

    return _traced(source, torque, settings, via, etc, parameters, curve)
