"""Load sharing ratios (Figs. 5.2, 5.3 and 6.1), and three loaded pairs: pair A at 100 N.m.

Rows 1-2: pair A at 25/50 N.m and B-1.75 at 50/100 N.m, with rho_2 over torque (the paper's
figures, two pairs). Row 3: pair A at 100 N.m, where the extended contact ratio exceeds 2 and a
third pair takes load around the ends of the mesh cycle (the paper stops short of this).
"""

import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from _common import output_path
from model import build_model, load_pair, mesh_stiffness
from model.plots import pair_colour, pair_label, save


def main(argv=None):
    path = output_path(__doc__, "load_sharing.png", argv)
    cases = [("A", {}, (25.0, 50.0), np.linspace(10, 50, 5)), ("B-1.75", {"bore_radius": 0.03}, (50.0, 100.0), np.linspace(50, 200, 4))]
    fig, axes = plt.subplots(3, 2, figsize=(11, 10.5))
    deg = 180 / math.pi
    for row, (name, over, pair_torques, sweep) in enumerate(cases):
        model = build_model(load_pair(name, over))
        for t, style in zip(pair_torques, ("-", "--")):
            r = mesh_stiffness(model, t, points=200)
            for k in (0, 1):
                axes[row, 0].plot(r.mesh_position * deg, r.share_of(k), style, color=pair_colour(k), label=f"rho{k + 1}, T = {t:g} N.m")
        axes[row, 0].set_title(f"{name} ({model.plane}): load sharing (Fig. {'5.2' if row == 0 else '5.3'})")
        for t in sweep:
            r = mesh_stiffness(model, t, points=200)
            axes[row, 1].plot(r.mesh_position * deg, r.share_of(1), label=f"T = {t:g} N.m")
        axes[row, 1].set_title(f"{name}: rho2 under increasing torque (Fig. 6.1)")
    model = build_model(load_pair("A"))
    r = mesh_stiffness(model, 100.0, points=400)
    ax, ax_n = axes[2]
    for offset, share in zip(r.tooth_offset, r.load_share):
        ax.plot(r.mesh_position * deg, share, color=pair_colour(offset), label=pair_label(offset))
    ax.set_title(f"A at 100 N.m: ECR {r.extended_contact_ratio:.3f}, up to {r.max_pairs_in_contact} loaded pairs")
    ax_n.step(r.mesh_position * deg, r.pairs_in_contact, where="mid", color="k", label="pairs in contact")
    ax_n.set_ylim(0.5, 3.5)
    ax_s = ax_n.twinx()
    ax_s.plot(r.mesh_position * deg, r.static_transmission_error * 1e6, color="C5", label="loaded STE [µm]")
    ax_s.set_ylabel("loaded static transmission error [µm]")
    ax_s.legend(fontsize=7, loc="lower right")
    ax_n.set_title(f"A at 100 N.m: pairs in contact and loaded STE ({r.ste_peak_to_peak * 1e6:.2f} µm p-p)")
    ax_n.set_ylabel("pairs in contact")
    for ax in axes.flat:
        ax.set_xlabel("mesh position alpha [deg]")
        if ax is not ax_n:
            ax.set_ylabel("load share")
        ax.legend(fontsize=7, loc="upper left" if ax is ax_n else "best")
        ax.grid(alpha=0.3)
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
