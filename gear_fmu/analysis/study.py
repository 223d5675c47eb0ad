"""Parameter studies: many independent sweeps or continuations (over torques, pairs, ETC on/off) in parallel.

Any ``concurrent.futures.Executor`` runs them: a local process pool by default, or a Dask
``distributed`` client's executor (``client.get_executor()``) unchanged when one machine is not
enough. FMUs are built (and cached) in the calling process first, so workers only sweep.
Results come back as :class:`~gear_fmu.analysis.sweep.SweepResult` objects, one tidy table (CSV) and a
contour plot of A_rms over torque x mesh frequency (Fig. 6.9, ``gear_fmu.plots.plot_contour``);
with ``kind="response"`` as :class:`~gear_fmu.analysis.response_types.ResponseResult` objects, whose folds
(:func:`fold_rows`) trace the jump frequencies against the studied parameter.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass, field

from gear_fmu.analysis.response import ResponseResult, ResponseSettings, frequency_response
from gear_fmu.analysis.sweep import SweepResult, SweepSettings, run_sweep
from gear_fmu.fmu_info import tables_from_fmu
from model import GearPair

__all__ = ["StudyCase", "StudyResults", "run_study", "study_rows", "fold_rows", "warm_kernel"]


@dataclass(frozen=True)
class StudyCase:
    """One sweep of a study: a pair (a built-in name, a pair file, or a :class:`model.GearPair`), a
    pinion torque [N m], ETC on/off, and overrides of the pair's fields (for a name or a file; a
    GearPair is taken as it is)."""

    pair: str | GearPair
    torque: float
    etc: bool = True
    overrides: tuple = field(default_factory=tuple)  # ((key, value), ...) pair-field overrides


def _sweep_case(source, torque, settings, via, etc) -> SweepResult:
    return run_sweep(source, torque, settings, via=via, etc=etc)


def _response_case(source, torque, settings, via, etc) -> ResponseResult:
    return frequency_response(source, torque, settings, via=via, etc=etc)


KINDS = {"sweep": (_sweep_case, SweepSettings), "response": (_response_case, ResponseSettings)}


class StudyResults(list):
    """The sweeps of a study, in the order of its cases (a list), with how the parallel run went.

    Attributes
    ----------
    wall_seconds : float
        Time from submitting the first case to the last result [s].
    serial_seconds : float
        Sum of the sweeps' own times (``SweepResult.elapsed_seconds``): what one worker would take [s].
    workers : int or None
        Worker processes of the default pool (None for a caller's executor).
    """

    wall_seconds: float = 0.0
    serial_seconds: float = 0.0
    workers: int | None = None

    @property
    def speedup(self) -> float:
        """Parallel speed-up, serial_seconds / wall_seconds."""
        return self.serial_seconds / self.wall_seconds if self.wall_seconds > 0 else float("nan")


def warm_kernel() -> None:
    """Compile the in-process numba kernel once (numba writes it to its on-disk cache), so the workers
    of a study load the machine code instead of each compiling it (about 1-2 s per worker). A study
    needs it only where no C compiler builds the kernel library (gear_fmu.export.kernel_library)."""
    import numpy as np

    from gear_fmu.runtime import slave

    kernel = slave.use_kernel(None)
    state, params = kernel.new_state(), kernel.new_params()
    params[:8] = [1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]
    coef = np.zeros(6)  # one harmonic: K0, a_1, b_1, e_0, e_1, f_1
    coef[4] = 1e-9  # a harmonic in epsilon, so its terms are compiled too
    q, contact = np.zeros(1), np.zeros(1, dtype=np.int64)
    kernel.sweep_point(state, coef, 1, params, kernel.NO_KNOTS, 1.0, 1, 1, q, contact)
    kernel.outputs(state, coef, 1, params, kernel.NO_KNOTS)
    kernel.unloaded_error(coef, 1, 0.5)
    kernel.mesh_at(coef, 1, params, kernel.NO_KNOTS, 0.5)  # the continuation's start states
    kernel.interpolate(np.array([0.0, 1.0]), np.zeros((2, 6)), 0.5, np.zeros(6))


def _case_pair(case: StudyCase) -> GearPair:
    """The pair of a case: a GearPair as given, or a name or pair file loaded with its overrides."""
    from model import load_pair

    if isinstance(case.pair, GearPair):
        if case.overrides:
            raise ValueError(
                f"StudyCase overrides {dict(case.overrides)} apply to a pair's name or file; "
                f"a GearPair ({case.pair.name!r}) is taken as it is: give it with those fields set"
            )
        return case.pair
    return load_pair(case.pair, dict(case.overrides))


def run_study(
    cases: list[StudyCase],
    settings: SweepSettings | None = None,
    via: str | None = None,
    executor: Executor | None = None,
    torque_range: tuple[float, float] | None = None,
    runtime: str = "python",
    fmi_version: int = 2,
    kind: str = "sweep",
) -> StudyResults:
    """Run independent sweeps (``kind="sweep"``) or continuations of periodic orbits
    (``kind="response"``, :func:`gear_fmu.analysis.response.frequency_response`) in parallel; results in the
    order of ``cases``.

    Returns a :class:`StudyResults` (a list of SweepResult) that also reports the wall time, the
    serial sum of the sweeps' times and their ratio, the parallel speed-up. With the direct path
    the kernel is compiled once here first, so the workers start from its on-disk cache.

    Parameters
    ----------
    cases : list of StudyCase
    settings : SweepSettings, or ResponseSettings with kind="response"
    via : {"direct", "fmu"}, optional
        In-process Python slave (the default for the python runtime) or the FMU through fmpy in
        each worker (the default, and the only path, for the native runtime).
    executor : concurrent.futures.Executor, optional
        Default: a ProcessPoolExecutor with one worker per core, closed afterwards. A caller's
        executor (for example ``distributed.Client(...).get_executor()``) is used as given.
    torque_range : (min, max), optional
        Stiffness-table range of the FMUs [N m]; by default it covers the studied torques.
    runtime : {"python", "native"}
        The FMU runtime to build (see ``gear_fmu.export.build.build_fmu``).
    fmi_version : {2, 3}
        FMI version of the FMUs (3 needs the native runtime).
    """
    from gear_fmu.export.build import DEFAULT_TORQUE_RANGE
    from gear_fmu.export.cache import cached_fmu

    if kind not in KINDS:
        raise ValueError(f"kind must be 'sweep' or 'response' (got {kind!r})")
    job, default_settings = KINDS[kind]
    settings = settings or default_settings()
    if not isinstance(settings, default_settings):
        raise ValueError(f"a {kind} study takes {default_settings.__name__} (got {type(settings).__name__})")
    if via is None:
        via = "fmu" if runtime == "native" else "direct"
    if runtime == "native" and via == "direct":
        raise ValueError("via='direct' runs the Python slave in-process; a native-runtime study needs via='fmu'")
    if not cases:
        raise ValueError("a study needs at least one case")
    if torque_range is None:
        lo = min(DEFAULT_TORQUE_RANGE[0], min(abs(c.torque) for c in cases))
        hi = max(DEFAULT_TORQUE_RANGE[1], max(abs(c.torque) for c in cases))
        torque_range = (max(lo, 1e-3), hi)
    sources = {}
    for case in cases:
        key = (case.pair, case.overrides)
        if key not in sources:
            fmu = cached_fmu(_case_pair(case), torque_range, runtime=runtime, fmi_version=fmi_version)
            sources[key] = str(fmu) if via == "fmu" else tables_from_fmu(fmu)
    if via == "direct":
        from gear_fmu.export.kernel_library import in_process_kernel_library

        # each source's C kernel library compiled once here for the workers, else numba's kernel
        tables = [source for source in sources.values() if isinstance(source, dict)]
        if not all([in_process_kernel_library(one) is not None for one in tables]):
            warm_kernel()
    own = executor is None
    workers = min(len(cases), os.cpu_count() or 1) if own else None
    pool: Executor = ProcessPoolExecutor(max_workers=workers) if executor is None else executor
    try:
        started = time.perf_counter()
        futures = [pool.submit(job, sources[(c.pair, c.overrides)], c.torque, settings, via, c.etc) for c in cases]
        results = StudyResults(f.result() for f in futures)
        results.wall_seconds = time.perf_counter() - started
        results.serial_seconds = sum(r.elapsed_seconds for r in results)
        results.workers = workers
        return results
    finally:
        if own:
            pool.shutdown()


def study_rows(results: list[SweepResult]) -> list[dict]:
    """One tidy table of all sweeps: a row per case, direction and frequency."""
    return [row for res in results for row in res.rows()]


def fold_rows(results: list[ResponseResult]) -> list[dict]:
    """The special points of a response study, a row each: pair, torque [N m], ETC, kind (fold,
    period-doubling, torus, grazing), mesh frequency [Hz] and A_rms [m] there."""
    return [
        {
            "pair": res.pair,
            "torque": res.torque,
            "etc": res.etc,
            "kind": point.kind,
            "mesh_frequency": point.mesh_frequency,
            "arms": point.arms,
        }
        for res in results
        for point in res.special_points
    ]
