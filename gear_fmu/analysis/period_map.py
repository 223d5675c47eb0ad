"""The period map of the mesh: (q, dq/dt) at x = 0, and the state ``cycles`` mesh periods later.

The unknown of the shooting in :mod:`gear_fmu.analysis.response` (whose docstring derives it): the
same kernel step as the FMU's doStep, from the state an FMU initialised with ``static_start =
false``, ``initial_dte = q``, ``initial_dte_rate = dq/dt`` and ``initial_mesh_phase = 0`` holds.
Two ways to it: on the FMU's slave class in this process (``DirectPeriodMap``, the fast path) or
through the FMU under fmpy (``FmuPeriodMap``, the validation path, native or PythonFMU).
"""

from __future__ import annotations

import math

import numpy as np

from gear_fmu.fmu_info import tables_from_fmu

__all__ = ["RESPONSE_CONTROLLED", "DirectPeriodMap", "FmuPeriodMap", "check_parameters", "period_map"]

# Set by the response itself (the start state, the swept speed and the torque of the map).
RESPONSE_CONTROLLED = ("static_start", "initial_dte", "initial_dte_rate", "initial_mesh_phase", "gear_speed")


class DirectPeriodMap:
    """The period map on the FMU's slave class in this process (the fast path, the same kernel)."""

    via = "direct"

    def __init__(self, tables: dict, parameters: dict):
        from gear_fmu.analysis.steppers import DirectStepper

        self._stepper = DirectStepper(tables, parameters)
        self._slave = self._stepper.slave
        self.teeth_gear = self._stepper.teeth_gear
        self.half_backlash = float(self._slave.half_backlash)
        self.integrated_cycles = 0

    def _start(self, q: float, v: float, frequency: float) -> None:
        self._stepper.set_speed(2 * math.pi * frequency / self.teeth_gear)
        self._slave.place_state(q, v, 0.0)

    def end_state(self, q: float, v: float, frequency: float, cycles: int) -> tuple[float, float]:
        """(q, dq/dt) ``cycles`` mesh periods after (q, dq/dt) at x = 0 [m, m/s]."""
        self._start(q, v, frequency)
        self._stepper.step(cycles / frequency)
        self.integrated_cycles += cycles
        end_q, end_v, _ = self._stepper.sample()
        return end_q, end_v

    def samples(self, q: float, v: float, frequency: float, cycles: int, per_cycle: int):
        """q [m], u - b [m] and the contact state after each of cycles * per_cycle equal steps (one
        kernel call, as a sweep point's record)."""
        self._start(q, v, frequency)
        n = cycles * per_cycle
        out_q, out_contact = np.empty(n), np.empty(n, dtype=np.int64)
        self._stepper.run_point(1.0 / frequency, 0, per_cycle, out_q, out_contact)
        phases = 2 * math.pi * np.arange(1, n + 1) / per_cycle
        epsilon = np.array([self._slave.unloaded_error_at(x) for x in phases])
        self.integrated_cycles += cycles
        return out_q, out_q - epsilon - self.half_backlash, out_contact

    def close(self) -> None:
        self._stepper.close()


class FmuPeriodMap:
    """The period map through the FMU under fmpy (the validation path), native or PythonFMU.

    An FMI 2.0 co-simulation FMU cannot be put into an arbitrary state, so each evaluation resets
    the instance (fmi2Reset) and initialises it from (q, dq/dt) at x = 0 through the parameters
    static_start = false, initial_dte, initial_dte_rate and initial_mesh_phase; then it steps."""

    via = "fmu"

    def __init__(self, path, parameters: dict):
        from gear_fmu.systems.host import MeshFMU

        self._fmu = MeshFMU(path, "response", parameters=parameters)
        self._parameters = dict(parameters)
        tables = tables_from_fmu(path)
        self.teeth_gear = int(tables["teeth_gear"])
        self.half_backlash = float(self._parameters.get("half_backlash", tables["half_backlash"]))
        self._vr_state = [self._fmu.vr("dte"), self._fmu.vr("dte_rate")]
        self._vr_margin = [self._fmu.vr("dte"), self._fmu.vr("unloaded_transmission_error")]
        self._vr_contact = [self._fmu.vr("contact_state")]
        self.integrated_cycles = 0

    def _start(self, q: float, v: float, frequency: float) -> None:
        fmu, raw = self._fmu, self._fmu.raw
        raw.reset()
        if fmu.fmi_version == 2:
            raw.setupExperiment(startTime=0.0)
            raw.enterInitializationMode()
        else:
            raw.enterInitializationMode(startTime=0.0)
        start = {
            **self._parameters,
            "static_start": False,
            "initial_dte": q,
            "initial_dte_rate": v,
            "initial_mesh_phase": 0.0,
            "gear_speed": 2 * math.pi * frequency / self.teeth_gear,
        }
        for name, value in start.items():
            fmu.set(name, value)
        raw.exitInitializationMode()
        fmu.time = 0.0

    def end_state(self, q: float, v: float, frequency: float, cycles: int) -> tuple[float, float]:
        self._start(q, v, frequency)
        self._fmu.step(cycles / frequency)
        self.integrated_cycles += cycles
        end_q, end_v = self._fmu.get_reals_vr(self._vr_state)
        return end_q, end_v

    def samples(self, q: float, v: float, frequency: float, cycles: int, per_cycle: int):
        self._start(q, v, frequency)
        n = cycles * per_cycle
        out_q, out_margin, out_contact = np.empty(n), np.empty(n), np.empty(n, dtype=int)
        h = 1.0 / (frequency * per_cycle)
        for j in range(n):
            self._fmu.step(h)
            dte, epsilon = self._fmu.get_reals_vr(self._vr_margin)
            out_q[j], out_margin[j] = dte, dte - epsilon - self.half_backlash
            out_contact[j] = self._fmu.get_integers_vr(self._vr_contact)[0]
        self.integrated_cycles += cycles
        return out_q, out_margin, out_contact

    def close(self) -> None:
        self._fmu.close()


def check_parameters(parameters: dict | None) -> dict:
    """The FMU parameters a response is asked for, refused (ValueError, naming them) where the
    response sets them itself."""
    given = dict(parameters or {})
    fixed = sorted(set(given) & set(RESPONSE_CONTROLLED + ("pinion_torque", "etc_enabled")))
    if fixed:
        raise ValueError(
            f"{', '.join(fixed)} are set by the response itself (the torque and --no-etc are arguments); "
            "leave them out of the parameters"
        )
    return given


def period_map(source, torque: float, etc: bool = True, via: str = "direct", parameters: dict | None = None):
    """A period map of an FMU (path) or its tables (dict, direct only) at ``torque`` [N m]."""
    given = check_parameters(parameters)
    params = {**given, "pinion_torque": float(torque), "etc_enabled": bool(etc)}
    if via == "direct":
        tables = source if isinstance(source, dict) else tables_from_fmu(source)
        return DirectPeriodMap(tables, {**params, "gear_speed": 1.0})
    if via == "fmu":
        if isinstance(source, dict):
            raise ValueError("via='fmu' needs the FMU's path, not its tables")
        return FmuPeriodMap(source, {**params, "gear_speed": 1.0})
    raise ValueError(f"via must be 'direct' or 'fmu' (got {via!r})")
