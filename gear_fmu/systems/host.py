"""Drive a gear-mesh FMU from Python through fmpy's low-level FMI 2.0 or 3.0 co-simulation API.

A small, explicit wrapper in fmpy's style: it extracts the FMU once, resolves value references by
name, and exposes ``step``, ``get``, ``set`` and the FMU state calls, the same for both FMI
versions and both runtimes (PythonFMU or native). Used by the tests, the sweeps and the benchmarks.
"""

from __future__ import annotations

import numbers
import shutil
from collections.abc import Iterable
from ctypes import byref
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    free,
)
from fmpy.fmi3 import FMU3Slave

__all__ = ["MeshFMU", "OUTPUTS", "FMUInitializationError", "ParameterError", "coerce_start_values"]


class FMUInitializationError(RuntimeError):
    """The FMU refused its parameters; the message carries the FMU's own log."""


class ParameterError(ValueError):
    """A start value the FMU does not take: unknown name, not settable, or of the wrong kind."""


_KINDS = {"Real": "Real", "Float64": "Real", "Integer": "Integer", "Int32": "Integer", "Boolean": "Boolean"}


def coerce_start_values(declared: dict[str, tuple[str, str]], values: dict) -> dict:
    """Check start values against the FMU's variables, strictly, and return them in their FMI types.

    ``declared`` maps each variable name to (type, causality), type an FMI 2.0 or 3.0 type name.
    Only parameters and inputs may be set; a Real takes a number, an Integer a whole number (2.5 is
    refused, not truncated), a Boolean true or false (not "yes", not 1).

    Raises
    ------
    ParameterError
        An unknown name (the message lists the settable ones), an output or constant, or a value
        of the wrong kind.
    """
    settable = sorted(n for n, (_, causality) in declared.items() if causality in ("parameter", "input"))
    out = {}
    for name, value in values.items():
        if name not in declared:
            raise ParameterError(f"the FMU has no parameter or input {name!r}; settable: {', '.join(settable)}")
        kind, causality = _KINDS.get(declared[name][0]), declared[name][1]
        if causality not in ("parameter", "input"):
            raise ParameterError(
                f"{name} is {'an output' if causality == 'output' else 'not settable'} ({causality}); "
                f"settable: {', '.join(settable)}"
            )
        is_bool = isinstance(value, (bool, np.bool_))
        if kind == "Boolean":
            if not is_bool:
                raise ParameterError(f"{name} must be true or false (got {value!r})")
            value = bool(value)
        elif kind == "Integer":
            if is_bool or not isinstance(value, numbers.Integral):
                raise ParameterError(f"{name} must be a whole number (got {value!r})")
            value = int(value)
        elif kind == "Real":
            if is_bool or not isinstance(value, numbers.Real):
                raise ParameterError(f"{name} must be a number (got {value!r})")
            value = float(value)
        else:
            raise ParameterError(f"{name} has the unsupported type {declared[name][0]}")
        out[name] = value
    return out


OUTPUTS = (
    "pinion_speed",
    "gear_torque",
    "dte",
    "dte_rate",
    "mesh_force",
    "mesh_stiffness",
    "contact_state",
    "mesh_frequency",
)


class _LogDispatch:
    """The one FMI 2.0 logger of this process's MeshFMU instances.

    fmpy formats an FMI 2.0 log message's variadic arguments in a C proxy that is one per process:
    it calls the logger of the callbacks registered with it last. A logger that dies with its
    instance (a closed MeshFMU's) would leave the proxy pointing at freed memory, and the next FMU
    to log through fmpy's default callbacks would crash the process. So every instance registers
    this logger, kept for the process's lifetime, and its ``componentEnvironment`` token tells it
    where that instance's messages go; a message from any other instance goes to fmpy's printer.
    """

    def __init__(self):
        self._sinks: dict[int, list] = {}
        self._next = 1
        self.logger = fmi2CallbackLoggerTYPE(self._log)

    def register(self, sink: list) -> int:
        token, self._next = self._next, self._next + 1
        self._sinks[token] = sink
        return token

    def release(self, token) -> None:
        self._sinks.pop(token, None)

    def _log(self, env, instance, status, category, message):
        sink = self._sinks.get(env or 0)
        if sink is not None:
            sink.append((int(status), message.decode("utf-8", "replace")))
            return
        from fmpy.fmi2 import printLogMessage

        printLogMessage(env, instance, status, category, message)


_DISPATCH = _LogDispatch()  # process-wide, as fmpy's proxy is (see _LogDispatch)


@dataclass
class MeshFMU:
    """One instance of a gear-mesh FMU (or any FMI 2.0 CS FMU) under fmpy.

    Parameters
    ----------
    path : str or Path
        The ``.fmu`` file.
    instance_name : str
        FMI instance name.
    parameters : mapping, optional
        Start values of parameters and inputs, set before initialization (by variable name).
    start_time : float
        Simulation start [s].
    """

    path: str | Path
    instance_name: str = "mesh"
    parameters: dict = field(default_factory=dict)
    start_time: float = 0.0

    def __post_init__(self):
        self.path = Path(self.path)
        if not self.path.is_file():
            raise FileNotFoundError(f"FMU not found: {self.path}")
        self.description = read_model_description(str(self.path))
        self._vars = {v.name: v for v in self.description.modelVariables}
        self.parameters = coerce_start_values(
            {n: (v.type, v.causality) for n, v in self._vars.items()}, dict(self.parameters)
        )
        self._dir = extract(str(self.path))
        self.fmi_version = 3 if self.description.fmiVersion.startswith("3") else 2
        self.messages: list[tuple[int, str]] = []
        if self.fmi_version == 2:
            self._fmu = FMU2Slave(
                guid=self.description.guid,
                unzipDirectory=self._dir,
                modelIdentifier=self.description.coSimulation.modelIdentifier,
                instanceName=self.instance_name,
            )
            self._callbacks = self._make_callbacks()
            self._fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
            self._fmu.setupExperiment(startTime=self.start_time)
            self.set_reals, self.get_reals_vr, self.get_integers_vr = (
                self._fmu.setReal,
                self._fmu.getReal,
                self._fmu.getInteger,
            )
            self._setters = {
                "Real": self._fmu.setReal,
                "Integer": self._fmu.setInteger,
                "Boolean": self._fmu.setBoolean,
            }
            self._getters = {
                "Real": self._fmu.getReal,
                "Integer": self._fmu.getInteger,
                "Boolean": self._fmu.getBoolean,
            }
        else:
            self._fmu = FMU3Slave(
                guid=self.description.instantiationToken,
                unzipDirectory=self._dir,
                modelIdentifier=self.description.coSimulation.modelIdentifier,
                instanceName=self.instance_name,
            )

            def log_message(env, status, category, message):
                self.messages.append((int(status), message.decode("utf-8", "replace")))

            self._fmu.instantiate(loggingOn=True, logMessage=log_message)
            self.set_reals, self.get_reals_vr, self.get_integers_vr = (
                self._fmu.setFloat64,
                self._fmu.getFloat64,
                self._fmu.getInt32,
            )
            self._setters = {
                "Float64": self._fmu.setFloat64,
                "Int32": self._fmu.setInt32,
                "Boolean": self._fmu.setBoolean,
            }
            self._getters = {
                "Float64": self._fmu.getFloat64,
                "Int32": self._fmu.getInt32,
                "Boolean": self._fmu.getBoolean,
            }
        try:
            if self.fmi_version == 2:
                self._fmu.enterInitializationMode()
            else:
                self._fmu.enterInitializationMode(startTime=self.start_time)
            for name, value in self.parameters.items():
                self.set(name, value)
            try:
                self._fmu.exitInitializationMode()
                failed = None
            except FMICallException as exc:  # an Error: the reason is in the log
                failed = exc
            refused = [m for status, m in self.messages if status >= 3]
            if refused:  # the FMU said why (PythonFMU alone refuses with an error log and returns OK)
                raise FMUInitializationError("; ".join(refused))
            if failed is not None:
                raise failed
        except Exception as exc:
            log = "; ".join(m for _, m in self.messages) or "no log message"
            self._fmu.freeInstance()
            self._fmu = None
            shutil.rmtree(self._dir, ignore_errors=True)
            if isinstance(exc, FMUInitializationError):
                raise FMUInitializationError(f"{self.path.name}: initialization refused: {log}") from None
            raise FMUInitializationError(f"{self.path.name}: initialization failed ({exc}): {log}") from exc
        self.time = self.start_time
        self._real_out = [self.vr(n) for n in OUTPUTS if n in self._vars and self._vars[n].type in ("Real", "Float64")]

    def _make_callbacks(self):
        """FMI callbacks whose messages land in ``self.messages`` as (status, message) pairs, through
        the process's one logger (:data:`_DISPATCH`)."""
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = _DISPATCH.logger
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        callbacks.componentEnvironment = _DISPATCH.register(self.messages)
        self._log_token = callbacks.componentEnvironment
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(byref(callbacks))  # formats the variadic message in C
        except (ImportError, OSError, AttributeError):  # pragma: no cover - platform without the proxy
            pass
        return callbacks

    def vr(self, name: str) -> int:
        """Value reference of a variable, with a clear error for a wrong name."""
        try:
            return self._vars[name].valueReference
        except KeyError:
            raise KeyError(f"the FMU has no variable {name!r}; it has {sorted(self._vars)}") from None

    def set(self, name: str, value) -> None:
        """Set a Real/Float64, Integer/Int32 or Boolean variable by name."""
        var = self._vars.get(name)
        if var is None:
            self.vr(name)
        convert = {"Real": float, "Float64": float, "Integer": int, "Int32": int, "Boolean": bool}.get(var.type)
        if convert is None:
            raise TypeError(f"variable {name!r} has unsupported type {var.type}")
        self._setters[var.type]([var.valueReference], [convert(value)])

    def get(self, name: str):
        var = self._vars.get(name)
        if var is None:
            self.vr(name)
        return self._getters[var.type]([var.valueReference])[0]

    def get_reals(self, names: Iterable[str]) -> list[float]:
        return self.get_reals_vr([self.vr(n) for n in names])

    def step(self, step_size: float) -> None:
        """One doStep of ``step_size`` seconds from the current time."""
        self._fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=step_size)
        self.time += step_size

    @property
    def raw(self) -> FMU2Slave | FMU3Slave:
        """The underlying fmpy ``FMU2Slave`` or ``FMU3Slave``, for FMI calls this wrapper does not cover."""
        return self._fmu

    def get_state(self):
        """A copy of the complete FMU state, with the current time."""
        state = self._fmu.getFMUstate() if self.fmi_version == 2 else self._fmu.getFMUState()
        return state, self.time

    def set_state(self, saved) -> None:
        state, self.time = saved
        if self.fmi_version == 2:
            self._fmu.setFMUstate(state)
        else:
            self._fmu.setFMUState(state)

    def free_state(self, saved) -> None:
        """Release a state of :meth:`get_state` (fmi2FreeFMUstate / fmi3FreeFMUState)."""
        state, _ = saved
        if self.fmi_version == 2:
            self._fmu.freeFMUstate(state)
        else:
            self._fmu.freeFMUState(state)

    def serialize(self, saved) -> tuple[bytes, float]:
        state, time = saved
        data = self._fmu.serializeFMUstate(state) if self.fmi_version == 2 else self._fmu.serializeFMUState(state)
        return bytes(data), time

    def deserialize(self, blob) -> tuple:
        data, time = blob
        if self.fmi_version == 2:
            return self._fmu.deSerializeFMUstate(data), time
        return self._fmu.deserializeFMUState(data), time

    def close(self) -> None:
        """Terminate and free the instance and remove the extracted files."""
        if self._fmu is not None:
            try:
                self._fmu.terminate()
            finally:
                self._fmu.freeInstance()
                self._fmu = None
                _DISPATCH.release(getattr(self, "_log_token", None))
                shutil.rmtree(self._dir, ignore_errors=True)

    def __enter__(self) -> MeshFMU:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
