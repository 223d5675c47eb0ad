"""Contour maps of A_rms over torque x mesh frequency, 500-1600 Hz, with and without ETC (Fig. 6.9).

``--pair`` draws another pair, over the same fractions of its nominal torque and natural frequency.
"""

import sys

import numpy as np

from _common import pair_and_output
from gear_fmu.plots import plot_contour
from gear_fmu.analysis.study import StudyCase, run_study, study_rows
from gear_fmu.analysis.sweep import SweepSettings, write_csv


def main(argv=None):
    pair, path, _ = pair_and_output(__doc__, "fig_6_9_contour.png", argv)
    torques = [pair.torque(t) for t in np.linspace(20.0, 200.0, 19)]
    cases = [StudyCase(pair.name, float(t), etc) for etc in (True, False) for t in torques]
    settings = SweepSettings(fmin=pair.frequency(500.0), fmax=pair.frequency(1600.0), steps=221, direction="up")
    results = run_study(cases, settings)
    plot_contour(results, path, direction="up", title=f"{pair.label}, A_rms of the stepped-up sweep (Fig. 6.9)")
    print(write_csv(study_rows(results), path.with_suffix(".csv")))
    print(path)


if __name__ == "__main__":
    sys.exit(main())
