"""A small co-simulation system of FMUs: components, connections, two masters and SSP export.

A :class:`System` names its FMUs with their start values and wires outputs to inputs. The same
system runs under fmpy (:func:`run_fmpy`, a fixed-step Jacobi master written here on
:class:`gear_fmu.systems.host.MeshFMU`) or libcosim (:func:`run_libcosim`, the Open Simulation Platform's
fixed-step master), and is written as an SSP 1.0 archive by :func:`write_ssp`
(:mod:`gear_fmu.systems.ssp`). Both masters use one scheme: every FMU steps from the communication point
with the inputs its sources had there (Jacobi), and the recorded values are those at each
communication point, starting at t = 0 after initialisation.

Initialisation: components are initialised in their order; a connected input takes its source's
value at t = 0 as its start value when the source comes earlier in the list, so put sources first
(a motor and a load before the mesh whose static start needs the torque).
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from gear_fmu.systems.system_spec import Component, Connection, System

__all__ = [
    "Component",
    "Connection",
    "System",
    "MASTERS",
    "run_master",
    "run_fmpy",
    "run_libcosim",
    "libcosim_available",
]


def _steps(stop_time: float, step: float) -> int:
    if not (np.isfinite(step) and step > 0 and np.isfinite(stop_time) and stop_time > 0):
        raise ValueError(f"stop time and step must be finite and > 0 s (got {stop_time}, {step})")
    return int(round(stop_time / step))


def run_fmpy(
    system: System,
    stop_time: float,
    step: float,
    record: Mapping[str, Sequence[str]],
    input_derivatives: bool = False,
    iterate: bool = False,
    tolerance: float = 1e-6,
    max_iterations: int = 20,
) -> dict[str, np.ndarray]:
    """Fixed-step co-simulation with fmpy; returns {"time", "component.variable": array}, and with
    ``iterate`` also "iterations" (the passes of each step, 0 in the last row).

    Three couplings of the connected inputs over a step [t_k, t_k + h]:

    * the default, Jacobi with the inputs held: every FMU steps with its sources' values at t_k
      (error O(h y'), explicit);
    * ``input_derivatives``: to every FMI 2.0 FMU that declares ``canInterpolateInputs`` (the native
      mesh and companions), also pass each connected input's first derivative, extrapolated from the
      source's last two communication points, (y_k - y_(k-1)) / h (zero at the first step), so that
      the input ramps over the step (error O(h^2 y''), still explicit);
    * ``iterate``: the step is repeated from the FMU states saved at t_k (``canGetAndSetFMUstate``)
      until the values y_guess at t_k + h that the inputs run to agree with what the sources return
      there, |y_new - y_guess| <= ``tolerance`` times the largest |y| of that connection so far,
      which makes the coupling implicit (the first guess is the linear extrapolation). An input
      follows the parabola through y_(k-1), y_k and y_guess where its FMU takes second derivatives
      (:func:`gear_fmu.fmu_info.input_derivative_order`: gear-fmu's native FMUs), else the ramp
      from y_k to y_guess; inputs of FMUs that cannot interpolate get the ramp's mean
      (y_k + y_guess) / 2, which carries the same impulse. A step that has not converged after
      ``max_iterations`` passes raises RuntimeError naming the time, the connection and the
      residual.
    """
    from gear_fmu.fmu_info import input_derivative_order
    from gear_fmu.systems.host import MeshFMU

    steps = _steps(stop_time, step)
    if iterate and not (np.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"tolerance must be finite and > 0 (got {tolerance})")
    if iterate and not (isinstance(max_iterations, int) and max_iterations >= 1):
        raise ValueError(f"max_iterations must be an integer >= 1 (got {max_iterations!r})")
    fmus: dict[str, MeshFMU] = {}
    incoming = {c.name: [k for k in system.connections if k.target == c.name] for c in system.components}
    try:
        for comp in system.components:
            start = dict(comp.parameters)
            for k in incoming[comp.name]:
                if k.source in fmus:  # a connected input starts at its source's value, as libcosim does
                    start[k.input] = fmus[k.source].get(k.output)
            fmus[comp.name] = MeshFMU(comp.fmu, comp.name, parameters=start)
        if iterate:
            for name, fmu in fmus.items():
                if not bool(fmu.description.coSimulation.canGetAndSetFMUstate):
                    raise ValueError(f"iterate needs FMUs that can get and set their state; {name} cannot")
        keys = [(name, var) for name, variables in record.items() for var in variables]
        rows = np.empty((steps + 1, len(keys)))
        links = [
            (fmus[k.source], fmus[k.source].vr(k.output), fmus[k.target], fmus[k.target].vr(k.input))
            for k in system.connections
        ]
        readers = [(fmus[name], [fmus[name].vr(v) for v in variables]) for name, variables in record.items()]
        orders = {
            c.name: input_derivative_order(c.fmu) if (input_derivatives or iterate) else 0 for c in system.components
        }
        # first-order ramps, or (iterating) parabolas where the FMU takes second derivatives
        ramped = [min(orders[k.target], 2 if iterate else 1) for k in system.connections]
        names = [f"{k.source}.{k.output} -> {k.target}.{k.input}" for k in system.connections]
        coupling = _Coupling(links, ramped, step, names)
        passes = np.zeros(steps + 1, dtype=int)
        for i in range(steps + 1):
            col = 0
            for fmu, vrs in readers:
                values = fmu.get_reals_vr(vrs)
                rows[i, col : col + len(vrs)] = values
                col += len(vrs)
            if i == steps:
                break
            now = coupling.sources()
            if iterate:
                passes[i] = coupling.iterated_step(list(fmus.values()), now, i * step, tolerance, max_iterations)
            else:
                coupling.set_inputs(now, coupling.extrapolated(now) if input_derivatives else now, mean=False)
                for fmu in fmus.values():
                    fmu.step(step)
            coupling.previous = now
    finally:
        for fmu in fmus.values():
            fmu.close()
    out = {"time": np.arange(steps + 1) * step}
    out.update({f"{name}.{var}": rows[:, j] for j, (name, var) in enumerate(keys)})
    if iterate:
        out["iterations"] = passes
    return out


class _Coupling:
    """The connections of :func:`run_fmpy`: the sources' values, and the inputs set from them."""

    def __init__(self, links, ramped: list[int], step: float, names: list[str]):
        self.links, self.ramped, self.step, self.names = links, ramped, step, names
        self.previous: np.ndarray | None = None  # the sources at the last communication point
        self.scale = np.zeros(len(links))  # the largest |y| of each connection so far

    def read(self) -> np.ndarray:
        """Each connection's source value now."""
        return np.array([src.get_reals_vr([out])[0] for src, out, _, _ in self.links])

    def sources(self) -> np.ndarray:
        """The source values at a communication point, which also widen ``scale``."""
        values = self.read()
        self.scale = np.maximum(self.scale, np.abs(values))
        return values

    def extrapolated(self, now: np.ndarray) -> np.ndarray:
        """The values one step ahead on the line through the last two points (``now`` at the first)."""
        return now if self.previous is None else 2.0 * now - self.previous

    def set_inputs(self, now: np.ndarray, end: np.ndarray, mean: bool) -> None:
        """Every interpolating input from ``now`` to ``end``: a ramp (order 1), or where the FMU takes
        order 2 and a last point exists the parabola through it, ``now`` and ``end``,
        u' = (end - last) / 2h, u'' = (end - 2 now + last) / h^2; the other inputs hold ``now`` or,
        with ``mean``, the ramp's mean."""
        h = self.step
        for j, ((_, _, dst, inp), order, a, b) in enumerate(zip(self.links, self.ramped, now, end)):
            if order == 0:
                dst.set_reals([inp], [0.5 * (a + b) if mean else a])
                continue
            dst.set_reals([inp], [a])
            if order == 2 and self.previous is not None:
                last = self.previous[j]
                dst.raw.setRealInputDerivatives([inp, inp], [1, 2], [(b - last) / (2 * h), (b - 2 * a + last) / h**2])
            else:
                dst.raw.setRealInputDerivatives([inp], [1], [(b - a) / h])

    def iterated_step(self, fmus, now: np.ndarray, time: float, tolerance: float, max_iterations: int) -> int:
        """One step repeated until the ramps' end values are the sources' (see run_fmpy); the passes."""
        saved = [fmu.get_state() for fmu in fmus]
        try:
            guess = self.extrapolated(now)
            for n in range(1, max_iterations + 1):
                if n > 1:
                    for fmu, state in zip(fmus, saved):
                        fmu.set_state(state)
                self.set_inputs(now, guess, mean=True)
                for fmu in fmus:
                    fmu.step(self.step)
                new = self.read()
                bound = tolerance * np.maximum(self.scale, np.abs(new))
                residual = np.abs(new - guess)
                guess = new
                if np.all(residual <= bound):
                    return n
            worst = int(np.argmax(residual - bound))
            raise RuntimeError(
                f"the iterated coupling did not converge in {max_iterations} passes in the step at t = {time:g} s: "
                f"{self.names[worst]} still moves by {residual[worst]:.3g} (tolerance {bound[worst]:.3g}); use a smaller step"
            )
        finally:
            for fmu, state in zip(fmus, saved):
                fmu.free_state(state)


MASTERS = ("libcosim", "fmpy", "fmpy-ramp", "fmpy-iterate", "me")


def run_master(
    master: str, system: System, stop_time: float, step: float, record: Mapping[str, Sequence[str]]
) -> dict[str, np.ndarray]:
    """The series of ``system`` under one of ``MASTERS``: libcosim or fmpy (inputs held over each
    step), fmpy-ramp (``run_fmpy`` with input derivatives), fmpy-iterate (``run_fmpy`` iterating each
    step to consistent ramps) or me (every FMU in Model Exchange,
    integrated as one ODE by :func:`gear_fmu.systems.me_host.simulate_me_system`; ``step`` is then the
    output interval only, and the FMUs must be native)."""
    if master == "me":
        from gear_fmu.systems.me_host import simulate_me_system

        series = simulate_me_system(system, stop_time, step, record)
        series.pop("events")
        return series
    if master == "fmpy-ramp":
        return run_fmpy(system, stop_time, step, record, input_derivatives=True)
    if master == "fmpy-iterate":
        series = run_fmpy(system, stop_time, step, record, iterate=True)
        series.pop("iterations")
        return series
    if master == "fmpy":
        return run_fmpy(system, stop_time, step, record)
    if master == "libcosim":
        return run_libcosim(system, stop_time, step, record)
    raise ValueError(f"master must be one of {', '.join(MASTERS)} (got {master!r})")


def libcosim_available() -> bool:
    """True when libcosimpy imports (it is the optional 'cosim' extra: pip install '.[cosim]')."""
    try:
        import libcosimpy.CosimExecution  # noqa: F401
    except (ImportError, OSError):
        return False
    return True


@contextlib.contextmanager
def c_stdout_to_stderr():
    """Send what C libraries write to file descriptor 1 to stderr, so stdout keeps only our output."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _set_initial(ex, index: int, variable, value) -> None:
    from libcosimpy.CosimEnums import CosimVariableType

    kind = int(variable.type)
    if kind == CosimVariableType.REAL.value:
        ex.real_initial_value(index, variable.reference, float(value))
    elif kind == CosimVariableType.INTEGER.value:
        ex.integer_initial_value(index, variable.reference, int(value))
    elif kind == CosimVariableType.BOOLEAN.value:
        ex.boolean_initial_value(index, variable.reference, bool(value))
    else:  # pragma: no cover - our FMUs have no strings
        raise TypeError(f"unsupported variable type {variable.type}")


def run_libcosim(
    system: System | None, stop_time: float, step: float, record: Mapping[str, Sequence[str]], ssp: Path | None = None
) -> dict[str, np.ndarray]:
    """The same under libcosimpy: the system wired by hand, or loaded from an SSP archive ``ssp``.

    libcosim's last-value observer has no values before the first step, so the t = 0 row is NaN;
    libcosim also initialises the connected inputs itself. libcosim's own log goes to stderr at
    warning level.
    """
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)
    with c_stdout_to_stderr():
        return _run_libcosim(system, stop_time, step, record, ssp)


def _run_libcosim(system, stop_time, step, record, ssp):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    steps = _steps(stop_time, step)
    step_ns = int(round(step * 1e9))
    if ssp is not None:
        ex = CosimExecution.from_ssp_file(str(ssp), step_size=step_ns)
        idx = {s.name.decode(): s.index for s in ex.slave_infos()}
    else:
        ex = CosimExecution.from_step_size(step_ns)
        idx = {
            c.name: ex.add_local_slave(CosimLocalSlave(fmu_path=str(c.fmu), instance_name=c.name))
            for c in system.components
        }
    variables = {name: {v.name.decode(): v for v in ex.slave_variables(i)} for name, i in idx.items()}
    if ssp is None:
        for comp in system.components:
            for key, value in comp.parameters.items():
                _set_initial(ex, idx[comp.name], variables[comp.name][key], value)
        for k in system.connections:
            ex.connect_real_variables(
                idx[k.source],
                variables[k.source][k.output].reference,
                idx[k.target],
                variables[k.target][k.input].reference,
            )
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    keys = [(name, var) for name, names in record.items() for var in names]
    refs = {name: [variables[name][v].reference for v in names] for name, names in record.items()}
    rows = np.full((steps + 1, len(keys)), np.nan)  # libcosim observes nothing before the first step
    for i in range(1, steps + 1):
        ex.step(1)
        col = 0
        for name in record:
            values = observer.last_real_values(idx[name], refs[name])
            rows[i, col : col + len(values)] = values
            col += len(values)
    out = {"time": np.arange(steps + 1) * step}
    out.update({f"{name}.{var}": rows[:, j] for j, (name, var) in enumerate(keys)})
    return out
