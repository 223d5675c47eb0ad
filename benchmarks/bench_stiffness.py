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


def best_of(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times), statistics.median(times)


def baseline_cycle(model, torque, points):
    """Per-point loop: same compliance, gap and Hertz functions, one position at a time."""
    load = torque / model.mesh.pinion.base_radius
    phi1, phi2 = model.contact_bounds(load)
    out = np.empty(points)
    for i, a in enumerate(mesh_positions(model, points)):
        c11, c22, c12, c21 = (float(x[0]) for x in model.compliances(np.array([a])))
        g1, g2 = (float(x[0]) for x in model.gaps(np.array([a])))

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


def main():
    pair = load_pair("B-1.37")
    torque = 170.0
    t_build, _ = best_of(lambda: build_model(pair), repeat=3)
    model = build_model(pair)
    ours = mesh_stiffness(model, torque).mesh_stiffness
    base = baseline_cycle(model, torque, 100)
    assert np.allclose(ours, base, rtol=1e-8), "baseline and vectorised model disagree"

    rows = []
    t_ours, _ = best_of(lambda: mesh_stiffness(model, torque, points=100))
    t_base, _ = best_of(lambda: baseline_cycle(model, torque, 100), repeat=3)
    rows.append(("cycle, P = 100, ETC (model built)", t_ours, t_base))
    t_cold, _ = best_of(lambda: mesh_stiffness(build_model(pair), torque, points=100), repeat=3)
    rows.append(("cycle, P = 100, ETC, incl. ring series", t_cold, t_base + t_build))
    t_ours, _ = best_of(lambda: mesh_stiffness(model, torque, points=1000), repeat=3)
    t_base, _ = best_of(lambda: baseline_cycle(model, torque, 1000), repeat=1)
    rows.append(("cycle, P = 1000, ETC", t_ours, t_base))
    t_cold_1000, _ = best_of(lambda: mesh_stiffness(build_model(pair), torque, points=1000), repeat=3)
    torques = np.linspace(20.0, 200.0, 20)
    t_ours, _ = best_of(lambda: stiffness_table(build_model(pair), torques), repeat=3)
    t_base, _ = best_of(lambda: [baseline_cycle(model, t, 100) for t in torques], repeat=1)
    rows.append(("table, 20 torques x P = 100 (cold)", t_ours, t_base + t_build))

    print(f"gear pair B-1.37, T = {torque} N.m; ring series built in {t_build * 1e3:.1f} ms (once per pair)")
    print(f"{'case':42s} {'ours [ms]':>10s} {'baseline [ms]':>14s} {'ratio':>8s}")
    for name, a, b in rows:
        print(f"{name:42s} {a * 1e3:10.2f} {b * 1e3:14.1f} {b / a:8.1f}x")
    print("paper (Matlab, 4 GHz): 1.33 s per 100-point cycle -> ratio "
          f"{1.33 / rows[1][1]:.0f}x (cold) / {1.33 / rows[0][1]:.0f}x (warm), different machine")
    print("targets: < 20 ms per 100-point cycle, < 0.5 s for the 20-torque table")
    ross_peer(t_cold_1000, rows[2][1])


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
          f"ratio {(t_setup + t_cycle) / ours_cold:.0f}x from nothing (ours {ours_cold * 1e3:.0f} ms incl. ring series), "
          f"{t_cycle / ours_warm:.0f}x cycle only (target >= 100x)")


if __name__ == "__main__":
    main()
