"""A small co-simulation system of FMUs: components, connections, two masters and SSP export.

A :class:`System` names its FMUs with their start values and wires outputs to inputs. The same
system runs under fmpy (:func:`run_fmpy`, a fixed-step Jacobi master written here on
:class:`gear_fmu.host.MeshFMU`) or libcosim (:func:`run_libcosim`, the Open Simulation Platform's
fixed-step master), and is written as an SSP 1.0 archive by :func:`write_ssp`
(:mod:`gear_fmu.ssp`). Both masters use one scheme: every FMU steps from the communication point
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
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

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


@dataclass(frozen=True)
class Component:
    """One FMU of a system, with the start values of its parameters (and inputs) by name."""

    name: str
    fmu: Path
    parameters: Mapping[str, float | int | bool] = field(default_factory=dict)


@dataclass(frozen=True)
class Connection:
    """source.output -> target.input (Real variables)."""

    source: str
    output: str
    target: str
    input: str


@dataclass(frozen=True)
class System:
    """FMU components and the connections between them."""

    name: str
    components: tuple[Component, ...]
    connections: tuple[Connection, ...]

    def __post_init__(self):
        names = [c.name for c in self.components]
        if len(set(names)) != len(names):
            raise ValueError(f"system {self.name!r}: component names must be unique (got {names})")
        for c in self.connections:
            for end in (c.source, c.target):
                if end not in names:
                    raise ValueError(f"system {self.name!r}: connection {c} names an unknown component {end!r}")

    def component(self, name: str) -> Component:
        return next(c for c in self.components if c.name == name)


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
) -> dict[str, np.ndarray]:
    """Fixed-step Jacobi co-simulation with fmpy; returns {"time", "component.variable": array}.

    ``input_derivatives``: to every FMI 2.0 FMU that declares ``canInterpolateInputs`` (the native
    mesh), also pass each connected input's first derivative, extrapolated from the source's last
    two communication points, (y_k - y_(k-1)) / h (zero at the first step), so that the input ramps
    over the step instead of being held. The error of the ramp is O(h^2 y''), the hold's O(h y').
    """
    from .host import MeshFMU

    steps = _steps(stop_time, step)
    fmus: dict[str, MeshFMU] = {}
    incoming = {c.name: [k for k in system.connections if k.target == c.name] for c in system.components}
    try:
        for comp in system.components:
            start = dict(comp.parameters)
            for k in incoming[comp.name]:
                if k.source in fmus:  # a connected input starts at its source's value, as libcosim does
                    start[k.input] = fmus[k.source].get(k.output)
            fmus[comp.name] = MeshFMU(comp.fmu, comp.name, parameters=start)
        keys = [(name, var) for name, variables in record.items() for var in variables]
        rows = np.empty((steps + 1, len(keys)))
        links = [
            (fmus[k.source], fmus[k.source].vr(k.output), fmus[k.target], fmus[k.target].vr(k.input))
            for k in system.connections
        ]
        readers = [(fmus[name], [fmus[name].vr(v) for v in variables]) for name, variables in record.items()]
        ramped = [
            input_derivatives and dst.fmi_version == 2 and bool(dst.description.coSimulation.canInterpolateInputs)
            for _, _, dst, _ in links
        ]
        previous: list[float | None] = [None] * len(links)
        for i in range(steps + 1):
            col = 0
            for fmu, vrs in readers:
                values = fmu.get_reals_vr(vrs)
                rows[i, col : col + len(vrs)] = values
                col += len(vrs)
            if i == steps:
                break
            values = [src.get_reals_vr([out])[0] for src, out, _, _ in links]
            for j, ((_, _, dst, inp), value) in enumerate(zip(links, values)):
                dst.set_reals([inp], [value])
                if ramped[j]:
                    last = previous[j]
                    rate = 0.0 if last is None else (value - last) / step
                    dst.raw.setRealInputDerivatives([inp], [1], [rate])
                    previous[j] = value
            for fmu in fmus.values():
                fmu.step(step)
    finally:
        for fmu in fmus.values():
            fmu.close()
    out = {"time": np.arange(steps + 1) * step}
    out.update({f"{name}.{var}": rows[:, j] for j, (name, var) in enumerate(keys)})
    return out


MASTERS = ("libcosim", "fmpy", "fmpy-ramp", "me")


def run_master(
    master: str, system: System, stop_time: float, step: float, record: Mapping[str, Sequence[str]]
) -> dict[str, np.ndarray]:
    """The series of ``system`` under one of ``MASTERS``: libcosim or fmpy (inputs held over each
    step), fmpy-ramp (``run_fmpy`` with input derivatives) or me (every FMU in Model Exchange,
    integrated as one ODE by :func:`gear_fmu.me_host.simulate_me_system`; ``step`` is then the
    output interval only, and the FMUs must be native)."""
    if master == "me":
        from .me_host import simulate_me_system

        series = simulate_me_system(system, stop_time, step, record)
        series.pop("events")
        return series
    if master == "fmpy-ramp":
        return run_fmpy(system, stop_time, step, record, input_derivatives=True)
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
