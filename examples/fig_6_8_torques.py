"""A_rms of B-1.37 for torques 25-200 N.m with and without ETC, stepping up and down (Fig. 6.8), in parallel.

``--pair`` draws another pair, over the same fractions of its nominal torque and natural frequency.
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from _common import pair_and_output
from gear_fmu.analysis.study import StudyCase, run_study
from gear_fmu.analysis.sweep import SweepSettings
from model.plots import save


def main(argv=None):
    pair, path, _ = pair_and_output(__doc__, "fig_6_8_torques.png", argv)
    torques = [pair.torque(t) for t in np.linspace(25.0, 200.0, 8)]
    cases = [StudyCase(pair.name, float(t), etc) for t in torques for etc in (True, False)]
    defaults = SweepSettings()
    results = run_study(cases, SweepSettings(fmin=pair.frequency(defaults.fmin), fmax=pair.frequency(defaults.fmax)))
    fig, axes = plt.subplots(1, 2, figsize=(13, 5))
    for res in results:
        color = plt.cm.viridis((res.torque - torques[0]) / (torques[-1] - torques[0]))
        for ax, branch in zip(axes, (res.up, res.down)):
            ax.plot(branch.mesh_frequency, branch.arms * 1e6, "-" if res.etc else "--", color=color, lw=0.8,
                    label=f"T = {res.torque:g} N.m" if res.etc else None)
    for ax, title in zip(axes, ("(a) stepping up", "(b) stepping down")):
        ax.set_title(f"{title}: solid with ETC, dashed without")
        ax.set_xlabel("mesh frequency [Hz]")
        ax.set_ylabel("A_rms [µm]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(pair.label)
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
