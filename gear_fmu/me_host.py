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

__all__ = ["simulate_me", "EVENT_NUDGE"]

EVENT_NUDGE = 1e-12  # [s] past a located root, relative to max(1, |t|): the indicator's new side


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
        """The event iteration; True when the continuous states were re-initialised."""
        changed = False
        while True:
            if self.version == 2:
                needed, terminate, _, values, _, _ = self.fmu.newDiscreteStates()
            else:
                needed, terminate, _, values, _, _ = self.fmu.updateDiscreteStates()
            changed |= bool(values)
            if terminate:
                raise RuntimeError("the FMU asked to terminate the simulation")
            if not needed:
                return changed

    def states(self) -> np.ndarray:
        self.fmu.getContinuousStates(self._x, self.nx)
        return np.array(self._x[:])

    def nominals(self) -> np.ndarray:
        buf = (c_double * self.nx)()
        self.fmu.getNominalsOfContinuousStates(buf, self.nx)
        return np.array(buf[:])

    def point(self, t: float, x: np.ndarray, inputs: Mapping[str, float]) -> None:
        self.fmu.setTime(t)
        self.set(inputs)
        self._x[:] = [float(v) for v in x]
        self.fmu.setContinuousStates(self._x, self.nx)

    def derivatives(self) -> np.ndarray:
        if self.version == 2:
            self.fmu.getDerivatives(self._dx, self.nx)
        else:
            self.fmu.getContinuousStateDerivatives(self._dx, self.nx)
        return np.array(self._dx[:])

    def indicators(self) -> np.ndarray:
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
    ``output_interval``, "events": the number of state and step events as a 1-element array}.
    """
    from scipy.integrate import solve_ivp

    if not (np.isfinite(stop_time) and stop_time > 0 and np.isfinite(output_interval) and output_interval > 0):
        raise ValueError(f"stop_time and output_interval must be finite and > 0 s (got {stop_time}, {output_interval})")
    inputs = dict(inputs or {})
    inst = _Instance(Path(fmu), parameters or {})

    def inputs_at(t: float) -> dict[str, float]:
        return {name: float(f(t)) for name, f in inputs.items()}

    try:
        if inst.version == 2:
            inst.fmu.setupExperiment(startTime=0.0)
            inst.fmu.enterInitializationMode()
        else:
            inst.fmu.enterInitializationMode(startTime=0.0)
        inst.set(inst.parameters)
        inst.set(inputs_at(0.0))
        inst.fmu.exitInitializationMode()
        inst.update()
        inst.fmu.enterContinuousTimeMode()
        x = inst.states()
        atol = rtol * inst.nominals()
        kinds = {n: inst.variables[n].type for n in outputs}
        n_out = int(round(stop_time / output_interval))
        times = np.arange(n_out + 1) * output_interval
        rows = np.empty((n_out + 1, len(outputs)))
        events = 0

        def rhs(t, y):
            inst.point(t, y, inputs_at(t))
            return inst.derivatives()

        def indicator(i):
            def z(t, y):
                inst.point(t, y, inputs_at(t))
                return inst.indicators()[i]

            z.terminal = True
            return z

        event_functions = [indicator(i) for i in range(inst.nz)]

        def record(k: int, t: float, y: np.ndarray) -> None:
            inst.point(t, y, inputs_at(t))
            for j, name in enumerate(outputs):
                if kinds[name] in ("Integer", "Int32"):
                    getter = inst.fmu.getInteger if inst.version == 2 else inst.fmu.getInt32
                    rows[k, j] = getter([inst.vr(name)])[0]
                else:
                    rows[k, j] = inst.reals([name])[0]

        def event(t: float, y: np.ndarray) -> np.ndarray:
            inst.point(t, y, inputs_at(t))
            inst.fmu.enterEventMode()
            changed = inst.update()
            inst.fmu.enterContinuousTimeMode()
            return inst.states() if changed else y

        t = 0.0
        record(0, t, x)
        for k in range(1, n_out + 1):
            t_end = times[k]
            while t < t_end:
                sol = solve_ivp(rhs, (t, t_end), x, method=method, rtol=rtol, atol=atol, events=event_functions)
                if sol.status < 0:
                    raise RuntimeError(f"the integration failed at t = {t:.9g} s: {sol.message}")
                t, x = float(sol.t[-1]), sol.y[:, -1]
                if sol.status == 1:  # a root: step just past it, then the event iteration there
                    nudge = EVENT_NUDGE * max(1.0, abs(t))
                    past = solve_ivp(rhs, (t, min(t + nudge, t_end)), x, method="RK45", rtol=rtol, atol=atol)
                    t, x = float(past.t[-1]), past.y[:, -1]
                    x = event(t, x)
                    events += 1
            inst.point(t, x, inputs_at(t))
            enter, terminate = inst.fmu.completedIntegratorStep()
            if terminate:
                raise RuntimeError("the FMU asked to terminate the simulation")
            if enter:
                x = event(t, x)
                events += 1
            record(k, t, x)
        out = {"time": times, "events": np.array([events])}
        out.update({name: rows[:, j] for j, name in enumerate(outputs)})
        return out
    finally:
        inst.close()
