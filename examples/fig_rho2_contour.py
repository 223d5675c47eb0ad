"""Contour of the load share rho_2 over torque x mesh position (Fig. 6.2)."""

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
    path = output_path(__doc__, "rho2_contour.png", argv)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for ax, (name, over, torques) in zip(axes, (("A", {}, np.linspace(10, 50, 21)), ("B-1.75", {"bore_radius": 0.03}, np.linspace(50, 200, 21)))):
        model = build_model(load_pair(name, over))
        rows = [mesh_stiffness(model, t, points=200) for t in torques]
        alpha = rows[0].mesh_position * 180 / math.pi
        c = ax.contourf(alpha, torques, np.array([r.share_of(1) for r in rows]), levels=21, cmap="magma")
        fig.colorbar(c, ax=ax, label="rho2")
        ax.set_xlabel("mesh position alpha [deg]")
        ax.set_ylabel("torque T [N.m]")
        ax.set_title(f"{name}: load share of pair 2")
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
