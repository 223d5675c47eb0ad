"""Involute and extended contact ratio against torque (Fig. 6.3), with the paper's B-1.37 check point."""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from _common import output_path
from model import build_model, load_pair, mesh_stiffness
from model.plots import save


def main(argv=None):
    path = output_path(__doc__, "contact_ratio.png", argv)
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for name, over, torques in (("A", {}, np.linspace(1, 50, 25)), ("B-1.75", {"bore_radius": 0.03}, np.linspace(5, 200, 25)),
                                ("B-1.37", {}, np.linspace(5, 400, 25))):
        model = build_model(load_pair(name, over))
        ecr = [mesh_stiffness(model, t, points=40).extended_contact_ratio for t in torques]
        line, = ax.plot(torques, ecr, "o-", ms=3, label=f"{name} ECR")
        ax.axhline(model.mesh.contact_ratio, color=line.get_color(), ls=":", label=f"{name} ICR {model.mesh.contact_ratio:.2f}")
    ax.plot([170], [1.58], "k*", ms=10, label="paper: B-1.37, 170 N.m, ECR 1.58")
    ax.set_xlabel("torque T [N.m]")
    ax.set_ylabel("contact ratio")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
