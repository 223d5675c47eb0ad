"""Load sharing ratios (Figs. 5.2, 5.3 and 6.1): pair A at 25/50 N.m, B-1.75 at 50/100 N.m, rho_2 over torque."""

import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from _common import output_path
from model import build_model, load_pair, mesh_stiffness
from model.plots import save


def main(argv=None):
    path = output_path(__doc__, "load_sharing.png", argv)
    cases = [("A", {}, (25.0, 50.0), np.linspace(10, 50, 5)), ("B-1.75", {"bore_radius": 0.03}, (50.0, 100.0), np.linspace(50, 200, 4))]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    for row, (name, over, pair_torques, sweep) in enumerate(cases):
        model = build_model(load_pair(name, over))
        deg = 180 / math.pi
        for t, style in zip(pair_torques, ("-", "--")):
            r = mesh_stiffness(model, t, points=200)
            for k, color in ((0, "C0"), (1, "C3")):
                axes[row, 0].plot(r.mesh_position * deg, r.load_share[k], style, color=color, label=f"rho{k + 1}, T = {t:g} N.m")
        axes[row, 0].set_title(f"{name} ({model.plane}): load sharing (Fig. {'5.2' if row == 0 else '5.3'})")
        for t in sweep:
            r = mesh_stiffness(model, t, points=200)
            axes[row, 1].plot(r.mesh_position * deg, r.load_share[1], label=f"T = {t:g} N.m")
        axes[row, 1].set_title(f"{name}: rho2 under increasing torque (Fig. 6.1)")
        for ax in axes[row]:
            ax.set_xlabel("mesh position alpha [deg]")
            ax.set_ylabel("load share")
            ax.legend(fontsize=7)
            ax.grid(alpha=0.3)
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
