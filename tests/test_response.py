"""Periodic orbits by shooting and their continuation (gear_fmu.analysis.response).

The references are independent of the continuation: the closed-form frequency response and Floquet
multipliers of a linear mesh, and the stepped sweep (a different algorithm: long transients on the
same kernel) where it has settled.
"""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest

from gear_fmu.cli import main
from gear_fmu.analysis.response import ResponseSettings, SpecialPoint, frequency_response, orbits_at
from gear_fmu.analysis.response_types import least_on_orbit
from gear_fmu.analysis.sweep import SweepSettings, run_sweep

K_LINEAR = 3.0e8  # N/m
EPSILON = 1.0e-6  # m, the first harmonic of the unloaded transmission error
ZETA = 0.05


def _one_harmonic_tables(tables_b137, stiffness_cos: float, epsilon_cos: float) -> dict:
    """B-1.37's tables with K_m = K_LINEAR + stiffness_cos cos x and epsilon = epsilon_cos cos x at
    every torque, no other harmonic."""
    tables = copy.deepcopy(tables_b137)
    for key in ("etc", "no_etc"):
        block = tables[key]
        first = [[1.0] + [0.0] * (len(row) - 1) for row in block["cos"]]
        for name in ("sin", "ute_sin"):
            block[name] = np.zeros_like(block[name]).tolist()
        block["cos"] = (stiffness_cos * np.array(first)).tolist()
        block["ute_cos"] = (epsilon_cos * np.array(first)).tolist()
        block["mean"] = [K_LINEAR] * len(tables["torque"])
        block["ute_mean"] = [0.0] * len(tables["torque"])
    return tables


@pytest.fixture(scope="module")
def linear_tables(tables_b137):
    """Constant K, epsilon = EPSILON cos x, b = 0 (set as a parameter): a linear mesh."""
    return _one_harmonic_tables(tables_b137, 0.0, EPSILON)


def test_a_linear_mesh_gives_its_frequency_response_and_floquet_multipliers(linear_tables):
    """m u'' + c u' + K u = W - m x'^2 epsilon'' with u = q - epsilon, epsilon = a cos x: the DTE's
    first harmonic is |q_1| / a = sqrt(1 + (2 zeta r)^2) / sqrt((1 - r^2)^2 + (2 zeta r)^2), r = w / w_n,
    the higher ones zero, one stable branch without folds, and the multipliers of one
    period T = 1 / f_m are exp((-zeta w_n +- i w_d) T)."""
    mass = linear_tables["equivalent_mass"]
    wn = math.sqrt(K_LINEAR / mass)
    fn = wn / (2 * math.pi)
    settings = ResponseSettings(fmin=0.3 * fn, fmax=1.6 * fn)
    result = frequency_response(linear_tables, 150.0, settings,
                                parameters={"half_backlash": 0.0, "damping_ratio": ZETA})
    # with b = 0 the back flank takes over where u < 0, with the same stiffness: the drive flank's
    # contact is lost (grazing points, and with b = 0 the back flank's contact begins there too) but
    # the mesh stays linear: no fold, doubling or torus
    assert {p.kind for p in result.special_points} <= {"grazing", "back-contact"}
    assert len(result.branches()) == 1 and result.branches()[0]["stable"]
    f = np.array([o.mesh_frequency for o in result.orbits])
    assert f[0] == pytest.approx(settings.fmin) and f[-1] == pytest.approx(settings.fmax)
    r = 2 * math.pi * f / wn
    closed = EPSILON * np.hypot(1, 2 * ZETA * r) / np.hypot(1 - r**2, 2 * ZETA * r)
    first = np.array([o.amplitudes[0] for o in result.orbits])
    assert np.max(np.abs(first / closed - 1)) < 2e-3
    assert np.max(closed) / np.min(closed) > 5  # the resonance is in range
    assert max(max(o.amplitudes[1:]) for o in result.orbits) < 1e-4 * EPSILON
    wd = wn * math.sqrt(1 - ZETA**2)
    for orbit in result.orbits[:: max(1, len(result.orbits) // 10)]:
        period = 1.0 / orbit.mesh_frequency
        expected = np.exp((-ZETA * wn + 1j * wd) * period)
        mu = orbit.multipliers
        assert abs(mu[0]) == pytest.approx(abs(expected), rel=1e-5)
        assert abs(mu[0] - expected) < 1e-5 or abs(mu[0] - expected.conjugate()) < 1e-5
        assert mu[1] == pytest.approx(mu[0].conjugate(), abs=1e-5)


def test_a_mesh_that_never_separates_has_one_stable_branch_without_folds(fmus):
    """B-1.37 with 30 % damping: the teeth never let go (the contact margin stays positive), so
    there is one stable branch through the resonance and no special point."""
    result = frequency_response(fmus["B-1.37"].path, 170.0, parameters={"damping_ratio": 0.3})
    assert [p.kind for p in result.special_points] == []
    assert all(o.stable and o.contact_margin > 0 and not o.separation for o in result.orbits)
    assert all(np.diff([o.mesh_frequency for o in result.orbits]) > 0)  # no turning back


@pytest.fixture(scope="module")
def response_b137(fmus):
    return frequency_response(fmus["B-1.37"].path, 170.0)


def test_the_continuation_finds_both_jumps_folds_and_the_unstable_branch(response_b137):
    """B-1.37 at 170 N.m: the low branch folds at 2603 Hz, the resonant one at 2166 Hz, with an
    unstable branch joining them; the stepped sweep jumps at 2609 and 2163 Hz."""
    kinds = [p.kind for p in response_b137.special_points]
    assert kinds.count("fold") >= 2 and "grazing" in kinds
    unstable = [b for b in response_b137.branches() if not b["stable"]]
    assert unstable and max(len(b["orbits"]) for b in unstable) > 10
    folds = response_b137.folds()
    assert min(abs(f - 2603) for f in folds) < 10 and min(abs(f - 2166) for f in folds) < 10
    # the grazing point (first contact loss) lies on the low branch just before its fold
    grazing = min(p.mesh_frequency for p in response_b137.special_points if p.kind == "grazing")
    assert 2500 < grazing < min(f for f in folds if f > 2500)
    assert response_b137.integrated_cycles < 600 * 2 * 50 / 10  # a tenth of the sweep's cycles


def test_the_stable_branches_are_the_settled_sweep_and_its_jumps_lie_at_the_folds(fmus, response_b137):
    """Every point of the default 600-step sweep (up and down) lies within 1 % of A_rms on a stable
    branch of the continuation (the orbit shot at the sweep's frequency from the nearest orbit of
    each stable branch that spans it), except the one point per jump that lies within a sweep step
    past a fold and has not settled. Each jump the sweep reports lies at a fold: the fold is inside
    the last sweep step over which the sweep still sat on the old branch."""
    path = fmus["B-1.37"].path
    sweep = run_sweep(path, 170.0, SweepSettings(), via="direct")
    spacing = (SweepSettings().fmax - SweepSettings().fmin) / (SweepSettings().steps - 1)
    stable = [b["orbits"] for b in response_b137.branches() if b["stable"]]
    folds = response_b137.folds()
    for branch, sign in ((sweep.up, 1), (sweep.down, -1)):
        targets, starts, owners = [], [], []
        for i, f in enumerate(branch.mesh_frequency):
            for k, orbits in enumerate(stable):
                fs = np.array([o.mesh_frequency for o in orbits])
                if fs.min() <= f <= fs.max():
                    targets.append(f)
                    starts.append(orbits[int(np.argmin(np.abs(fs - f)))])
                    owners.append(i)
        shot = orbits_at(path, 170.0, targets, starts)
        error = np.full(len(branch.mesh_frequency), np.inf)
        for i, orbit in zip(owners, shot):
            error[i] = min(error[i], abs(orbit.arms / branch.arms[i] - 1))
        unsettled = branch.mesh_frequency[error > 0.01]
        assert len(unsettled) <= len(branch.jumps)
        for f in unsettled:  # just past a fold, in the sweep's direction
            assert any(0 < sign * (f - fold) <= spacing for fold in folds), f
        assert np.median(error) < 1e-3
        for jump in branch.jumps:
            before = branch.mesh_frequency[(sign * (jump - branch.mesh_frequency) > 0) & (error < 0.01)]
            last = before[np.argmax(sign * before)]  # the last settled point before the jump
            assert any(0 < sign * (fold - last) <= spacing for fold in folds), (jump, last, folds)


@pytest.mark.parametrize("runtime", ["python", "native"])
def test_the_fmu_path_gives_the_direct_paths_orbits(fmus, response_b137, runtime, module_cache):
    """Shooting through the FMU under fmpy (reset and initialised from each start state) gives the
    orbits of the in-process path: below, on and above the separation, to 1e-9 of A_rms (the same
    kernel; the native runtime gives the Python one's bits)."""
    from gear_fmu.export.cache import cached_fmu
    from model import load_pair

    path = fmus["B-1.37"].path if runtime == "python" else cached_fmu(load_pair("B-1.37"), runtime="native")
    picks = [o for o in response_b137.orbits if 1000 < o.mesh_frequency < 1010][:1]
    picks += [b["orbits"][len(b["orbits"]) // 2] for b in response_b137.branches()[1:3]]
    frequencies = [o.mesh_frequency * 1.001 for o in picks]
    direct = orbits_at(fmus["B-1.37"].path, 170.0, frequencies, picks)
    through = orbits_at(path, 170.0, frequencies, picks, via="fmu")
    assert any(o.separation for o in direct)
    for a, b in zip(direct, through):
        assert b.arms == pytest.approx(a.arms, rel=1e-9)
        assert np.allclose(a.multipliers, b.multipliers, atol=1e-6)
        assert (a.separation, a.back_contact) == (b.separation, b.back_contact)


def test_response_settings_and_parameters_are_checked():
    with pytest.raises(ValueError, match="need 0 < fmin < fmax"):
        ResponseSettings(fmin=3000.0, fmax=2000.0)
    with pytest.raises(ValueError, match="cycles must be an integer in"):
        ResponseSettings(cycles=0)
    with pytest.raises(ValueError, match="set by the response itself"):
        frequency_response({}, 170.0, parameters={"gear_speed": 3.0})
    with pytest.raises(ValueError, match="the torque must be finite and nonzero"):
        frequency_response({}, float("nan"))


def test_cli_response_prints_branches_and_special_points(tmp_path, capsys):
    assert main(["response", "--fmin", "2400", "--fmax", "2800", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {p["kind"] for p in out["special_points"]} >= {"fold"}
    assert any(not b["stable"] for b in out["branches"])
    branch = out["branches"][0]
    assert {"mesh_frequency", "arms", "amplitudes", "multipliers", "separation", "back_contact"} <= set(branch)
    plot = tmp_path / "response.png"
    assert main(["response", "--fmin", "2400", "--fmax", "2800", "--plot", str(plot)]) == 0
    assert plot.stat().st_size > 10_000
    assert "fold at" in capsys.readouterr().out
    assert main(["response", "--fmin", "-1"]) == 2
    assert "--fmin must be a finite mesh frequency > 0 Hz" in capsys.readouterr().err


@pytest.fixture(scope="module")
def mathieu_tables(tables_b137):
    """Constant epsilon = 0, K = K0 (1 + MU cos x), b = 0 (a parameter): the damped Mathieu mesh."""
    return _one_harmonic_tables(tables_b137, MU * K_LINEAR, 0.0)


MU = 0.2
LINEAR = {"half_backlash": 0.0, "damping_ratio": 0.04}


def _mathieu_det(frequency: float, wn: float, zeta: float) -> float:
    """det(M + I) of q'' + 2 zeta wn q' + wn^2 (1 + MU cos(2 pi f t)) q = 0 over one period, by scipy."""
    from scipy.integrate import solve_ivp

    w = 2 * math.pi * frequency

    def rhs(t, y):
        return [y[1], -2 * zeta * wn * y[1] - wn**2 * (1 + MU * math.cos(w * t)) * y[0]]

    columns = [solve_ivp(rhs, (0, 1 / frequency), y0, method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
               for y0 in ([1.0, 0.0], [0.0, 1.0])]
    return float(np.linalg.det(np.array(columns).T + np.eye(2)))


def test_period_doublings_are_the_mathieu_tongue_and_the_switch_follows_the_doubled_orbits(mathieu_tables):
    """Around f_m = 2 f_n the parametric excitation destabilises the orbit: the continuation's two
    period doublings lie where scipy's own Floquet integration of the damped Mathieu equation puts
    det(M + I) = 0 (to 1e-6), and inside them the orbits are unstable. Switching at the lower one
    follows period-doubled orbits: in this linear mesh they stand at the doubling's frequency (the
    branch is vertical), each a fixed point of P^2 but not of P, with the multipliers of P^2 at
    +1 and exp(-4 zeta w_n T) (Liouville: mu_1 mu_2 = exp(-2 zeta w_n T) for P, with mu_1 = -1),
    until they grow past the bound and the switch says why it stopped."""
    from scipy.optimize import brentq

    from gear_fmu.analysis.response import doubled_branch

    mass = mathieu_tables["equivalent_mass"]
    wn = math.sqrt(K_LINEAR / mass)
    fn = wn / (2 * math.pi)
    zeta = LINEAR["damping_ratio"]
    result = frequency_response(mathieu_tables, 150.0, ResponseSettings(fmin=1.8 * fn, fmax=2.2 * fn), parameters=LINEAR)
    doublings = [p for p in result.special_points if p.kind == "period-doubling"]
    assert len(doublings) == 2
    expected = [brentq(_mathieu_det, 1.8 * fn, 2.0 * fn, args=(wn, zeta), xtol=1e-6),
                brentq(_mathieu_det, 2.0 * fn, 2.2 * fn, args=(wn, zeta), xtol=1e-6)]
    found = sorted(p.mesh_frequency for p in doublings)
    assert found == pytest.approx(expected, rel=1e-6)
    inside = [o for o in result.orbits if found[0] + 1 < o.mesh_frequency < found[1] - 1]
    assert inside and not any(o.stable for o in inside)
    low = min(doublings, key=lambda p: p.mesh_frequency)
    doubled = doubled_branch(mathieu_tables, 150.0, result, low, parameters=LINEAR)
    assert doubled.settings.cycles == 2 and "grew past" in doubled.stopped
    orbits = doubled.orbits
    assert len(orbits) > 10
    assert max(abs(o.mesh_frequency / low.mesh_frequency - 1) for o in orbits) < 1e-5
    assert orbits[-1].subharmonic > 10 * orbits[1].subharmonic > 0
    period = 2.0 / low.mesh_frequency
    for orbit in orbits[1::10]:
        mu = sorted(orbit.multipliers, key=lambda m: m.real)
        assert mu[1] == pytest.approx(1.0, abs=1e-4)
        assert mu[0] == pytest.approx(math.exp(-2 * zeta * wn * period), abs=1e-4)
    with pytest.raises(ValueError, match="starts at a period-doubling point"):
        doubled_branch(mathieu_tables, 150.0, result, SpecialPoint("fold", 0.0, 0.0, 0), parameters=LINEAR)


def test_a_coarse_sweep_reports_only_the_jumps_that_the_folds_explain(fmus, response_b137):
    """20 steps, 158 Hz apart: on one branch alone, the superharmonic peak near f_n/3 (sampled once)
    and a steep flank look like jumps. Confirmed by the other direction's hysteresis, each branch
    keeps one jump, and the step it lies on holds a fold of the continuation (2603 Hz for the jump up,
    2166 Hz for the fall), the independent solution."""
    sweep = run_sweep(fmus["B-1.37"].path, 170.0, SweepSettings(steps=20), via="direct")
    folds = response_b137.folds()
    for direction in ("up", "down"):
        branch = getattr(sweep, direction)
        (jump,) = sweep.jumps(direction)
        assert len(branch.jumps) > 1  # alone, the branch shows more (the confirmation matters)
        i = int(np.nonzero(branch.mesh_frequency == jump)[0][0])
        lo, hi = sorted(branch.mesh_frequency[i - 1 : i + 1])
        assert any(lo <= fold <= hi for fold in folds), (direction, lo, hi, folds)
    assert sweep.to_dict()["jump_up"] == sweep.jumps("up")
    # the default grid (600 steps) keeps the sweep's two jumps
    fine = run_sweep(fmus["B-1.37"].path, 170.0, SweepSettings(), via="direct")
    assert [round(f) for f in fine.jumps("up")] == [round(f) for f in fine.up.jumps]
    assert [round(f) for f in fine.jumps("down")] == [round(f) for f in fine.down.jumps]


@pytest.mark.parametrize("samples", [8, 16, 64])
def test_the_least_value_of_a_sampled_harmonic_is_refined_to_its_minimum(samples):
    """A cos(x - phi) + c sampled at N points per period, for phases across one sample spacing: the
    least sample misses the minimum c - A by up to A (1 - cos(pi / N)); the parabola through it and
    its neighbours by (3/8) A (pi / N)^4 at most to leading order (the Taylor expansion in
    least_on_orbit's docstring), reached when the minimum lies halfway between two samples."""
    amplitude, offset = 2.0e-6, 0.5e-6
    x = 2 * math.pi * np.arange(samples) / samples
    worst_raw = worst_refined = 0.0
    for phi in np.linspace(0.0, 2 * math.pi / samples, 17):
        values = amplitude * np.cos(x - phi) + offset
        exact = offset - amplitude
        worst_raw = max(worst_raw, values.min() - exact)
        worst_refined = max(worst_refined, abs(least_on_orbit(values) - exact))
    h = math.pi / samples
    assert worst_raw == pytest.approx(amplitude * (1 - math.cos(h)), rel=1e-2)
    assert 0.3 * amplitude * h**4 <= worst_refined <= 0.4 * amplitude * h**4
    assert least_on_orbit(np.full(8, 2.0)) == 2.0  # no curvature: the least sample as it is


def test_the_first_contact_loss_is_located_between_the_samples(fmus):
    """B-1.37 at 170 N.m: the grazing point with the default contact record (128 samples per cycle,
    refined) lies within 0.02 Hz of the one on a record of 1024 samples per cycle (where the
    parabola's error is 64^2 times smaller): it converges. The least of 16 samples, as the harmonics
    use, put it 3.7 Hz late, and the least of 128 unrefined about 0.05 Hz late. The independent
    check of where contact is lost is the next test."""
    path = fmus["B-1.37"].path

    def grazing(contact_samples):
        settings = ResponseSettings(fmin=2450.0, fmax=2620.0, contact_samples_per_cycle=contact_samples)
        result = frequency_response(path, 170.0, settings)
        points = [p for p in result.special_points if p.kind == "grazing"]
        assert len(points) == 1
        orbits = result.orbits
        i = points[0].index
        # the separation flags change where the margin does: apart past the point, in contact before it
        assert not orbits[i - 1].separation and orbits[i + 1].separation
        return points[0].mesh_frequency

    reference = grazing(1024)
    assert grazing(128) == pytest.approx(reference, abs=0.02)
    assert ResponseSettings().contact_samples_per_cycle == 128


def test_the_back_flank_contact_begins_and_ends_at_special_points(response_b137):
    """B-1.37 at 170 N.m: on the resonant branch the back flank comes into contact and leaves it again;
    each change is a special point whose orbit has a back margin max(-u - b) near zero (within 1 % of
    its change across the point), the orbits before and after it on opposite sides, and their
    back_contact flags with them."""
    points = [p for p in response_b137.special_points if p.kind == "back-contact"]
    assert len(points) >= 2
    for p in points:
        before, at, after = response_b137.orbits[p.index - 1], response_b137.orbits[p.index], response_b137.orbits[p.index + 1]
        scale = abs(before.back_margin) + abs(after.back_margin)
        assert abs(at.back_margin) < 1e-2 * scale
        assert (before.back_margin > 0) != (after.back_margin > 0)
        assert before.back_contact == (before.back_margin > 0) and after.back_contact == (after.back_margin > 0)



def test_the_grazing_point_is_where_an_independent_integration_first_loses_contact(fmus):
    """B-1.37 at 170 N.m: the orbits 0.1 Hz below and above the located grazing point, integrated
    over one period by scipy's DOP853 (tests/reference.py: the equation in q, the contact edges as
    events, nothing of the kernel) from their start states, return to those states, and keep the
    drive flank in contact below (min(u - b) > 0 on 2048 samples) and lose it above. So the first
    contact loss lies within 0.1 Hz of the grazing point (the least of 16 samples put it 3.7 Hz late)."""
    from reference import epsilon, reference_dte
    from test_dynamics import coefficients

    from gear_fmu.fmu_info import tables_from_fmu

    path = fmus["B-1.37"].path
    torque = 170.0
    result = frequency_response(path, torque, ResponseSettings(fmin=2450.0, fmax=2620.0))
    (grazing,) = [p for p in result.special_points if p.kind == "grazing"]
    at = result.orbits[grazing.index]
    f_below, f_above = grazing.mesh_frequency - 0.1, grazing.mesh_frequency + 0.1
    below, above = orbits_at(path, torque, [f_below, f_above], [at, at])
    tables = tables_from_fmu(path)
    harmonics = 4  # the FMU's default
    coef = coefficients(tables, torque, harmonics, ute=True)
    mass, b = tables["equivalent_mass"], tables["half_backlash"]
    damping = 2 * tables["damping_ratio"] * math.sqrt(mass * coef[0])
    load = torque / tables["base_radius_pinion"]
    margins = []
    for orbit, f in ((below, f_below), (above, f_above)):
        rate = 2 * math.pi * f
        times = np.linspace(0.0, 1.0 / f, 2049)
        q, v = reference_dte(coef, harmonics, mass, damping, load, rate, b, orbit.dte, orbit.dte_rate, 0.0, times)
        static = load / coef[0]
        assert abs(q[-1] - q[0]) < 1e-4 * static and abs(v[-1] - v[0]) < 1e-4 * static * rate  # periodic
        u = q - np.array([epsilon(coef, harmonics, rate * t) for t in times])
        margins.append(float(np.min(u - b)))
    print(f"min(u - b) at -0.1 Hz: {margins[0]:.3e} m, at +0.1 Hz: {margins[1]:.3e} m")
    assert margins[0] > 0.0 > margins[1], margins
