"""Mesh stiffness over the bore radius, ring series vs Sainsot's polynomial (Figs. 5.4, 5.5)."""

import math
import sys
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from _common import output_path
from model import ModelOptions, build_model, load_pair, mesh_stiffness
from model.plots import save


def main(argv=None):
    path = output_path(__doc__, "bore_radius.png", argv)
    cases = [("A", 25.0, (0.004, 0.008, 0.012)), ("B-1.75", 100.0, (0.010, 0.030, 0.050))]
    fig, axes = plt.subplots(2, 3, figsize=(13, 7), sharey="row")
    for row, (name, torque, bores) in enumerate(cases):
        for col, bore in enumerate(bores):
            pair = load_pair(name, {"bore_radius": bore})
            ax = axes[row, col]
            for opts, style, label in ((ModelOptions(), "-", "ring series, ETC"), (ModelOptions(foundation="sainsot", etc=False, plane="strain"), "--", "Sainsot polynomial, no ETC")):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    r = mesh_stiffness(build_model(pair, opts), torque, points=200)
                ax.plot(r.mesh_position * 180 / math.pi, r.mesh_stiffness / 1e8, style, label=f"{label}, K0 {r.mean_stiffness / 1e8:.2f}e8")
            h = (pair.module * pair.pinion.teeth / 2 - 1.25 * pair.module) / bore
            ax.set_title(f"{name}, R_int = {bore * 1e3:g} mm (h = {h:.2f}), T = {torque:g} N.m", fontsize=9)
            ax.set_xlabel("alpha [deg]")
            ax.legend(fontsize=7)
            ax.grid(alpha=0.3)
        axes[row, 0].set_ylabel("K_m [1e8 N/m]")
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
