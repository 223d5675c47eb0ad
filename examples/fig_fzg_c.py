"""FZG type C, a shifted test pair, at the FZG load stages LS 6 (135.3 N.m) and LS 9 (302.0 N.m):
its mesh stiffness, static transmission error and compliance parts, and stepped sweeps through its
FMU in both runtimes (the Python reference and the native C one, which must agree bit for bit)."""

import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from _common import output_path
from gear_fmu.export.build import default_torque_range
from gear_fmu.export.cache import cached_fmu
from gear_fmu.analysis.sweep import SweepSettings, resonance_range, run_sweep
from model import build_model, load_pair, mesh_geometry, mesh_stiffness
from model.capacity import pitch_contact_stress
from model.plots import save
from model.terms import PARTS, compliance_terms

LOAD_STAGES = {"LS 6": 135.3, "LS 9": 302.0}  # pinion torque [N m] (DIN ISO 14635-1)


def main(argv=None):
    path = output_path(__doc__, "fig_fzg_c.png", argv)
    pair = load_pair("fzg-c")
    model = build_model(pair)
    g = mesh_geometry(pair)
    print(f"FZG C: alpha_w = {math.degrees(g.pressure_angle):.4f} deg, a = {g.centre_distance * 1e3:.3f} mm, "
          f"eps_alpha = {g.contact_ratio:.4f}")
    fig, axes = plt.subplots(2, 2, figsize=(13, 8.5))
    (ax_k, ax_ste), (ax_terms, ax_sweep) = axes
    deg = 180 / math.pi
    results = {}
    for i, (stage, torque) in enumerate(LOAD_STAGES.items()):
        r = mesh_stiffness(model, torque, points=200)
        results[stage] = r
        terms = compliance_terms(model, torque, points=100)
        sigma = pitch_contact_stress(pair, torque)
        print(f"{stage} ({torque:g} N.m): K0 {r.mean_stiffness:.4e} N/m, ECR {r.extended_contact_ratio:.4f}, "
              f"STE p-p {r.ste_peak_to_peak * 1e6:.3f} um, f_n {r.natural_frequency:.0f} Hz, "
              f"sigma_H {sigma / 1e6:.0f} MPa, body share {100 * terms.body_share:.1f} %")
        ax_k.plot(r.mesh_position * deg, r.mesh_stiffness / 1e8, label=f"{stage}, {torque:g} N.m: K0 {r.mean_stiffness / 1e8:.3f}e8 N/m")
        ax_ste.plot(r.mesh_position * deg, r.static_transmission_error * 1e6, label=f"{stage}: p-p {r.ste_peak_to_peak * 1e6:.2f} µm")
        bottom = 0.0
        for j, part in enumerate(PARTS):
            share = 100 * terms.share[part]
            ax_terms.bar(i, share, bottom=bottom, color=f"C{j}", label=part.replace("_", " ") if i == 0 else None)
            ax_terms.text(i, bottom + share / 2, f"{share:.0f} %", ha="center", va="center", fontsize=8, color="white")
            bottom += share
    ax_k.set_ylabel("K_m [1e8 N/m]")
    ax_ste.set_ylabel("loaded STE [µm]")
    for ax in (ax_k, ax_ste):
        ax.set_xlabel("mesh position α [deg]")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    ax_k.set_title(f"FZG C: α_w = {math.degrees(g.pressure_angle):.3f}°, ε_α = {g.contact_ratio:.3f}")
    ax_terms.set_xticks(range(len(LOAD_STAGES)), list(LOAD_STAGES))
    ax_terms.set_ylabel("share of the mesh compliance [%]")
    ax_terms.set_title("where the compliance sits (gear-fmu stiffness fzg-c --terms)")
    ax_terms.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))

    torque = LOAD_STAGES["LS 9"]
    table = default_torque_range(pair, covering=torque)
    fmin, fmax = resonance_range(results["LS 9"].natural_frequency)
    settings = SweepSettings(fmin=fmin, fmax=fmax, steps=120)
    sweeps = {}
    for runtime in ("python", "native"):
        res = run_sweep(cached_fmu(pair, table, runtime=runtime), torque, settings, via="fmu")
        sweeps[runtime] = res
        peak = int(np.argmax(res.up.arms))
        print(f"sweep at LS 9 through the {runtime} FMU: peak A_rms {res.up.arms[peak] * 1e6:.3f} um at "
              f"{res.up.mesh_frequency[peak]:.0f} Hz (f_n {res.natural_frequency:.0f} Hz), {res.elapsed_seconds:.1f} s")
    same = all(
        np.array_equal(getattr(sweeps["python"], d).arms, getattr(sweeps["native"], d).arms) for d in ("up", "down")
    )
    print(f"python and native sweeps bit-identical: {same}")
    res = sweeps["python"]
    ax_sweep.plot(res.up.mesh_frequency, res.up.arms * 1e6, ".-", ms=3, lw=0.7, label="stepping up")
    ax_sweep.plot(res.down.mesh_frequency, res.down.arms * 1e6, "o", mfc="none", ms=3, label="stepping down")
    ax_sweep.axvline(res.natural_frequency, color="0.5", lw=0.8, ls="--", label=f"f_n = {res.natural_frequency:.0f} Hz")
    ax_sweep.set_title(f"sweep at LS 9 ({torque:g} N.m), both runtimes {'bit-identical' if same else 'DIFFER'}")
    ax_sweep.set_xlabel("mesh frequency [Hz]")
    ax_sweep.set_ylabel("A_rms [µm]")
    ax_sweep.legend(fontsize=8)
    ax_sweep.grid(alpha=0.3)
    save(fig, path)
    print(path)
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
