"""Mesh-stiffness waveforms and Fourier content against torque, with and without ETC (Figs. 6.4-6.7)."""

import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from _common import output_path
from model import ModelOptions, build_model, load_pair, mesh_stiffness
from model.plots import save


def main(argv=None):
    path = output_path(__doc__, "stiffness_torque.png", argv)
    cases = (("A", {}, np.linspace(10, 130, 13)), ("B-1.75", {"bore_radius": 0.03}, np.linspace(50, 200, 7)), ("B-1.37", {}, np.linspace(20, 200, 10)))
    fig, axes = plt.subplots(3, 3, figsize=(15, 11))
    for row, (name, over, torques) in enumerate(cases):
        pair = load_pair(name, over)
        on, off = build_model(pair), build_model(pair, ModelOptions(etc=False))
        res_on = [mesh_stiffness(on, t) for t in torques]
        res_off = [mesh_stiffness(off, t) for t in torques]
        for r in res_on[:: max(1, len(torques) // 4)]:
            axes[row, 0].plot(r.mesh_position * 180 / math.pi, r.mesh_stiffness / 1e8, label=f"T = {r.torque:g} N.m")
        axes[row, 0].set_title(f"{name}: K_m with ETC (Fig. 6.4)")
        axes[row, 0].set_xlabel("alpha [deg]")
        axes[row, 0].set_ylabel("K_m [1e8 N/m]")
        for n in range(4):
            axes[row, 1].plot(torques, [r.harmonic_amplitude[n] / 1e6 for r in res_on], "o-", ms=3, color=f"C{n}", label=f"K{n + 1}, ETC")
            axes[row, 1].plot(torques, [r.harmonic_amplitude[n] / 1e6 for r in res_off], "--", color=f"C{n}", label=f"K{n + 1}, no ETC")
        axes[row, 1].set_title(f"{name}: harmonics K_n (Figs. 6.5-6.7)")
        axes[row, 1].set_xlabel("torque [N.m]")
        axes[row, 1].set_ylabel("K_n [1e6 N/m]")
        axes[row, 2].plot(torques, [r.mean_stiffness / 1e8 for r in res_on], "o-", label="K0, ETC")
        axes[row, 2].plot(torques, [r.mean_stiffness / 1e8 for r in res_off], "--", label="K0, no ETC")
        axes[row, 2].set_title(f"{name}: mean K0 (Fig. 6.7a)")
        axes[row, 2].set_xlabel("torque [N.m]")
        axes[row, 2].set_ylabel("K0 [1e8 N/m]")
        for ax in axes[row]:
            ax.legend(fontsize=6)
            ax.grid(alpha=0.3)
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
