"""Contour maps of A_rms over torque x mesh frequency, 500-1600 Hz, with and without ETC (Fig. 6.9)."""

import sys

import numpy as np

from _common import output_path
from gear_fmu.plots import plot_contour
from gear_fmu.analysis.study import StudyCase, run_study, study_rows
from gear_fmu.analysis.sweep import SweepSettings, write_csv


def main(argv=None):
    path = output_path(__doc__, "fig_6_9_contour.png", argv)
    torques = np.linspace(20.0, 200.0, 19)
    cases = [StudyCase("B-1.37", float(t), etc) for etc in (True, False) for t in torques]
    results = run_study(cases, SweepSettings(fmin=500.0, fmax=1600.0, steps=221, direction="up"))
    plot_contour(results, path, direction="up", title="B-1.37, A_rms of the stepped-up sweep (Fig. 6.9)")
    print(write_csv(study_rows(results), path.with_suffix(".csv")))
    print(path)


if __name__ == "__main__":
    sys.exit(main())
