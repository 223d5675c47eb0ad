"""The PythonFMU slave's stepping: a communication step, its checks and inputs, the direct feedthrough
of co-simulation, and the one-call paths of the analyses (a sweep point, a placed state).

gearmesh.c's gm_do_step, take_inputs, hold_gear_speed and cs_feed_through in Python, operation for
operation (``tests/test_native.py`` compares the runtimes bit for bit). The integrator itself is the
kernel (kernel.py, or its C library) bound to the instance's arrays once (``_bind_kernel``); the
per-step path of ``do_step`` calls it with nothing else to check when the step repeats the last one.

A template as slave.py is: ``gear_fmu.export.build`` copies it into each FMU under its own name.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any

from pythonfmu.enums import Fmi2Status

from gear_fmu.runtime.fmi_support import (  # @runtime-import
    STEPPING,
    TERMINATED,
    StepRefused,
    never_raises,
    nothing,
    refused,
)

__all__ = ["SteppingMixin", "MAX_SUBSTEPS_PER_CALL"]

MAX_SUBSTEPS_PER_CALL = 2_000_000


class SteppingMixin:
    """The stepping of ``GearMeshSlave`` (gear_fmu.runtime.slave), which provides the instance's
    attributes, ``_kernel``, ``_error``, ``_load_coefficients`` and ``_update_outputs``."""

    # What GearMeshSlave provides (declared for the type checker).
    _kernel: Any
    _state: Any
    _params: Any
    _coef: Any
    _knots: Any
    _base_g: float
    _teeth_g: int
    _pinion_model: bool
    _gear_angle: float
    _clamp: int
    _warned_reverse: bool
    _last_torque: float
    _last_speed: float
    pinion_torque: float
    gear_speed: float
    half_backlash: float
    harmonics: int
    steps_per_cycle: int
    _load_coefficients: Callable[[float], int]
    _update_outputs: Callable[[], None]
    log: Callable[..., None]

    def _note_clamp(self, torque):
        """Log that |T| lies above the table (once per excursion): a real limit of the build, as a
        notice with status OK, so a strict master runs on (the launcher and the native runtime pass
        notices to the host whatever loggingOn says).

        Above the last torque the harmonics of that torque are held, which understates the contact
        extension (ETC) of the heavier load. Below the first torque (a start from rest, a load
        reversal through zero) the first point's coefficients hold, quietly: the load W = T / R_bp is
        applied in full, so the static deflection W / K_m tends to zero with the load and the held
        stiffness affects only the light-load dynamics. There the real mesh is a little softer (the
        Hertz stiffness goes as F^0.1, Eq. 2.5) and its contact shorter (ETC vanishes with the load),
        so near T = 0 the FMU's natural frequency is that of the table's first torque.
        """
        top = self._grid[-1]
        self.log(
            f"pinion_torque |T| = {abs(torque):.17g} N.m is above the stiffness table "
            f"[{self._grid[0]:.17g}, {top:.17g}] N.m: the stiffness harmonics of {top:.17g} N.m are held "
            f"(the load itself is applied in full); rebuild with a wider --torque-range",
            Fmi2Status.ok,
        )

    def do_step(self, current_time, step_size):
        # The per-step case, without the wrapper's call: the same step as the last accepted one (a
        # sweep's transient, a fixed-step master), whose checks and parameters all hold, so only
        # the time is new. Anything else, or anything raised here, takes the checked path.
        try:
            fast = self._fast
            if step_size == fast[0] and self.pinion_torque == fast[1] and self.gear_speed == fast[2]:
                state = self._state
                time_before = state[0]  # index 0 is kernel.TIME (a literal here: this is the per-step path)
                if time_before != current_time:  # a host that steps on contiguously needs no write
                    state[0] = current_time
                if self._step(step_size) >= 0:
                    self._gear_angle = self._gear_angle + step_size * fast[2]
                    return True
                state[0] = time_before
                self._fast = (math.nan, math.nan, math.nan)
                return self._error(
                    f"the integration diverged in the step at t = {current_time:g} s; step refused, state kept",
                    Fmi2Status.discard,
                )
        except Exception:  # noqa: BLE001 - the checked path below logs what goes wrong
            pass
        return self._checked_step(current_time, step_size)

    @never_raises(refused)
    def _checked_step(self, current_time, step_size):
        kernel = self._kernel
        state = self._state
        try:
            saved = self._prepare(current_time, step_size)
        except StepRefused as refused:
            return self._error(str(refused), refused.status)
        # The kernel writes the state back only when the step ended finite.
        if self._step(step_size) < 0:
            state[kernel.TIME], state[kernel.DTE_RATE], state[kernel.GEAR_SPEED] = saved
            self._fast = (math.nan, math.nan, math.nan)
            return self._error(
                f"the integration diverged in the step at t = {current_time:g} s; step refused, state kept",
                Fmi2Status.discard,
            )
        self._gear_angle = self._gear_angle + step_size * self.gear_speed
        self._fast = (step_size, self.pinion_torque, self.gear_speed)
        self._output_inputs = (self.pinion_torque, self.gear_speed)
        return True

    def _bind_kernel(self):
        """The kernel's advance bound to this instance's arrays; the fast path starts empty."""
        kernel = self._kernel
        bind = getattr(kernel, "bind", None)
        if bind is not None:
            self._step = bind(self._state, self._coef, self._harmonics, self._params, self._knots)
        else:
            advance = kernel.advance_hunting if self._knot_tables else kernel.advance_cycle  # numba compiles one
            self._step = functools.partial(advance, self._state, self._coef, self._harmonics, self._params, self._knots)
        self._fast = (math.nan, math.nan, math.nan)

    def _take_inputs(self, refusal: str) -> None:
        """Take the current pinion_torque and gear_speed (as gm_do_step's take_inputs does): the
        coefficients of a new torque with the notice of an excursion above the table, the notice of
        a reversed speed, and the phase rate, line speed and sub-step limit of the gear speed.
        Raises StepRefused (Error) for an input that is not finite, its message ending in refusal."""
        kernel = self._kernel
        torque, speed = self.pinion_torque, self.gear_speed
        p = self._params
        if torque != self._last_torque or speed != self._last_speed:  # else p is already set for them
            if not math.isfinite(torque):
                raise StepRefused(f"input pinion_torque must be finite (got {torque}); {refusal}")
            if not math.isfinite(speed):
                raise StepRefused(f"input gear_speed must be finite (got {speed}); {refusal}")
            if torque != self._last_torque:
                flag = self._load_coefficients(torque)
                if flag > 0 and self._clamp <= 0:  # once per excursion above the table
                    self._note_clamp(torque)
                self._clamp = flag
                self._fn_step = self._fn_limited_step()
            if speed < 0.0 and not self._warned_reverse:
                self._warned_reverse = True
                # a reversal is normal operation: a notice with status OK, as in the native runtime
                self.log("gear_speed is negative: the mesh phase runs backwards (reversed rotation)", Fmi2Status.ok)
            rate = self._teeth_g * speed
            p[kernel.PHASE_RATE] = rate
            p[kernel.LINE_SPEED] = self._base_g * speed
            fm_step = 2 * math.pi / (self.steps_per_cycle * abs(rate)) if rate else math.inf
            p[kernel.MAX_STEP] = min(fm_step, self._fn_step)
            self._last_speed = speed

    def _prepare(self, current_time, step_size):
        """Check a step from ``current_time`` and set the kernel parameters for it; returns the state
        entries to restore if it fails. Raises StepRefused with the message."""
        kernel = self._kernel
        if self._phase == TERMINATED:
            raise StepRefused("doStep called after terminate")
        if self._phase != STEPPING:
            raise StepRefused(
                f"{self._refusal}; step refused"
                if self._refusal
                else "doStep called before the FMU was initialized (exitInitializationMode)"
            )
        if not math.isfinite(current_time):
            raise StepRefused(
                f"communication point must be finite (got {current_time} s); step refused, state kept",
                Fmi2Status.discard,
            )
        if not (math.isfinite(step_size) and step_size > 0.0):
            raise StepRefused(
                f"communication step size must be finite and > 0 s (got {step_size}); step refused, state kept",
                Fmi2Status.discard,
            )
        self._take_inputs("step refused, state kept")
        p = self._params
        if step_size > MAX_SUBSTEPS_PER_CALL * p[kernel.MAX_STEP]:  # no division: the limit may be 0
            raise StepRefused(
                f"communication step {step_size:g} s needs more than {MAX_SUBSTEPS_PER_CALL} sub-steps "
                f"(sub-step {p[kernel.MAX_STEP]:.3g} s); use a step below {MAX_SUBSTEPS_PER_CALL * p[kernel.MAX_STEP]:.3g} s",
                Fmi2Status.discard,
            )
        state = self._state
        saved = state[kernel.TIME], state[kernel.DTE_RATE], state[kernel.GEAR_SPEED]
        state[kernel.TIME] = current_time
        self._hold_gear_speed()
        return saved

    def _hold_gear_speed(self) -> None:
        """Hold the set gear speed in the state, the one the kernel integrates with. With the pinion
        mass model w_p is the state, so a new gear speed changes q' = R_bp w_p - R_bg w_g at once
        (gearmesh.c's hold_gear_speed)."""
        kernel = self._kernel
        state, speed = self._state, self.gear_speed
        if self._pinion_model and speed != state[kernel.GEAR_SPEED]:
            state[kernel.DTE_RATE] = state[kernel.DTE_RATE] - self._base_g * (speed - state[kernel.GEAR_SPEED])
        state[kernel.GEAR_SPEED] = speed

    @never_raises(nothing)
    def _feed_through(self) -> None:
        """Co-simulation's direct feedthrough, the one Model Exchange has and ModelStructure declares:
        outputs read after a new pinion_torque or gear_speed, before the next doStep, are those at
        the current state with the new inputs, as doStep would start from it (gearmesh.c's
        cs_feed_through, operation for operation).

        The inputs are taken as doStep takes them: the coefficients of the new torque and, with the
        pinion mass model, the jump q' = R_bp w_p - R_bg w_g of a new gear speed (w_p is the state).
        The outputs are then stored as initialisation stores them. So the next doStep finds its
        inputs taken, and its result is the same bit for bit whether or not the outputs were read in
        between. An input that is not finite is an Error, and the last step's outputs are kept."""
        try:
            self._take_inputs("the outputs are those of the last step")
        except StepRefused as refused:
            self.log(str(refused), refused.status)
            return
        self._hold_gear_speed()
        self._update_outputs()
        self._output_inputs = (self.pinion_torque, self.gear_speed)
        self._fast = (math.nan, math.nan, math.nan)  # the next step takes the checked path, which records them

    def run_point(self, current_time, period, transient_cycles, samples_per_cycle, q_out, contact_out):
        """One frequency point of a stepped sweep in one kernel call (not an FMI call).

        The same as ``transient_cycles`` do_steps of ``period`` from ``current_time`` and then
        ``len(q_out)`` of period / samples_per_cycle with q and the contact state sampled after
        each, at the current inputs: the same kernel steps, bit for bit. Returns the time at the
        end; raises RuntimeError if a step is refused or diverges.
        """
        kernel = self._kernel
        try:
            self._prepare(current_time, period)
        except StepRefused as refused:
            raise RuntimeError(f"sweep point refused at t = {current_time:g} s: {refused}") from None
        if (
            kernel.sweep_point(
                self._state,
                self._coef,
                self._harmonics,
                self._params,
                self._knots,
                period,
                transient_cycles,
                samples_per_cycle,
                q_out,
                contact_out,
            )
            < 0
        ):
            raise RuntimeError(f"the integration diverged in the sweep point from t = {current_time:g} s")
        self._gear_angle = self._gear_angle + (self._state[kernel.TIME] - current_time) * self.gear_speed
        self._output_inputs = (self.pinion_torque, self.gear_speed)
        return float(self._state[kernel.TIME])

    def place_state(self, dte: float, dte_rate: float, mesh_phase: float) -> None:
        """Put the mesh at q = ``dte`` [m], dq/dt = ``dte_rate`` [m/s] and the mesh phase x [rad] (not an
        FMI call): what initialisation does with static_start off, so the same start state as an
        FMU initialised with initial_dte, initial_dte_rate and initial_mesh_phase, the contact state
        from u = q - epsilon(x). The shooting of :mod:`gear_fmu.analysis.response` starts its periods here."""
        kernel = self._kernel
        s = self._state
        s[kernel.PHASE] = mesh_phase % self._params[kernel.PERIOD]
        _, e, _ = kernel.mesh_at(self._coef, int(self.harmonics), self._params, self._knots, s[kernel.PHASE])
        s[kernel.DTE], s[kernel.DTE_RATE] = dte, dte_rate
        s[kernel.CONTACT] = float(kernel.contact_state(s[kernel.DTE] - e, self.half_backlash))

    def unloaded_error_at(self, mesh_phase: float) -> float:
        """epsilon at the mesh phase x [rad] and the current torque [m] (the unloaded_transmission_error
        output at that phase, without the FMI layer)."""
        kernel = self._kernel
        x = mesh_phase % self._params[kernel.PERIOD]
        return float(kernel.mesh_at(self._coef, int(self.harmonics), self._params, self._knots, x)[1])

    def mesh_state(self) -> tuple[float, float, int]:
        """(q [m], dq/dt [m/s], contact state) now: what a sweep samples, without the FMI layer."""
        kernel = self._kernel
        s = self._state
        return float(s[kernel.DTE]), float(s[kernel.DTE_RATE]), int(s[kernel.CONTACT])

    def _fn_limited_step(self):
        """Sub-step limit from the natural frequency: 1 / (steps_per_cycle f_n) [s]."""
        kernel = self._kernel
        fn = math.sqrt(max(self._coef[0], 1.0) / self._params[kernel.MASS]) / (2 * math.pi)
        return 1.0 / (int(self.steps_per_cycle) * fn)
