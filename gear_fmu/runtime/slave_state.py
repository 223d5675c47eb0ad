"""The PythonFMU slave's FMU states: the state as a plain dict, its serialised form, and the checks a
restored state must pass.

A state is JSON-serialisable (its bytes are its JSON), tied to the FMU by its GUID. A state to
restore is checked field by field (``_layout_problem``: types, sizes, finiteness, ranges) before it
is applied, and after (``_restored_problem``: the coefficients, mass, damping and knot placement that
its parameters give, bit for bit); a refused one is logged with its reason and the current state is
kept, as the native runtime's gm_state.c and gm_validate.c do.

A template as slave.py is: ``gear_fmu.export.build`` copies it into each FMU under its own name.
"""

from __future__ import annotations

import json
import math

import numpy as np
from pythonfmu.enums import Fmi2Status

from gear_fmu.runtime.fmi_support import INSTANTIATED, STEPPING, TERMINATED, never_raises, nothing  # @runtime-import

__all__ = ["FmuStateMixin"]


class FmuStateMixin:
    """The FMU states of ``GearMeshSlave`` (gear_fmu.runtime.slave), which provides the instance's
    attributes, ``_kernel``, ``_check_parameters``, ``_load_coefficients``, ``_selected_knots``,
    ``_bind_kernel`` and ``_fn_limited_step``."""

    @never_raises(lambda self: {"_invalid": "the state could not be read"})
    def _get_fmu_state(self):
        return {
            "guid": str(self.guid),
            "inputs": [self.pinion_torque, self.gear_speed],
            "output_inputs": list(self._output_inputs),
            "gear_angle": float(self._gear_angle),
            "parameters": [
                self.damping_ratio,
                self.half_backlash,
                bool(self.etc_enabled),
                bool(self.damping_when_apart),
                int(self.harmonics),
                int(self.steps_per_cycle),
                bool(self.static_start),
                self.initial_dte,
                self.initial_dte_rate,
                self.initial_mesh_phase,
                int(self.mass_model),
                int(self.damping_reference),
                self.extra_pinion_inertia,
                bool(self.unloaded_error_enabled),
            ],
            "state": self._state.tolist(),
            "params": self._params.tolist(),
            "coef": self._coef.tolist(),
            "flags": [self._initialized, self._clamp, self._warned_reverse, self._last_torque, self._refusal],
            "phase": self._phase,
        }

    @staticmethod
    def _fmu_state_from_bytes(state: bytes):
        """The state from its serialised bytes; a foreign or corrupt byte string becomes a refusal marker."""
        try:
            data = json.loads(state.decode("utf-8"))
        except (UnicodeDecodeError, ValueError) as exc:
            return {"_invalid": f"not a serialized state of a gear-fmu FMU ({type(exc).__name__})"}
        return data if isinstance(data, dict) else {"_invalid": "not a serialized state of a gear-fmu FMU"}

    @never_raises(nothing)
    def _set_fmu_state(self, state):
        if not isinstance(state, dict) or "_invalid" in state or state.get("guid") != str(self.guid):
            reason = (
                state.get("_invalid")
                if isinstance(state, dict) and "_invalid" in state
                else "the state belongs to another FMU (its GUID differs)"
            )
            self.log(f"FMU state refused: {reason}; the current state is kept", Fmi2Status.error)
            return
        problem = self._layout_problem(state)
        if problem is None:
            kept = self._get_fmu_state()
            try:
                self._apply_state(state)
                problem = self._restored_problem()
            except (ArithmeticError, ValueError, TypeError, IndexError) as exc:
                problem = f"its values do not compute ({type(exc).__name__}: {exc})"
            if problem is not None:
                self._apply_state(kept)
        if problem is not None:
            self.log(f"FMU state refused: it is corrupt: {problem}; the current state is kept", Fmi2Status.error)

    _PARAMETER_KINDS = (
        "real",
        "real",
        "bool",
        "bool",
        "int",
        "int",
        "bool",
        "real",
        "real",
        "real",
        "int",
        "int",
        "real",
        "bool",
    )

    def _layout_problem(self, state):
        """What is wrong with the fields of a state to restore (types, sizes, finiteness), or None."""
        kernel = self._kernel

        def number(v):  # a real number: int or float (numpy's float64 is one), not a bool
            return isinstance(v, (int, float)) and not isinstance(v, bool)

        def numbers(key, size):
            values = state.get(key)
            if not (isinstance(values, list) and len(values) == size and all(number(v) for v in values)):
                return f"{key} must be a list of {size} numbers"
            bad = next((i for i, v in enumerate(values) if not math.isfinite(v)), None)
            return None if bad is None else f"{key}[{bad}] must be finite (got {values[bad]})"

        for key, size in (("inputs", 2), ("state", kernel.STATE_SIZE), ("params", kernel.PARAM_SIZE)):
            problem = numbers(key, size)
            if problem:
                return problem
        if "output_inputs" in state and numbers("output_inputs", 2):
            return numbers("output_inputs", 2)
        angle = state.get("gear_angle", 0.0)  # a state saved before it: 0
        if not (number(angle) and math.isfinite(angle)):
            return f"gear_angle must be a finite number (got {angle!r})"
        parameters = state.get("parameters")
        kinds = {
            "real": number,
            "int": lambda v: isinstance(v, int) and not isinstance(v, bool),
            "bool": lambda v: isinstance(v, bool),
        }
        if not (
            isinstance(parameters, list)
            and len(parameters) == len(self._PARAMETER_KINDS)
            and all(kinds[k](v) for v, k in zip(parameters, self._PARAMETER_KINDS))
        ):
            return f"parameters must be a list of {len(self._PARAMETER_KINDS)} values of the FMU's parameter types"
        bad = next((i for i, v in enumerate(parameters) if isinstance(v, float) and not math.isfinite(v)), None)
        if bad is not None:
            return f"parameters[{bad}] must be finite (got {parameters[bad]})"
        coef = state.get("coef")
        if not (
            isinstance(coef, list)
            and len(coef) % 4 == 2
            and 6 <= len(coef) <= 4 * self._hmax + 2
            and all(number(v) and math.isfinite(v) for v in coef)
        ):
            return f"coef must be a list of 4 N + 2 finite numbers, N in [1, {self._hmax}]"
        flags = state.get("flags")
        if not (
            isinstance(flags, list)
            and len(flags) == 5
            and isinstance(flags[0], bool)
            and flags[1] in (-1, 0, 1)
            and not isinstance(flags[1], (bool, float))
            and isinstance(flags[2], bool)
            and number(flags[3])
            and (flags[4] is None or isinstance(flags[4], str))
        ):
            return "flags must be [initialized, clamp in {-1, 0, 1}, reversal noted, torque, refusal]"
        if state["state"][kernel.CONTACT] not in (-1.0, 0.0, 1.0):
            return f"the contact state must be -1, 0 or 1 (got {state['state'][kernel.CONTACT]})"
        if not 0.0 <= state["state"][kernel.PHASE] <= (2 * math.pi) * self._cycles:
            return (
                f"the mesh phase must be in [0, {2 * math.pi * self._cycles:g}] rad (2 pi per mesh cycle, "
                f"{self._cycles} cycle(s)) (got {state['state'][kernel.PHASE]})"
            )
        if not state["params"][kernel.MASS] > 0.0:
            return f"the integrated mass must be > 0 kg (got {state['params'][kernel.MASS]})"
        if not state["params"][kernel.MAX_STEP] >= 0.0:
            return f"the sub-step limit must be >= 0 s (got {state['params'][kernel.MAX_STEP]})"
        if flags[0] and not math.isfinite(flags[3]):
            return f"the torque of the coefficients must be finite (got {flags[3]})"
        phase = state.get("phase", STEPPING if flags[0] else INSTANTIATED)  # a state saved before phases
        if not (isinstance(phase, int) and not isinstance(phase, bool) and INSTANTIATED <= phase <= TERMINATED):
            return f"phase must be an integer in [{INSTANTIATED}, {TERMINATED}] (got {phase!r})"
        if (phase >= STEPPING) != flags[0]:
            return f"phase {phase} does not fit the initialized flag {flags[0]}"
        return None

    def _restored_problem(self):
        """What is wrong with a state just applied to this instance, or None: an initialised one
        must hold valid parameters, a contact state that fits its DTE, and the coefficients, mass,
        damping and load that the tables give at its torque, bit for bit."""
        kernel = self._kernel
        if not self._initialized:
            return None
        problems = self._check_parameters()
        if problems:
            return problems[0]
        n = int(self.harmonics)
        if len(self._coef) != 4 * n + 2:
            return f"coef has {len(self._coef)} entries; harmonics = {n} needs {4 * n + 2}"
        coef, params, clamp = self._coef.copy(), self._params.copy(), self._clamp
        flag = self._load_coefficients(self._last_torque)
        if not np.array_equal(coef, self._coef):
            return f"the stiffness coefficients differ from the table's at |T| = {abs(self._last_torque):g} N.m"
        derived = [kernel.MASS, kernel.DAMPING, kernel.LOAD, kernel.HALF_BACKLASH, kernel.DAMP_APART]
        derived += list(range(kernel.KNOT_COUNT, kernel.PARAM_SIZE))
        if not np.array_equal(params[derived], self._params[derived]) or flag != clamp:
            return "the mass, damping, load, table flag or knot placement differ from what the parameters give"
        # after the knot parameters are known to be the tables': mesh_at indexes the knots with them
        _, e, _ = kernel.mesh_at(self._coef, n, self._params, self._knots, self._state[kernel.PHASE])
        u, mode, b = self._state[kernel.DTE] - e, self._state[kernel.CONTACT], self.half_backlash
        # on an edge (within the rounding of q = u + epsilon) the state entered is kept
        if mode != kernel.contact_state(u, b) and abs(abs(u) - b) > 1e-12 * (abs(self._state[kernel.DTE]) + abs(e) + b):
            return f"contact state {mode:g} does not fit dte - epsilon = {u:g} m with half_backlash {b:g} m"
        return None

    def _apply_state(self, state):
        """Put a state (checked by _layout_problem) into this instance."""
        self.pinion_torque, self.gear_speed = state["inputs"]
        self._output_inputs = tuple(state.get("output_inputs", state["inputs"]))  # a state saved before it
        self._gear_angle = float(state.get("gear_angle", 0.0))
        (
            self.damping_ratio,
            self.half_backlash,
            self.etc_enabled,
            self.damping_when_apart,
            self.harmonics,
            self.steps_per_cycle,
            self.static_start,
            self.initial_dte,
            self.initial_dte_rate,
            self.initial_mesh_phase,
            self.mass_model,
            self.damping_reference,
            self.extra_pinion_inertia,
            self.unloaded_error_enabled,
        ) = state["parameters"]
        self._state[:] = state["state"]
        self._params[:] = state["params"]
        self._coef = np.array(state["coef"], dtype=float)
        self._initialized, self._clamp, self._warned_reverse, self._last_torque, self._refusal = state["flags"]
        self._phase = state.get("phase", STEPPING if self._initialized else INSTANTIATED)
        self._last_speed = math.nan  # the restored parameters are set again at the next step
        self._fast = (math.nan, math.nan, math.nan)
        self._harmonics = int(self.harmonics)
        self._knots = self._selected_knots()
        if self._initialized:
            self._bind_kernel()  # after _harmonics: the binding holds the restored harmonics with their coef
        self._pinion_model = int(self.mass_model) == 1
        self._fn_step = self._fn_limited_step()
