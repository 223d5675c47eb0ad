"""PythonFMU co-simulation slave of a spur-gear mesh with backlash (Zheng et al. 2022, Eqs. 3.4-3.7).

This file is a template: ``gear_fmu.export.build`` copies it into each FMU under a module and class name
derived from the pair, next to a copy of the kernel and the pair's coefficient tables. Only numpy
(and, if present, numba) is needed at run time. The slave's jobs have files of their own, copied
with it under the FMU's names (``gear_fmu.export.python_export.RUNTIME_MODULES``): this one holds the instance, its parameters and
the stepping; ``slave_variables`` the variables, ``slave_state`` the FMU states, ``kernel_loader``
the kernel's loading and ``fmi_support`` what every entry point relies on.

Port semantics (SI units):

* inputs ``pinion_torque`` T [N.m] (drives the pinion; negative loads the back flank) and
  ``gear_speed`` omega_g [rad/s] (the gear shaft, positive in the driven direction). The mesh phase
  advances as x' = z_g omega_g, so fm = z_g omega_g / (2 pi) and a changing speed never makes the
  phase jump.
* outputs: ``dte`` q = R_bp theta_p - R_bg theta_g [m], ``dte_rate`` [m/s], ``mesh_force``
  K_m N(q - epsilon) + c (q' - epsilon') [N] with epsilon(x) the unloaded transmission error of
  the mesh phase (``unloaded_transmission_error``, from the tables; kernel.py), the quasi-static DTE
  ``static_transmission_error`` [m], ``gear_torque`` R_bg times the mesh force [N.m] (the torque the mesh puts on
  the gear shaft), ``pinion_speed`` (R_bg omega_g + q') / R_bp [rad/s], ``mesh_stiffness`` K_m(t)
  [N/m], ``contact_state`` (1 drive flank, 0 apart, -1 back flank) and ``mesh_frequency`` [Hz];
  the energy audit's ``mesh_dissipated_energy``, ``mesh_potential_energy``, ``input_work``,
  ``output_work``, ``pinion_kinetic_energy`` [J] and ``mesh_damping`` c [N.s/m].

Mass models (parameter ``mass_model``; written without epsilon, where N(q) reads N(q - epsilon) and
c q' reads c (q' - epsilon')):

* 0, ``paper``: m q'' + c q' + K_m(x) N(q) = T / R_bp with m = m_e = J_p J_g / (J_g R_bp^2 + J_p R_bg^2)
  (J_p including ``extra_pinion_inertia``); the gear speed only sets the mesh phase. Right for the
  paper's sweeps at a steady mean speed.
* 1, ``pinion``: the FMU holds the pinion. J_p w_p' = T - R_bp F with q' = R_bp w_p - R_bg w_g, so
  with the gear speed held over each communication step (zero-order hold, as the master delivers
  it) (J_p / R_bp^2) q'' + c q' + K_m N(q) = T / R_bp inside a step, and at the start of a step with
  a new gear speed q' jumps by -R_bg (w_g,new - w_g,old) while w_p stays continuous. The gear
  inertia belongs to the connected model, which receives ``gear_torque``.

``damping_reference`` picks the mass of c = 2 zeta sqrt(m K0): 0 the pair's m_e (bodies only, so the
same mesh has the same c in either mass model), 1 the mass the FMU integrates.
"""

from __future__ import annotations

import functools
import json
import math
import os
import uuid
from typing import Any

import numpy as np
from pythonfmu import Fmi2Slave
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status

from gear_fmu.runtime.exit_guard import hold_library_until_exit  # @exit-guard-import
from gear_fmu.runtime.fmi_support import (  # @runtime-import
    INITIALIZATION,
    INSTANTIATED,
    STEPPING,
    TERMINATED,
    drop_repeated_path,
    never_raises,
    nothing,
)
from gear_fmu.runtime.kernel_loader import select_kernel  # @runtime-import
from gear_fmu.runtime.slave_state import FmuStateMixin  # @runtime-import
from gear_fmu.runtime.slave_stepping import SteppingMixin  # @runtime-import
from gear_fmu.runtime.slave_variables import VariablesMixin  # @runtime-import

TABLES_FILE = "tables.json"  # @tables-file


_HERE = os.path.dirname(os.path.abspath(__file__))
KERNEL_FILE = "kernel.py"  # @kernel-file
# The compiled kernel libraries beside the kernel, {platform tuple: path relative to the resources},
# as a file there: an FMU's (gear_fmu.export.python_export), or the one an in-process slave's tables
# come with (gear_fmu.analysis.steppers.DirectStepper). Without it, kernel.py.
LIBRARIES_FILE = "kernel_libraries.json"
# The kernel in use, loaded by each instance from its own resources (``use_kernel``). Not at import:
# PythonFMU 0.7 may run this module again for a later instance with a stale __file__ (the folder
# of an FMU unpacked and deleted before), and a file read failing during the import kills the host.
kernel: Any = None


def _listed_libraries(path):
    """The map of LIBRARIES_FILE at ``path``, or {} where there is none or it does not read as one
    (the instance then runs kernel.py: the same results, without the compiled library)."""
    try:
        with open(path, encoding="utf-8") as fh:
            listed = json.load(fh)
    except (OSError, ValueError):
        return {}
    ok = isinstance(listed, dict) and all(isinstance(k, str) and isinstance(v, str) for k, v in listed.items())
    return listed if ok else {}


def use_kernel(resources):
    """Load the kernel for an instance whose resources are at ``resources`` (the FMU's, or the
    package's folder when they hold no kernel) and make it this module's ``kernel``: the compiled
    library built for this platform when the FMU has one, else kernel.py."""
    global kernel
    folder = resources if resources and os.path.isfile(os.path.join(resources, KERNEL_FILE)) else _HERE
    kernel = select_kernel(folder, KERNEL_FILE, _listed_libraries(os.path.join(folder, LIBRARIES_FILE)))
    return kernel


def _load_knots(path, shape):
    """A hunting FMU's knots, {"etc": flat, "no_etc": flat}, from its .npy resource; ValueError
    names what is wrong with a missing, corrupt or mismatched file."""
    rows, count = shape
    try:
        knots = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as exc:
        raise ValueError(f"the hunting tables {os.path.basename(path)} do not load: {exc}") from None
    expected = (2, rows, count, 5)
    if knots.shape != expected or knots.dtype != np.float64 or not np.all(np.isfinite(knots)):
        raise ValueError(
            f"the hunting tables {os.path.basename(path)} are corrupt: {knots.shape} {knots.dtype} values, "
            f"expected {expected} finite float64 (rebuild the FMU)"
        )
    return {"etc": np.ascontiguousarray(knots[0]).ravel(), "no_etc": np.ascontiguousarray(knots[1]).ravel()}


class GearMeshSlave(VariablesMixin, FmuStateMixin, SteppingMixin, Fmi2Slave):
    """Spur-gear mesh: backlash gear equation with the pair's precomputed mesh-stiffness harmonics."""

    author = "gear-fmu"
    license = "MIT"
    version = "0.1.0"
    description = "Spur-gear mesh with load-dependent extended tooth contact (Zheng et al. 2022), backlash, damping"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        drop_repeated_path(self.resources)
        self._kernel = use_kernel(self.resources)
        with open(os.path.join(self.resources, TABLES_FILE), encoding="utf-8") as fh:
            data = json.load(fh)
        self._data = data
        self.guid = uuid.UUID(data["guid"])
        self.modelName = data["model_name"]
        self.description = f"{self.description}; pair {data['pair']}"
        self.default_experiment = DefaultExperiment(start_time=0.0, stop_time=0.1, step_size=1e-4)
        self._base_p = float(data["base_radius_pinion"])
        self._base_g = float(data["base_radius_gear"])
        self._teeth_g = int(data["teeth_gear"])
        self._mass = float(data["equivalent_mass"])
        self._pinion_inertia = float(data["pinion_inertia"])
        self._gear_inertia = float(data["gear_inertia"])
        self._grid = np.asarray(data["torque"], dtype=float)
        self._tables = {}
        for key in ("etc", "no_etc"):
            t = data[key]
            # one row per torque: K0, K_n cos, K_n sin, then epsilon's e_0, e_n, f_n (kernel.py's layout)
            self._tables[key] = np.column_stack(
                [
                    t["mean"],
                    np.asarray(t["cos"]),
                    np.asarray(t["sin"]),
                    t["ute_mean"],
                    np.asarray(t["ute_cos"]),
                    np.asarray(t["ute_sin"]),
                ]
            )
        self._hmax = int(data["harmonics"])
        # A hunting-period FMU (per-tooth deviations): K_m and epsilon tabulated over L mesh cycles.
        self._cycles, self._knots_per_cycle, self._knot_tables, self._knot_problem = 1, 0, None, None
        hunting = data.get("hunting")
        if hunting is not None:
            self._cycles, self._knots_per_cycle = int(hunting["cycles"]), int(hunting["knots_per_cycle"])
            try:
                self._knot_tables = _load_knots(
                    os.path.join(self.resources, hunting["file"]),
                    (len(self._grid), self._cycles * self._knots_per_cycle),
                )
            except ValueError as exc:  # the instance refuses to initialise, naming the file (_check_parameters)
                self._knot_problem = str(exc)
        self._knots = kernel.NO_KNOTS  # the selected ETC table of a hunting FMU, set with the coefficients

        # Parameters (fixed), inputs, and their defaults.
        self.damping_ratio = float(data["damping_ratio"])
        self.half_backlash = float(data["half_backlash"])
        self.etc_enabled = True
        self.unloaded_error_enabled = True
        self.damping_when_apart = True
        self.harmonics = self._hmax if self._knot_tables else min(4, self._hmax)
        self.steps_per_cycle = 64
        self.static_start = True
        self.initial_dte = 0.0
        self.initial_dte_rate = 0.0
        self.initial_mesh_phase = 0.0
        self.mass_model = 0
        self.damping_reference = 0
        self.extra_pinion_inertia = 0.0
        self.pinion_torque = float(data["nominal_torque"])
        self.gear_speed = 100.0
        self.equivalent_mass = self._mass
        self.torque_table_min = float(self._grid[0])
        self.torque_table_max = float(self._grid[-1])
        self.pinion_inertia = self._pinion_inertia
        self.gear_inertia = self._gear_inertia

        self._state = kernel.new_state()
        self._params = kernel.new_params()
        self._initialized = False  # phase >= STEPPING, kept apart: the per-step paths test it
        self._phase = INSTANTIATED
        self._pinion_model = False
        self._refusal = None  # why the instance refuses to step (invalid parameters), or None
        self._clamp = 0
        self._warned_reverse = False
        self._last_torque = math.nan
        self._last_speed = math.nan  # the gear speed the step parameters were set for
        self._fast = (math.nan, math.nan, math.nan)  # (step size, torque, speed) of the last accepted step
        self._output_inputs = (0.0, 0.0)  # (torque, speed) the outputs were computed with, once stepping
        self._step = None  # advance(duration) on this instance's arrays, bound at initialization
        self._gear_angle = 0.0  # theta_g [rad] since t = 0: the accepted steps' h w_g (gm_step.c's gear_angle)
        self._coef_buffer = np.zeros(4 * self._hmax + 2)
        self._coef = np.zeros(2 * self.harmonics + 1)
        self._initialize_state()

        self._register_variables(self._output_getters())
        try:
            hold_library_until_exit(self.resources, self.modelName)
        except OSError as exc:  # the FMU still runs; only the exit-time safeguard is missing
            self.log(f"could not hold the FMU library for a safe exit ({exc})", Fmi2Status.warning)

    def _output_getters(self):
        """The getter of each output, by name: a bound method or a partial on the state array, which
        the per-step reads call as they are (gear_fmu.runtime.slave_variables registers them)."""
        item = self._state.item
        return {
            "pinion_speed": self._pinion_speed,
            "gear_torque": lambda: self._base_g * self._state[kernel.FORCE],
            "dte": functools.partial(item, kernel.DTE),
            "dte_rate": functools.partial(item, kernel.DTE_RATE),
            "mesh_force": functools.partial(item, kernel.FORCE),
            "mesh_stiffness": functools.partial(item, kernel.STIFFNESS),
            "contact_state": lambda item=item, i=kernel.CONTACT: int(item(i)),
            "mesh_frequency": lambda: self._teeth_g * self.gear_speed / (2 * math.pi),
            "mesh_dissipated_energy": functools.partial(item, kernel.DISSIPATED),
            "mesh_potential_energy": functools.partial(item, kernel.POTENTIAL),
            "input_work": functools.partial(item, kernel.INPUT_WORK),
            "output_work": functools.partial(item, kernel.OUTPUT_WORK),
            "pinion_kinetic_energy": self._pinion_kinetic_energy,
            "mesh_damping": lambda: self._params[kernel.DAMPING],
            "unloaded_transmission_error": functools.partial(item, kernel.UTE),
            "static_transmission_error": functools.partial(item, kernel.STE),
            "mesh_phase": functools.partial(item, kernel.PHASE),
            "gear_angle": lambda: self._gear_angle,
        }

    # ---------------------------------------------------------------- helpers
    def _error(self, message, status=Fmi2Status.error):
        self.log(message, status)
        return False

    def _check_parameters(self):
        problems = []
        layout = getattr(kernel, "table_harmonics", self._hmax), getattr(kernel, "torque_points", len(self._grid))
        if layout != (self._hmax, len(self._grid)):
            problems.append("the FMU's compiled kernel library does not match its tables (a corrupt FMU); rebuild it")
        if self._knot_problem:
            problems.append(self._knot_problem)
        loose = int((self._data.get("hunting") or {}).get("loose_without_etc", 0))
        if loose and not self.etc_enabled:
            problems.append(
                f"etc_enabled = false is not available in this FMU: without extended contact no tooth pair carries "
                f"the load at {loose} of the hunting period's positions (a spall in single contact); keep it true"
            )
        if not (math.isfinite(self.damping_ratio) and 0.0 <= self.damping_ratio < 1.0):
            problems.append(f"damping_ratio must be in [0, 1) (got {self.damping_ratio})")
        if not (math.isfinite(self.half_backlash) and 0.0 <= self.half_backlash <= 0.1 * self._data["module"]):
            problems.append(
                f"half_backlash must be in [0, {0.1 * self._data['module']:g}] m (got {self.half_backlash})"
            )
        if self._knot_tables and int(self.harmonics) != self._hmax:
            problems.append(
                f"harmonics must be {self._hmax} in a hunting-period FMU (its tables hold mesh orders up to "
                f"{self._hmax}, fixed at build time) (got {self.harmonics})"
            )
        elif not (1 <= int(self.harmonics) <= self._hmax):
            problems.append(f"harmonics must be in [1, {self._hmax}] (got {self.harmonics})")
        if not (8 <= int(self.steps_per_cycle) <= 4096):
            problems.append(f"steps_per_cycle must be in [8, 4096] (got {self.steps_per_cycle})")
        if int(self.mass_model) not in (0, 1):
            problems.append(f"mass_model must be 0 (paper) or 1 (pinion) (got {self.mass_model})")
        if int(self.damping_reference) not in (0, 1):
            problems.append(f"damping_reference must be 0 (pair) or 1 (integrated mass) (got {self.damping_reference})")
        if not (math.isfinite(self.extra_pinion_inertia) and 0.0 <= self.extra_pinion_inertia <= 1000.0):
            problems.append(f"extra_pinion_inertia must be in [0, 1000] kg.m2 (got {self.extra_pinion_inertia})")
        for name in ("initial_dte", "initial_dte_rate", "initial_mesh_phase", "pinion_torque", "gear_speed"):
            value = getattr(self, name)
            if not math.isfinite(value):
                problems.append(f"{name} must be finite (got {value})")
        return problems

    def _load_coefficients(self, torque):
        """Interpolate K0, a_n, b_n at |T|; update damping and load. Returns the clamp flag."""
        table = self._tables["etc" if self.etc_enabled else "no_etc"]
        if hasattr(kernel, "interpolate_compiled"):  # the C library holds these same tables
            flag = kernel.interpolate_compiled(self.etc_enabled, abs(torque), self._coef_buffer)
        else:
            flag = kernel.interpolate(self._grid, table, abs(torque), self._coef_buffer)
        n, hmax = int(self.harmonics), self._hmax
        coef, buffer = self._coef, self._coef_buffer
        if not self.unloaded_error_enabled:  # the paper's Eq. 3.7: epsilon = 0
            buffer[2 * hmax + 1 :] = 0.0
        for block in (0, 1):  # K_m, then epsilon: mean, n cosines, n sines of the table's hmax each
            src, dst = block * (2 * hmax + 1), block * (2 * n + 1)
            coef[dst] = buffer[src]
            coef[dst + 1 : dst + n + 1] = buffer[src + 1 : src + n + 1]
            coef[dst + n + 1 : dst + 2 * n + 1] = buffer[src + hmax + 1 : src + hmax + 1 + n]
        p = self._params
        mass = self._integrated_mass()
        reference = mass if int(self.damping_reference) == 1 else self._mass
        p[kernel.MASS] = mass
        p[kernel.DAMPING] = 2.0 * self.damping_ratio * math.sqrt(reference * max(coef[0], 0.0))
        p[kernel.LOAD] = torque / self._base_p
        p[kernel.HALF_BACKLASH] = self.half_backlash
        p[kernel.DAMP_APART] = 1.0 if self.damping_when_apart else 0.0
        if self._knot_tables:  # the hunting table of this ETC setting, blended in |T| as coef is
            count = self._cycles * self._knots_per_cycle
            row, weight = kernel.bracket(self._grid, abs(torque))
            p[kernel.KNOT_COUNT] = float(count)
            p[kernel.KNOT_RATE] = self._knots_per_cycle / (2 * math.pi)
            p[kernel.PERIOD] = (2 * math.pi) * self._cycles
            p[kernel.KNOT_ROW] = float(row)
            p[kernel.KNOT_WEIGHT] = weight
            p[kernel.KNOT_EPSILON] = 1.0 if self.unloaded_error_enabled else 0.0
            self._knots = self._selected_knots()
        else:  # the Fourier path: every knot entry has its one value
            p[kernel.KNOT_COUNT : kernel.PARAM_SIZE] = 0.0
            p[kernel.PERIOD] = 2 * math.pi
        self._last_torque = torque
        return flag

    def _selected_knots(self):
        """The hunting table of the ETC setting (flat), or kernel.NO_KNOTS for a one-cycle FMU."""
        if not self._knot_tables:
            return kernel.NO_KNOTS
        return self._knot_tables["etc" if self.etc_enabled else "no_etc"]

    def _refresh_calculated(self):
        """Before initialization, outputs are calculated from the current parameters and inputs (as
        the native runtime does): a master may read them while it sets start values."""
        problems = self._check_parameters()
        if problems:
            self.log("outputs cannot be calculated: invalid parameter: " + "; ".join(problems), Fmi2Status.error)
            return
        self._initialize_state()

    def _integrated_mass(self):
        """The mass the kernel integrates [kg]: m_e (paper) or J_p / R_bp^2 (pinion), J_p with the extra inertia."""
        jp = self._pinion_inertia + self.extra_pinion_inertia
        rp, rg = self._base_p, self._base_g
        if int(self.mass_model) == 1:
            return jp / (rp * rp)
        if self.extra_pinion_inertia == 0.0:
            return self._mass  # the table's m_e, bit for bit
        jg = self._gear_inertia
        return jp * jg / (jg * rp * rp + jp * rg * rg)

    def _pinion_speed(self):
        """w_p = (R_bg w_g + q') / R_bp [rad/s]; the pinion model uses the gear speed its state was integrated with."""
        speed = self._state[kernel.GEAR_SPEED] if int(self.mass_model) == 1 else self.gear_speed
        return (self._base_g * speed + self._state[kernel.DTE_RATE]) / self._base_p

    def _pinion_kinetic_energy(self):
        """J_p w_p^2 / 2 [J], J_p with the extra inertia (w * w, as the native runtime computes it)."""
        w = float(self._pinion_speed())  # a Python float: an overflow gives inf without a numpy warning
        return 0.5 * (self._pinion_inertia + self.extra_pinion_inertia) * w * w

    def _update_outputs(self):
        kernel.outputs(self._state, self._coef, int(self.harmonics), self._params, self._knots)

    def _initialize_state(self):
        self._last_speed = math.nan
        n = int(self.harmonics)
        self._coef = np.zeros(4 * n + 2)
        self._clamp = self._load_coefficients(self.pinion_torque)
        s = self._state
        s[:] = 0.0
        s[kernel.PHASE] = self.initial_mesh_phase % self._params[kernel.PERIOD]
        rate = self._teeth_g * self.gear_speed
        self._params[kernel.PHASE_RATE] = rate
        b = self.half_backlash
        k, e, de = kernel.mesh_at(self._coef, n, self._params, self._knots, s[kernel.PHASE])
        if self.static_start:  # the quasi-static state: u = s b + W / K_m, u' = 0
            load = self._params[kernel.LOAD]
            s[kernel.DTE] = e + (math.copysign(b, load) + load / k) if load != 0.0 else e
            s[kernel.DTE_RATE] = rate * de
        else:
            s[kernel.DTE], s[kernel.DTE_RATE] = self.initial_dte, self.initial_dte_rate
        s[kernel.CONTACT] = float(kernel.contact_state(s[kernel.DTE] - e, b))
        s[kernel.GEAR_SPEED] = self.gear_speed
        self._update_outputs()

    # ---------------------------------------------------------------- FMI calls
    # The life cycle is checked as the native runtime checks it (gm_state.c), with its messages. A
    # refused call logs an error and changes nothing; gear-fmu's launcher returns fmi2Error for it
    # (PythonFMU alone returns OK with the log).
    @never_raises(nothing)
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        if self._phase != INSTANTIATED:
            self.log("fmi2SetupExperiment is only allowed after fmi2Instantiate or fmi2Reset", Fmi2Status.error)
        elif not math.isfinite(start_time):
            self.log(f"the start time must be finite (got {start_time})", Fmi2Status.error)
        else:
            self._start_time = float(start_time)

    @never_raises(nothing)
    def enter_initialization_mode(self):
        if self._phase != INSTANTIATED:
            self.log(
                "enterInitializationMode is only allowed once, right after instantiation or reset", Fmi2Status.error
            )
        else:
            self._phase = INITIALIZATION

    @never_raises(nothing)
    def terminate(self):
        if self._phase != STEPPING:
            self.log("terminate is only allowed after exitInitializationMode", Fmi2Status.error)
        else:
            self._phase = TERMINATED
            self._fast = (math.nan, math.nan, math.nan)  # no step after terminate takes the per-step path

    @never_raises(nothing)
    def exit_initialization_mode(self):
        if self._phase != INITIALIZATION:
            self.log("exitInitializationMode is only allowed in initialization mode", Fmi2Status.error)
            return
        problems = self._check_parameters()
        if problems:
            # Raising here would give fmi2Fatal, after which PythonFMU releases its objects twice and
            # the host dies later. The call is refused with an error log instead, and the instance
            # stays in initialization mode: set valid values and exit again, or free it.
            self._refusal = "invalid parameter: " + "; ".join(problems)
            self.log(f"{self._refusal}; the instance stays in initialization mode", Fmi2Status.error)
            return
        self._refusal = None
        self._initialize_state()
        if not np.all(np.isfinite(self._state)):
            # as the native runtime's Error: the inputs drive the start state past the range of a double
            self._refusal = (
                f"the start state is not finite at pinion_torque = {self.pinion_torque:g} N.m and gear_speed = "
                f"{self.gear_speed:g} rad/s (the inputs are beyond what the mesh can represent)"
            )
            self.log(f"{self._refusal}; the instance stays in initialization mode", Fmi2Status.error)
            return
        self._state[kernel.TIME] = getattr(self, "_start_time", 0.0)
        self._gear_angle = 0.0
        self._harmonics = int(self.harmonics)
        self._bind_kernel()
        self.steps_per_cycle = int(self.steps_per_cycle)
        self._pinion_model = int(self.mass_model) == 1
        self._fn_step = self._fn_limited_step()
        self._initialized = True
        self._phase = STEPPING
        self._output_inputs = (self.pinion_torque, self.gear_speed)
        if self._clamp > 0:
            self._note_clamp(self.pinion_torque)
