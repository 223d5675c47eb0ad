"""Involute and extended contact ratio against torque (Fig. 6.3), with the paper's B-1.37 check point.

The curves run on through ECR = 2, where a third pair comes into contact (pair A at 50.3 N.m,
B-1.75 at 273 N.m), and include the high-contact-ratio pair (ICR 2.19), which always has two or three.
"""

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
    hcr = "hcr-40-60"
    for name, over, torques in (("A", {}, np.linspace(1, 150, 30)), ("B-1.75", {"bore_radius": 0.03}, np.linspace(5, 400, 30)),
                                ("B-1.37", {}, np.linspace(5, 400, 25)), (hcr, {}, np.linspace(5, 400, 25))):
        model = build_model(load_pair(name, over))
        ecr = [mesh_stiffness(model, t, points=40).extended_contact_ratio for t in torques]
        label = model.pair.name
        line, = ax.plot(torques, ecr, "o-", ms=3, label=f"{label} ECR")
        ax.axhline(model.mesh.contact_ratio, color=line.get_color(), ls=":", label=f"{label} ICR {model.mesh.contact_ratio:.2f}")
    ax.axhline(2.0, color="k", lw=0.8, label="ECR 2: a third pair enters")
    ax.plot([170], [1.58], "k*", ms=10, label="paper: B-1.37, 170 N.m, ECR 1.58")
    ax.set_xlabel("torque T [N.m]")
    ax.set_ylabel("contact ratio")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
