"""A small Model Exchange host: scipy integrates a native FMU's states, with inputs given in time.

fmpy's own Model Exchange loop (``simulate_fmu(fmi_type="ModelExchange")``) sets the inputs only
where it evaluates the event indicators, not in the right-hand side its CVODE calls, so an input
that varies in time reaches the derivatives at the wrong times and CVODE stalls below rtol 1e-8.
Here every evaluation of the right-hand side first sets the time, the inputs at that time and the
states (FMI 2.0 and 3.0 call sequences, fmpy's ``FMU2Model``/``FMU3Model`` for the calls), and
``scipy.integrate.solve_ivp`` integrates between output points. The event indicators are
``solve_ivp``'s terminal events: at a root the host steps just past it (``EVENT_NUDGE``) without
events, so the indicator has changed sign, and runs the FMU's event iteration there; after each
segment it calls ``completedIntegratorStep`` and handles a step event the same way.

It is the reference the tests check the co-simulation input derivatives against, and a way to run
one mesh under a time-varying load and speed (a run-up) without fmpy's limitation.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable, Mapping, Sequence
from ctypes import c_double
from pathlib import Path

import numpy as np

__all__ = ["simulate_me", "simulate_me_system", "EVENT_NUDGE"]

EVENT_NUDGE = 1e-12  # [s] past a located root, relative to max(1, |t|): the indicator's new side
SEGMENT = 200  # output points per solve_ivp call at most (completedIntegratorStep comes between calls)


class _Instance:
    """One Model Exchange instance of an FMU, through fmpy's classes."""

    def __init__(self, path: Path, parameters: Mapping[str, float | int | bool]):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Model
        from fmpy.fmi3 import FMU3Model

        md = read_model_description(str(path))
        if md.modelExchange is None:
            raise ValueError(f"{path} offers no Model Exchange interface (build it with --runtime native)")
        self.version = 2 if md.fmiVersion.startswith("2") else 3
        self.variables = {v.name: v for v in md.modelVariables}
        self.nx = len(md.derivatives)
        self.nz = md.numberOfEventIndicators if self.version == 2 else len(md.eventIndicators)
        self._dir = extract(str(path))
        cls = FMU2Model if self.version == 2 else FMU3Model
        self.fmu = cls(
            guid=md.guid,
            unzipDirectory=self._dir,
            modelIdentifier=md.modelExchange.modelIdentifier,
            instanceName="me_host",
        )
        self.fmu.instantiate()
        self.next_event = np.inf
        self._x = (c_double * self.nx)()
        self._dx = (c_double * self.nx)()
        self._z = (c_double * max(self.nz, 1))()
        self.parameters = dict(parameters)

    def vr(self, name: str) -> int:
        if name not in self.variables:
            raise KeyError(f"the FMU has no variable {name!r}")
        return self.variables[name].valueReference

    def set(self, values: Mapping[str, float | int | bool]) -> None:
        for name, value in values.items():
            kind = self.variables[name].type if name in self.variables else "Real"
            vr = [self.vr(name)]
            if kind in ("Real", "Float64"):
                (self.fmu.setReal if self.version == 2 else self.fmu.setFloat64)(vr, [float(value)])
            elif kind in ("Integer", "Int32"):
                (self.fmu.setInteger if self.version == 2 else self.fmu.setInt32)(vr, [int(value)])
            else:
                self.fmu.setBoolean(vr, [bool(value)])

    def reals(self, names: Sequence[str]) -> list[float]:
        getter = self.fmu.getReal if self.version == 2 else self.fmu.getFloat64
        return list(getter([self.vr(n) for n in names]))

    def update(self) -> bool:
        """The event iteration; True when the continuous states were re-initialised. The FMU's next
        time event [s] is left in ``next_event`` (inf: none)."""
        changed = False
        while True:
            if self.version == 2:
                needed, terminate, _, values, defined, when = self.fmu.newDiscreteStates()
            else:
                needed, terminate, _, values, defined, when = self.fmu.updateDiscreteStates()
            changed |= bool(values)
            if terminate:
                raise RuntimeError("the FMU asked to terminate the simulation")
            if not needed:
                self.next_event = float(when) if defined else np.inf
                return changed

    def states(self) -> np.ndarray:
        if self.nx == 0:
            return np.empty(0)
        self.fmu.getContinuousStates(self._x, self.nx)
        return np.array(self._x[:])

    def set_states(self, x) -> None:
        if self.nx:
            self._x[:] = [float(v) for v in x]
            self.fmu.setContinuousStates(self._x, self.nx)

    def nominals(self) -> np.ndarray:
        if self.nx == 0:
            return np.empty(0)
        buf = (c_double * self.nx)()
        self.fmu.getNominalsOfContinuousStates(buf, self.nx)
        return np.array(buf[:])

    def derivatives(self) -> np.ndarray:
        if self.nx == 0:
            return np.empty(0)
        if self.version == 2:
            self.fmu.getDerivatives(self._dx, self.nx)
        else:
            self.fmu.getContinuousStateDerivatives(self._dx, self.nx)
        return np.array(self._dx[:])

    def indicators(self) -> np.ndarray:
        if self.nz == 0:
            return np.empty(0)
        self.fmu.getEventIndicators(self._z, self.nz)
        return np.array(self._z[: self.nz])

    def close(self) -> None:
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()
            shutil.rmtree(self._dir, ignore_errors=True)


def simulate_me(
    fmu: str | Path,
    stop_time: float,
    output_interval: float,
    inputs: Mapping[str, Callable[[float], float]] | None = None,
    parameters: Mapping[str, float | int | bool] | None = None,
    outputs: Sequence[str] = ("dte", "contact_state"),
    rtol: float = 1e-9,
    method: str = "DOP853",
) -> dict[str, np.ndarray]:
    """Integrate the FMU's Model Exchange interface from 0 to ``stop_time`` [s].

    ``inputs`` maps input names to functions of time [s] (set at every right-hand-side evaluation);
    ``parameters`` are start values set before initialisation. The absolute tolerance of each state
    is ``rtol`` times the FMU's nominal value of it. Returns {"time", each output: array at every
    ``output_interval``, "events": the number of state, time and step events as a 1-element array}.
    This is :func:`simulate_me_system` on a system of one FMU.
    """
    from gear_fmu.systems.system_spec import Component, System

    system = System("one", (Component("fmu", Path(fmu), dict(parameters or {})),), ())
    series = simulate_me_system(
        system,
        stop_time,
        output_interval,
        {"fmu": list(outputs)},
        rtol,
        method,
        inputs={("fmu", name): f for name, f in (inputs or {}).items()},
    )
    return {key.split(".", 1)[-1]: value for key, value in series.items()}


class _Root:
    """Event indicator i as a terminal event function of ``solve_ivp`` (it stops at the root)."""

    terminal = True
    direction = 0.0

    def __init__(self, indicator: Callable[[int, float, np.ndarray], float], i: int):
        self.indicator, self.i = indicator, i

    def __call__(self, t: float, y: np.ndarray) -> float:
        return self.indicator(self.i, t, y)


def _last_root(sol) -> tuple[float, np.ndarray]:
    """(t, y) of the terminal event that stopped ``solve_ivp``."""
    found = [(float(te[-1]), ye[-1]) for te, ye in zip(sol.t_events, sol.y_events) if len(te)]
    return max(found, key=lambda pair: pair[0])


class _Wiring:
    """The connections of a system, passed with one getter call per source FMU and one setter call
    per target FMU (ctypes arrays made once); a target's inputs are set only when one changed."""

    def __init__(self, links):
        from ctypes import c_uint

        self.links = links
        self.passed = np.full(len(links), np.nan)  # the value each input holds
        self.pending = np.full(len(links), np.nan)  # the value each source shows
        groups: dict[tuple[int, int], list[int]] = {}
        for j, (src, _, dst, _) in enumerate(links):
            groups.setdefault((0, id(src)), []).append(j)
            groups.setdefault((1, id(dst)), []).append(j)
        self.sources, self.targets = [], []
        for (side, _), js in groups.items():
            inst = links[js[0]][0 if side == 0 else 2]
            vrs = (c_uint * len(js))(*[links[j][1 if side == 0 else 3] for j in js])
            name = (
                ("fmi2GetReal" if side == 0 else "fmi2SetReal")
                if inst.version == 2
                else ("fmi3GetFloat64" if side == 0 else "fmi3SetFloat64")
            )
            entry = (inst, getattr(inst.fmu.dll, name), vrs, (c_double * len(js))(), js, name)
            (self.sources if side == 0 else self.targets).append(entry)

    @staticmethod
    def _call(inst, call, vrs, buf, n: int, name: str) -> None:
        args = (inst.fmu.component, vrs, n, buf) if inst.version == 2 else (inst.fmu.component, vrs, n, buf, n)
        status = call(*args)
        if status > 1:
            raise RuntimeError(f"{name} of {inst.fmu.instanceName} failed with status {status}")

    def settle(self, passes: int) -> None:
        """Pass the values until no input changes (at most ``passes`` times)."""
        for _ in range(passes):
            for inst, call, vrs, buf, js, name in self.sources:
                self._call(inst, call, vrs, buf, len(js), name)
                self.pending[js] = buf[: len(js)]
            changed = False
            for inst, call, vrs, buf, js, name in self.targets:
                if np.array_equal(self.pending[js], self.passed[js]):
                    continue
                buf[: len(js)] = self.pending[js].tolist()
                self.passed[js] = self.pending[js]
                self._call(inst, call, vrs, buf, len(js), name)
                changed = True
            if not changed:
                return


def simulate_me_system(
    system,
    stop_time: float,
    output_interval: float,
    record: Mapping[str, Sequence[str]],
    rtol: float = 1e-8,
    method: str = "DOP853",
    inputs: Mapping[tuple[str, str], Callable[[float], float]] | None = None,
) -> dict[str, np.ndarray]:
    """Integrate a :class:`gear_fmu.systems.system.System` of Model Exchange FMUs as one ODE, from 0 to
    ``stop_time`` [s]: no communication step, so no hold and no coupling error.

    Every evaluation sets each FMU's time and states, then passes the connections' values
    (outputs to inputs) as often as there are components, which settles any chain of direct
    feedthrough without an algebraic loop, then reads the derivatives. The FMUs' event indicators
    are the terminal events of ``solve_ivp``, their time events (the load step) end a segment.
    Initialisation follows ``run_fmpy``: in the components' order, a connected input starts at its
    source's value when the source comes earlier. ``inputs`` gives unconnected inputs as functions
    of time [s], keyed (component, input), set at every evaluation. Returns {"time",
    "component.variable": array at every ``output_interval``, "events"}, as ``run_fmpy`` does.
    """
    if not (np.isfinite(stop_time) and stop_time > 0 and np.isfinite(output_interval) and output_interval > 0):
        raise ValueError(f"stop_time and output_interval must be finite and > 0 s (got {stop_time}, {output_interval})")
    driven = dict(inputs or {})
    instances: dict[str, _Instance] = {}
    try:
        for comp in system.components:
            instances[comp.name] = _initialized(comp, system.connections, instances, driven)
        ode = _SystemOde(system.connections, instances, driven)
        return ode.run(stop_time, output_interval, record, rtol, method)
    finally:
        for inst in instances.values():
            inst.close()


def _initialized(comp, connections, earlier: dict[str, _Instance], driven) -> _Instance:
    """One component's instance, initialised as ``run_fmpy`` does: its parameters, its driven inputs
    at t = 0, and each input connected to an earlier component at that source's value; left in
    continuous-time mode."""
    inst = _Instance(Path(comp.fmu), comp.parameters)
    if inst.version == 2:
        inst.fmu.setupExperiment(startTime=0.0)
        inst.fmu.enterInitializationMode()
    else:
        inst.fmu.enterInitializationMode(startTime=0.0)
    inst.set(inst.parameters)
    inst.set({var: f(0.0) for (name, var), f in driven.items() if name == comp.name})
    for k in connections:
        if k.target == comp.name and k.source in earlier and k.source != comp.name:
            inst.set({k.input: earlier[k.source].reals([k.output])[0]})
    inst.fmu.exitInitializationMode()
    inst.update()
    inst.fmu.enterContinuousTimeMode()
    return inst


class _SystemOde:
    """The initialised instances of a system as one ODE: the stacked states y, their right-hand side,
    the event indicators, the event iteration and the samples of the recorded variables."""

    def __init__(self, connections, instances: dict[str, _Instance], driven) -> None:
        self.instances = instances
        self.order = list(instances.values())
        links = [
            (
                instances[k.source],
                instances[k.source].vr(k.output),
                instances[k.target],
                instances[k.target].vr(k.input),
            )
            for k in connections
        ]
        self.wiring = _Wiring(links)
        self.bounds = np.cumsum([0] + [inst.nx for inst in self.order])
        self.offsets = np.cumsum([0] + [inst.nz for inst in self.order])
        self.signals = [(instances[name], var, f) for (name, var), f in driven.items()]

    def place(self, t: float, y: np.ndarray) -> None:
        """Every FMU at time t and its part of y, the driven inputs set, the connections settled."""
        for j, inst in enumerate(self.order):
            inst.fmu.setTime(t)
            inst.set_states(y[self.bounds[j] : self.bounds[j + 1]])
        for inst, var, f in self.signals:
            inst.set({var: float(f(t))})
        self.wiring.settle(len(self.order) + 1)

    def rhs(self, t, y):
        self.place(t, y)
        return np.concatenate([inst.derivatives() for inst in self.order])

    def indicator(self, i: int, t: float, y: np.ndarray) -> float:
        self.place(t, y)
        j = int(np.searchsorted(self.offsets, i, side="right")) - 1
        return float(self.order[j].indicators()[i - self.offsets[j]])

    def states(self) -> np.ndarray:
        return np.concatenate([inst.states() for inst in self.order])

    def event(self, t: float, y: np.ndarray) -> np.ndarray:
        """The event iteration at (t, y): the states after it (re-initialised ones read again)."""
        self.place(t, y)
        changed = False
        for inst in self.order:
            inst.fmu.enterEventMode()
        for inst in self.order:
            changed |= inst.update()
        self.wiring.settle(len(self.order) + 1)
        for inst in self.order:
            inst.fmu.enterContinuousTimeMode()
        return self.states() if changed else y

    def sample(self, keys, row: np.ndarray, t: float, y: np.ndarray) -> None:
        """The recorded variables ``keys`` [(component, variable)] at (t, y) into ``row``."""
        self.place(t, y)
        for col, (name, var) in enumerate(keys):
            inst = self.instances[name]
            kind = inst.variables[var].type
            if kind in ("Integer", "Int32"):
                row[col] = (inst.fmu.getInteger if inst.version == 2 else inst.fmu.getInt32)([inst.vr(var)])[0]
            else:
                row[col] = inst.reals([var])[0]

    def run(self, stop_time: float, output_interval: float, record, rtol: float, method: str) -> dict[str, np.ndarray]:
        """Integrate from 0 to ``stop_time`` in segments (to the next time event, or ``SEGMENT``
        output points), each state event located, passed by ``EVENT_NUDGE`` and iterated."""
        from scipy.integrate import solve_ivp

        rhs, order = self.rhs, self.order
        event_functions = [_Root(self.indicator, i) for i in range(int(self.offsets[-1]))]
        y = self.states()
        atol = rtol * np.concatenate([inst.nominals() for inst in order])
        keys = [(name, var) for name, names in record.items() for var in names]
        n_out = int(round(stop_time / output_interval))
        times = np.arange(n_out + 1) * output_interval
        rows = np.empty((n_out + 1, len(keys)))
        events = 0
        t, k = 0.0, 1
        self.sample(keys, rows[0], t, y)
        while k <= n_out:
            t_event = min([inst.next_event for inst in order] + [np.inf])
            t_end = min(times[min(k + SEGMENT - 1, n_out)], t_event if t_event > t else np.inf)
            due = times[k:][times[k:] <= t_end]
            grid = due if due.size and due[-1] == t_end else np.append(due, t_end)
            sol = solve_ivp(
                rhs, (t, t_end), y, method=method, rtol=rtol, atol=atol, t_eval=grid, events=event_functions or None
            )
            if sol.status < 0:
                raise RuntimeError(f"the integration failed at t = {t:.9g} s: {sol.message}")
            reached = np.asarray(sol.t, dtype=float).ravel()  # [] when a root came before every output time
            for i in range(min(reached.size, due.size)):
                self.sample(keys, rows[k], float(reached[i]), sol.y[:, i])
                k += 1
            t, y = _last_root(sol) if sol.status == 1 else (float(t_end), sol.y[:, -1])
            if sol.status == 1:  # a state event: just past the root, then the event iteration
                nudge = EVENT_NUDGE * max(1.0, abs(t))
                past = solve_ivp(rhs, (t, t + nudge), y, method="RK45", rtol=rtol, atol=atol)
                t, y = float(past.t[-1]), past.y[:, -1]
                y = self.event(t, y)
                events += 1
            elif t_end == t_event:  # a time event
                y = self.event(t, y)
                events += 1
            self.place(t, y)
            if any(inst.fmu.completedIntegratorStep()[0] for inst in order):
                y = self.event(t, y)
                events += 1
        out = {"time": times, "events": np.array([events])}
        out.update({f"{name}.{var}": rows[:, j] for j, (name, var) in enumerate(keys)})
        return out
