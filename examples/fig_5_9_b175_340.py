"""Pair B-1.75 at 340 N.m (the paper's Fig. 5.9, compared there with Kahraman and Blankenship):
mesh stiffness and load shares with three pairs in contact, and the stepped sweep up and down
through the FMU with fmpy.

At 340 N.m the extended contact ratio of B-1.75 exceeds 2 (it reaches 2 at 273 N.m), so near
the ends of each mesh cycle a third tooth pair carries load. The paper leaves triple contact out;
the n-pair load sharing of ``model.loadshare`` covers it, and the FMU's stiffness table runs from
10 to 340 N.m through ECR = 2 without a gap.
"""

import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from _common import output_path
from gear_fmu.export.build import default_torque_range
from gear_fmu.export.cache import cached_fmu
from gear_fmu.plots import mark_resonances
from gear_fmu.analysis.sweep import SweepSettings, run_sweep
from model import ModelOptions, build_model, load_pair, mesh_stiffness
from model.plots import pair_colour, pair_label, save

TORQUE = 340.0


def main(argv=None):
    path = output_path(__doc__, "fig_5_9_b175_340.png", argv)
    pair = load_pair("B-1.75")
    on = mesh_stiffness(build_model(pair), TORQUE, points=400)
    off = mesh_stiffness(build_model(pair, ModelOptions(etc=False)), TORQUE, points=400)
    fig = plt.figure(figsize=(13, 7.5))
    grid = fig.add_gridspec(2, 2)
    ax_k, ax_s, ax_w = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[:, 1])
    deg = 180 / math.pi
    for res, style, label in ((off, "--", "ETC off"), (on, "-", "ETC on")):
        ax_k.plot(res.mesh_position * deg, res.mesh_stiffness / 1e8, style,
                  label=f"{label}: K0 = {res.mean_stiffness / 1e8:.3f}e8 N/m, ECR {res.extended_contact_ratio:.3f}")
    ax_k.set_ylabel("mesh stiffness K_m [1e8 N/m]")
    ax_k.set_title(f"B-1.75 at {TORQUE:g} N.m: up to {on.max_pairs_in_contact} pairs in contact")
    for offset, share in zip(on.tooth_offset, on.load_share):
        ax_s.plot(on.mesh_position * deg, share, color=pair_colour(offset), label=pair_label(offset))
    ax_s.set_ylabel("load share")
    ax_s.set_xlabel("mesh position alpha [deg]")
    for ax in (ax_k, ax_s):
        for b in on.beta[1:3]:
            ax.axvline(b * deg, color="0.6", lw=0.8)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    settings = SweepSettings()
    fmu = cached_fmu(pair, default_torque_range(pair, covering=TORQUE))
    res = run_sweep(fmu, TORQUE, settings, via="fmu")
    ax_w.plot(res.up.mesh_frequency, res.up.arms * 1e6, ".-", ms=3, lw=0.7, label="stepping up")
    ax_w.plot(res.down.mesh_frequency, res.down.arms * 1e6, "o", mfc="none", ms=3, label="stepping down")
    mark_resonances(ax_w, res.natural_frequency, settings.fmin, settings.fmax)
    ax_w.set_title(f"B-1.75, T = {TORQUE:g} N.m through the FMU (fmpy): f_n = {res.natural_frequency:.0f} Hz")
    ax_w.set_xlabel("mesh frequency [Hz]")
    ax_w.set_ylabel("A_rms [µm]")
    ax_w.legend(fontsize=7)
    ax_w.grid(alpha=0.3)
    print(f"ECR {on.extended_contact_ratio:.4f}, K0 {on.mean_stiffness:.5e} N/m, f_n {res.natural_frequency:.1f} Hz; "
          f"jumps up {[round(f) for f in res.up.jumps]} Hz, down {[round(f) for f in res.down.jumps]} Hz")
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
