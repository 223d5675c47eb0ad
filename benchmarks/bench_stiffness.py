"""Benchmark of the mesh-stiffness model against a plain per-point loop over the same functions.

    python benchmarks/bench_stiffness.py

Prints wall times and the ratio baseline / ours, all measured in this process. The baseline solves
each mesh position on its own (scalar compliances, scipy's brentq for the load share), which is how
a straightforward implementation of Eqs. 2.15-2.21 loops; ours evaluates all positions at once.
"""

from __future__ import annotations

import math
import statistics
import time

import numpy as np
from scipy.optimize import brentq

from model import build_model, load_pair, mesh_stiffness, stiffness_table
from model.mesh import mesh_positions


def fresh(model):
    """The model with its kept position parts dropped (as right after build_model)."""
    model._memo.clear()
    return model


def best_of(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times), statistics.median(times)


def _two_pair_parts(model, alpha):
    """c11, c22, c12, c21 and g1, g2 of teeth 0 and 1 at mesh positions alpha (the model's own functions)."""
    c = model.compliance_matrix(alpha, (0, 1))
    g = model.tooth_gap(np.asarray(alpha)[..., None] - np.array([0, 1]) * model.pitch)
    return (c[..., 0, 0], c[..., 1, 1], c[..., 0, 1], c[..., 1, 0]), (g[..., 0], g[..., 1])


def baseline_cycle(model, torque, points):
    """Per-point loop: same compliance, gap and Hertz functions, one position at a time (two pairs)."""
    load = torque / model.mesh.pinion.base_radius
    model.contact_bounds(load)
    out = np.empty(points)
    for i, a in enumerate(mesh_positions(model, points)):
        (c11, c22, c12, c21), (g1, g2) = (tuple(float(x[0]) for x in part) for part in _two_pair_parts(model, np.array([a])))

        def residual(f2):
            f1 = load - f2
            d1 = f1 * c11 + float(model._hertz(np.array(f1))) + f2 * c12
            d2 = f2 * c22 + float(model._hertz(np.array(f2))) + f1 * c21
            return (d1 + g1) - (d2 + g2)

        r0, rw = residual(0.0), residual(load)
        if r0 <= 0:
            f2 = 0.0
        elif rw >= 0:
            f2 = load
        else:
            f2 = brentq(residual, 0.0, load, xtol=1e-12 * load)
        f1 = load - f2
        k = 0.0
        for f, c_own, c_other, fo in ((f1, c11, c12, f2), (f2, c22, c21, f1)):
            if f > 0:
                k += f / (f * c_own + float(model._hertz(np.array(f))) + fo * c_other)
        out[i] = k
    return out


def previous_two_pair_cycle(model, torque, points):
    """The two-pair solver this model used before it took n pairs, vectorised as it was.

    Contact bounds from the two-pair zero-force residuals by 4 levels of 33-point bracket
    refinement each, then 64 vectorised bisections of r(F_2) at all positions. Valid only while at
    most two pairs are loaded; it is here to report what the general solver costs.
    """
    load = torque / model.mesh.pinion.base_radius
    mg, pitch = model.mesh, model.pitch

    def start(a):
        (c11, _, _, c21), (_, g2) = _two_pair_parts(model, a)
        return load * (c11 - c21) + model._hertz(load) - g2

    def end(a):
        (_, c22, c12, _), (g1, _) = _two_pair_parts(model, a)
        return load * (c22 - c12) + model._hertz(load) - g1

    def root(fn, lo, hi):
        for _ in range(4):
            x = np.linspace(lo, hi, 33)
            f = fn(x)
            i = np.nonzero(np.sign(f[:-1]) != np.sign(f[1:]))[0][0]
            lo, hi, f_lo, f_hi = x[i], x[i + 1], f[i], f[i + 1]
        return lo - f_lo * (hi - lo) / (f_hi - f_lo)

    phi1 = root(start, mg.beta3 - pitch, mg.beta2)
    phi2 = root(end, mg.beta3, mg.beta2 + pitch)
    alpha = mesh_positions(model, points)
    shift = np.where(alpha >= phi1 + pitch, 1, np.where(alpha <= phi2 - pitch, -1, 0))
    a = alpha - shift * pitch
    (c11, c22, c12, c21), (g1, g2) = _two_pair_parts(model, a)

    def residual(f2):
        f1 = load - f2
        return (f1 * c11 + model._hertz(f1) + f2 * c12 + g1) - (f2 * c22 + model._hertz(f2) + f1 * c21 + g2)

    lo, hi = np.zeros_like(a), np.full_like(a, load)
    r0, rw = residual(lo), residual(hi)
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        pos = residual(mid) > 0.0
        lo, hi = np.where(pos, mid, lo), np.where(pos, hi, mid)
    f2 = np.where(r0 <= 0.0, 0.0, np.where(rw >= 0.0, load, 0.5 * (lo + hi)))
    f1 = load - f2
    d1 = f1 * c11 + model._hertz(f1) + f2 * c12
    d2 = f2 * c22 + model._hertz(f2) + f1 * c21
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(f1 > 0, f1 / d1, 0.0) + np.where(f2 > 0, f2 / d2, 0.0)


def main():
    pair = load_pair("B-1.37")
    torque = 170.0
    t_build, _ = best_of(lambda: build_model(pair), repeat=3)
    model = build_model(pair)
    ours = mesh_stiffness(model, torque).mesh_stiffness
    base = baseline_cycle(model, torque, 100)
    assert np.allclose(ours, base, rtol=1e-8), "baseline and vectorised model disagree"
    assert np.allclose(ours, previous_two_pair_cycle(model, torque, 100), rtol=1e-12), "previous solver disagrees"

    rows = []
    # The model keeps the torque-independent parts of the positions it has solved (model._memo);
    # every timed call here starts with them dropped, so no row profits from an earlier repeat.
    t_ours, _ = best_of(lambda: mesh_stiffness(fresh(model), torque, points=100))
    t_base, _ = best_of(lambda: baseline_cycle(model, torque, 100), repeat=3)
    rows.append(("cycle, P = 100, ETC (model built)", t_ours, t_base))
    t_cold, _ = best_of(lambda: mesh_stiffness(build_model(pair), torque, points=100), repeat=3)
    rows.append(("cycle, P = 100, ETC, incl. ring series", t_cold, t_base + t_build))
    t_ours, _ = best_of(lambda: mesh_stiffness(fresh(model), torque, points=1000), repeat=3)
    t_base, _ = best_of(lambda: baseline_cycle(model, torque, 1000), repeat=1)
    rows.append(("cycle, P = 1000, ETC", t_ours, t_base))
    t_cold_1000, _ = best_of(lambda: mesh_stiffness(build_model(pair), torque, points=1000), repeat=3)
    torques = np.linspace(20.0, 200.0, 20)
    t_table, _ = best_of(lambda: stiffness_table(build_model(pair), torques), repeat=3)
    t_base, _ = best_of(lambda: [baseline_cycle(model, t, 100) for t in torques], repeat=1)
    rows.append(("table, 20 torques x P = 100 (cold)", t_table, t_base + t_build))

    print(f"gear pair B-1.37, T = {torque} N.m; ring series built in {t_build * 1e3:.1f} ms (once per pair)")
    print(f"{'case':42s} {'ours [ms]':>10s} {'baseline [ms]':>14s} {'ratio':>8s}")
    for name, a, b in rows:
        print(f"{name:42s} {a * 1e3:10.2f} {b * 1e3:14.1f} {b / a:8.1f}x")
    print("paper (Matlab, 4 GHz): 1.33 s per 100-point cycle -> ratio "
          f"{1.33 / rows[1][1]:.0f}x (cold) / {1.33 / rows[0][1]:.0f}x (warm), different machine")
    print(f"cold 1000-point cycle from nothing (model built inside): {t_cold_1000 * 1e3:.1f} ms")

    # The n-pair solver against the two-pair solver it replaced, on two-pair cases (same results).
    print("\nn-pair solver vs the previous two-pair solver (two-pair cases, model built, same numbers):")
    for name, t in (("B-1.37", 170.0), ("B-1.75", 100.0)):
        m = build_model(load_pair(name))
        t_new, _ = best_of(lambda: mesh_stiffness(fresh(m), t, points=100))
        t_old, _ = best_of(lambda: previous_two_pair_cycle(m, t, 100))
        print(f"  {name} at {t:g} N.m, P = 100: n-pair {t_new * 1e3:.2f} ms, two-pair {t_old * 1e3:.2f} ms "
              f"(the general solver costs {t_new / t_old:.1f}x)")
    m = build_model(pair)
    t_new, _ = best_of(lambda: stiffness_table(fresh(m), torques), repeat=3)
    t_old, _ = best_of(lambda: [previous_two_pair_cycle(m, t, 100) for t in torques], repeat=3)
    print(f"  B-1.37 20-torque table (model built): n-pair {t_new:.3f} s, two-pair {t_old:.3f} s ({t_new / t_old:.1f}x)")
    print("three loaded pairs (the previous solver cannot do these):")
    for name, t in (("A", 100.0), ("B-1.75", 340.0)):
        m = build_model(load_pair(name))
        t_new, _ = best_of(lambda: mesh_stiffness(fresh(m), t, points=100))
        t_tab, _ = best_of(lambda: stiffness_table(fresh(m), np.linspace(10.0, t, 20)), repeat=3)
        print(f"  {name} at {t:g} N.m: P = 100 cycle {t_new * 1e3:.2f} ms; 20-torque table 10-{t:g} N.m {t_tab:.3f} s")
    growth(pair, torque)
    ross_peer(t_cold_1000, rows[2][1])
    relief_contact()


def relief_contact() -> None:
    """The exact contact of modified flanks (model.flank_contact) against the conjugate-point rule,
    whose gap is a closed form: the cheapest a relieved gap can be. Issue: a table within 1.5x."""
    from gear_fmu.export.build import DEFAULT_TORQUE_RANGE, DEFAULT_TORQUES
    from model import ModelOptions
    from model.flank_contact import modified_gap

    print("\nrelieved pairs, an FMU's torque table (B-1.37, "
          f"{DEFAULT_TORQUES} torques {DEFAULT_TORQUE_RANGE[0]:g}-{DEFAULT_TORQUE_RANGE[1]:g} N.m, P = 100):")
    torques = np.linspace(*DEFAULT_TORQUE_RANGE, DEFAULT_TORQUES)
    cases = {"20 um linear, both tips from 153.0 mm": {"tip_relief": 20e-6, "tip_relief_start_diameter": 0.1530},
             "pinion root 15 um + gear tip 10 um": {"pinion.root_relief": 15e-6, "pinion.root_relief_start_diameter": 0.1475,
                                                    "gear.tip_relief": 10e-6, "gear.tip_relief_start_diameter": 0.1535},
             "10 um parabolic, pinion tip": {"pinion.tip_relief": 10e-6, "pinion.tip_relief_start_diameter": 0.1530,
                                             "pinion.tip_relief_shape": "parabolic"}}
    started = time.perf_counter()
    first = build_model(load_pair("B-1.37", cases["pinion root 15 um + gear tip 10 um"]))
    modified_gap(first.mesh, first.relief_pinion, first.relief_gear, np.array([0.3]))
    print(f"  first call in this process (numba loads or compiles its code): {(time.perf_counter() - started) * 1e3:.0f} ms")
    for name, overrides in cases.items():
        relieved = load_pair("B-1.37", overrides)
        t = {rule: best_of(lambda: stiffness_table(build_model(relieved, ModelOptions(relief_contact=rule)), torques),
                           repeat=5)[0] for rule in ("conjugate", "exact")}
        print(f"  {name:40s} conjugate {t['conjugate'] * 1e3:6.1f} ms, exact {t['exact'] * 1e3:6.1f} ms "
              f"-> {t['exact'] / t['conjugate']:.2f}x")
    lo, hi = first.search_window()
    rule = build_model(first.pair, ModelOptions(relief_contact="conjugate"))
    for n in (10, 1000):
        a = np.linspace(lo, hi, n)
        t_gap, _ = best_of(lambda: first.tooth_gap(a), repeat=5)
        t_rule, _ = best_of(lambda: rule.tooth_gap(a), repeat=5)
        print(f"  tooth_gap at {n:4d} positions: exact {t_gap * 1e6:6.0f} us, conjugate rule {t_rule * 1e6:6.0f} us "
              f"-> {t_gap / t_rule:.1f}x")


def growth(pair, torque: float) -> None:
    """The ring series against its brute-force sum, and how a cycle and a table grow with their size."""
    from model.foundation import ring_compliance
    from model.geometry import mesh_geometry

    g = mesh_geometry(pair)
    args = (g.pinion, pair.youngs_modulus, pair.poisson_ratio, pair.face_width, build_model(pair).plane)
    t_tail, _ = best_of(lambda: ring_compliance(*args), repeat=5)
    t_brute, _ = best_of(lambda: ring_compliance(*args, method="brute"), repeat=3)
    tail, brute = ring_compliance(*args), ring_compliance(*args, method="brute")
    diff = float(np.max(np.abs(tail.shifted - brute.shifted)) / np.max(np.abs(brute.local)))
    print(f"\nring series of one body: {tail.terms} orders + closed-form tail {t_tail * 1e3:.2f} ms, brute force "
          f"{brute.terms} orders {t_brute * 1e3:.1f} ms -> {t_brute / t_tail:.0f}x; they differ by {diff:.1e} of the largest "
          f"coefficient (tolerance 1e-6)")
    model = build_model(pair)
    print("cost growth, model built, no position parts kept (time per unit in brackets):")
    cycle = []
    for points in (100, 1000, 10000):
        t, _ = best_of(lambda: mesh_stiffness(fresh(model), torque, points=points), repeat=3)
        cycle.append((points, t))
    print("  cycle     " + "   ".join(f"P = {p:5d}: {t * 1e3:7.2f} ms ({t / p * 1e6:5.2f} us/point)" for p, t in cycle))
    table = []
    for n in (5, 20, 80):
        torques = np.linspace(20.0, 200.0, n)
        t, _ = best_of(lambda: stiffness_table(fresh(model), torques), repeat=3)
        table.append((n, t))
    print("  table     " + "   ".join(f"{n:2d} torques: {t * 1e3:7.2f} ms ({t / n * 1e3:5.2f} ms/torque)" for n, t in table))
    print(f"  growth from the smallest to the largest: cycle x{cycle[-1][1] / cycle[0][1]:.1f} for x100 points, "
          f"table x{table[-1][1] / table[0][1]:.1f} for x16 torques (1.0 per unit = linear)")
    torques = np.linspace(20.0, 200.0, 20)
    t_batch, _ = best_of(lambda: stiffness_table(build_model(pair), torques), repeat=3)
    t_batch_built, _ = best_of(lambda: stiffness_table(fresh(model), torques), repeat=5)

    def one_at_a_time():
        m = build_model(pair)
        for t in torques:
            m._memo.clear()  # nothing kept between torques, as before this change
            mesh_stiffness(m, float(t))

    t_single, _ = best_of(one_at_a_time, repeat=3)
    print(f"20-torque table: {t_batch_built * 1e3:.1f} ms with the model built (target <= 50 ms), {t_batch * 1e3:.1f} ms cold; "
          f"one torque at a time with nothing kept, cold: {t_single * 1e3:.1f} ms -> {t_single / t_batch:.1f}x")


def ross_peer(ours_cold: float, ours_warm: float) -> None:
    """ROSS's GearElementTVMS/Mesh on pair B (ha* 1, R_int 22.5 mm), 1000 points, if ROSS is installed.

    ROSS is not a dependency; install it by hand (``pip install ross-rotordynamics``) to compare.
    Its model is simpler (no ETC, no adjacent-tooth coupling), so this is a cost comparison only.
    """
    try:
        from ross.gear_element import GearElementTVMS, Mesh
        from ross.materials import Material
    except Exception as exc:  # not installed, or its plotly pin broken
        print(f"ROSS peer: not available ({type(exc).__name__}); skipped")
        return
    steel = Material(name="bench_steel", rho=7850.0, E=206.8e9, Poisson=0.3)
    gear = lambda n: GearElementTVMS(n=n, material=steel, width=0.02, bore_diameter=0.045, module=0.003, n_teeth=50, pr_angle=math.radians(20))
    t = time.perf_counter()
    mesh = Mesh(gear(0), gear(2))
    t_setup = time.perf_counter() - t
    t = time.perf_counter()
    mesh.get_stiffness_for_mesh_period(n_mesh_period=1, n_points=1000)
    t_cycle = time.perf_counter() - t
    print(f"ROSS peer, 1000-point cycle of pair B: setup {t_setup:.2f} s + cycle {t_cycle:.2f} s; "
          f"ratio {(t_setup + t_cycle) / ours_cold:.0f}x from nothing (target >= 100x; ours {ours_cold * 1e3:.1f} ms incl. "
          f"ring series), {t_cycle / ours_warm:.0f}x cycle only")


if __name__ == "__main__":
    main()
