"""PythonFMU co-simulation slave of a spur-gear mesh with backlash (Zheng et al. 2022, Eqs. 3.4-3.7).

This file is a template: ``gear_fmu.export.build`` copies it into each FMU under a module and class name
derived from the pair, next to a copy of the kernel and the pair's coefficient tables. Only numpy
(and, if present, numba) is needed at run time.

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

import ctypes
import functools
import hashlib
import importlib.util
import json
import math
import os
import platform
import sys
import tempfile
import uuid
from typing import Any

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status

# The unit definitions (base-unit exponents): the build writes gear_fmu.export.variables.UNITS in here as a
# literal, so the FMU needs no gear_fmu package and both runtimes declare the same units.
from gear_fmu.export.variables import UNITS  # @units-import
from gear_fmu.runtime.exit_guard import hold_library_until_exit  # @exit-guard-import

# The declared ranges {name: (min, max)} of gear_fmu.export.variables.variables(tables), which the build writes
# in here as a literal, so that both runtimes' model descriptions state the same min and max.
RANGES: dict = {}  # @ranges
# The descriptions {name: text} of the same variables (the build writes them in here too): a
# hunting-period FMU describes harmonics and initial_mesh_phase for its own tables.
DESCRIPTIONS: dict = {}  # @descriptions

# The knowns each output depends on, gear_fmu.export.variables.DEPENDENCIES (the build writes it in here):
# the native FMU's ModelStructure, of which this co-simulation FMU declares the inputs.
DEPENDENCIES: dict = {}  # @dependencies

TABLES_FILE = "tables.json"  # @tables-file


def _kernel_cache_roots():
    """Folders to keep the compiled kernel in, in order: $GEAR_FMU_KERNEL_CACHE, then
    $GEAR_FMU_CACHE/kernels (or ~/.cache/gear-fmu/kernels), then the temporary folder."""
    explicit = os.environ.get("GEAR_FMU_KERNEL_CACHE")
    if explicit:
        yield explicit
    base = os.environ.get("GEAR_FMU_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "gear-fmu")
    yield os.path.join(base, "kernels")
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    yield os.path.join(tempfile.gettempdir(), f"gear-fmu-kernels-{uid}")


def _import_kernel(path, name, cache, interpreted=False):
    """Import the kernel source at ``path`` as module ``name`` (once per process), numba-cached if
    ``cache``, or as plain Python without importing numba if ``interpreted``."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    module.__dict__["_CACHE"] = cache
    module.__dict__["_INTERPRETED"] = interpreted
    spec.loader.exec_module(module)
    sys.modules[name] = module
    return module


def load_kernel(path):
    """The integrator kernel, with its numba machine code cached on disk across processes.

    numba keys its cache on the source file's path and time stamp, and an FMU is unpacked to a new
    folder by most hosts; so the source is copied once to a folder named by its SHA-256 (see
    ``_kernel_cache_roots``) and imported from there with ``cache=True``. The first process
    compiles (about 1 s) and writes the cache; every later one loads it. Where no folder is
    writable, or numba is missing, the kernel is imported in place without a disk cache (compiled
    in each process, or interpreted): slower to start, the same results.
    """
    source, digest = _kernel_source(path)
    name = f"gear_fmu_kernel_{digest}"
    if name in sys.modules:  # loaded already in this process
        return sys.modules[name]
    if importlib.util.find_spec("numba") is None:
        return _import_kernel(path, name, False)
    for root in _kernel_cache_roots():
        folder = os.path.join(root, digest)
        target = os.path.join(folder, f"{name}.py")
        try:
            os.makedirs(os.path.join(folder, "__pycache__"), exist_ok=True)
            if not os.path.isfile(target):
                part = f"{target}.{os.getpid()}.part"
                with open(part, "wb") as fh:
                    fh.write(source)
                os.replace(part, target)
            probe = os.path.join(folder, "__pycache__", f".probe-{os.getpid()}")
            with open(probe, "wb"):
                pass
            os.remove(probe)
        except OSError:
            continue  # not writable: the next folder
        return _import_kernel(target, name, True)
    return _import_kernel(path, name, False)


class _Binding(ctypes.Structure):
    """kernel_abi.c's gk_binding: one instance's arrays for gk_bound_advance."""

    _fields_ = [
        ("state", ctypes.c_void_p),
        ("coef", ctypes.c_void_p),
        ("p", ctypes.c_void_p),
        ("harmonics", ctypes.c_longlong),
        ("knots", ctypes.c_void_p),
    ]


class CompiledKernel:
    """kernel.py's entry points from the C library built into the FMU (gear_fmu/native/kernel_abi.c).

    The same algorithm, operation for operation (tests/test_kernel_library.py compares them bit for bit);
    calling it needs ctypes only, so a process starts without importing numba or compiling.
    ``interpolate_compiled`` reads the tables compiled into the library (the FMU's own tables).
    """

    def __init__(self, library, twin):
        self.library = library
        for name, value in vars(twin).items():  # the layout constants and the plain helpers
            if name.isupper() or name in ("new_state", "new_params", "contact_state", "bracket"):
                setattr(self, name, value)
        self.__name__ = f"{twin.__name__} (compiled library)"
        vp, i, d = ctypes.c_void_p, ctypes.c_int, ctypes.c_double
        self._advance = self._function("gk_advance", i, [vp, vp, i, vp, vp, d])
        self._bound_advance = self._function("gk_bound_advance", i, [vp, d])
        self._outputs = self._function("gk_outputs", None, [vp, vp, i, vp, vp])
        self._stiffness = self._function("gk_stiffness", d, [vp, i, d])
        self._unloaded_error = self._function("gk_unloaded_error", None, [vp, i, d, vp, vp])
        self._mesh_at = self._function("gk_mesh_at", None, [vp, i, vp, vp, d, vp])
        self._pair = (ctypes.c_double * 3)()
        self._interpolate = self._function("gk_interpolate", i, [i, d, vp])
        self._sweep = self._function("gk_sweep_point", i, [vp, vp, i, vp, vp, d, i, i, i, vp, vp])
        sizes = (ctypes.c_int * 4)()
        self._function("gk_layout", i, [vp])(ctypes.addressof(sizes))
        self.state_size, self.param_size, self.table_harmonics, self.torque_points = list(sizes)
        if (self.state_size, self.param_size) != (twin.STATE_SIZE, twin.PARAM_SIZE):
            raise OSError("the compiled kernel has another state layout than kernel.py")

    def _function(self, name, result, arguments):
        fn = getattr(self.library, name)
        fn.restype, fn.argtypes = result, arguments
        return fn

    def advance(self, state, coef, harmonics, p, knots, duration):
        return self._advance(state.ctypes.data, coef.ctypes.data, harmonics, p.ctypes.data, knots.ctypes.data, duration)

    def bind(self, state, coef, harmonics, p, knots):
        """advance(duration) on these arrays, their addresses taken once into a gk_binding (valid
        while the arrays live; the returned callable holds the binding and the arrays)."""
        binding = _Binding(state.ctypes.data, coef.ctypes.data, p.ctypes.data, harmonics, knots.ctypes.data)
        step = functools.partial(self._bound_advance, ctypes.addressof(binding))
        step.keep = (binding, state, coef, p, knots)
        return step

    def outputs(self, state, coef, harmonics, p, knots):
        self._outputs(state.ctypes.data, coef.ctypes.data, harmonics, p.ctypes.data, knots.ctypes.data)

    def mesh_at(self, coef, harmonics, p, knots, x):
        out = self._pair
        self._mesh_at(coef.ctypes.data, harmonics, p.ctypes.data, knots.ctypes.data, x, ctypes.addressof(out))
        return out[0], out[1], out[2]

    def stiffness(self, coef, harmonics, x):
        return self._stiffness(coef.ctypes.data, harmonics, x)

    def unloaded_error(self, coef, harmonics, x):
        pair = self._pair
        self._unloaded_error(coef.ctypes.data, harmonics, x, ctypes.addressof(pair), ctypes.addressof(pair) + 8)
        return pair[0], pair[1]

    def interpolate_compiled(self, etc, value, out):
        return self._interpolate(1 if etc else 0, value, out.ctypes.data)

    def sweep_point(
        self, state, coef, harmonics, p, knots, period, transient_cycles, samples_per_cycle, q_out, contact_out
    ):
        return self._sweep(
            state.ctypes.data,
            coef.ctypes.data,
            harmonics,
            p.ctypes.data,
            knots.ctypes.data,
            period,
            transient_cycles,
            samples_per_cycle,
            len(q_out),
            q_out.ctypes.data,
            contact_out.ctypes.data,
        )


def load_compiled_kernel(library_path, kernel_path):
    """The C kernel library next to the slave as a kernel, or None when it does not load here
    (another platform, or no library built): the caller then uses kernel.py."""
    if not library_path or not os.path.isfile(library_path):
        return None
    try:
        twin = _import_kernel(
            kernel_path, f"gear_fmu_kernel_{_kernel_source(kernel_path)[1]}_interpreted", False, interpreted=True
        )
        return CompiledKernel(ctypes.CDLL(library_path), twin)
    except (OSError, AttributeError):
        return None


def _kernel_source(path):
    """The kernel source at ``path`` and the first 16 hex digits of its SHA-256 (its cache and module name)."""
    with open(path, "rb") as fh:
        source = fh.read()
    return source, hashlib.sha256(source).hexdigest()[:16]


_HERE = os.path.dirname(os.path.abspath(__file__))
KERNEL_FILE = "kernel.py"  # @kernel-file
# platform tuple -> the compiled kernel library for it, relative to the resources (set by the exporter)
KERNEL_LIBRARIES: dict = {}  # @kernel-libraries
# The kernel in use, loaded by each instance from its own resources (``use_kernel``). Not at import:
# PythonFMU 0.7 may run this module again for a later instance with a stale __file__ (the folder
# of an FMU unpacked and deleted before), and a file read failing during the import kills the host.
kernel: Any = None


def platform_tuple():
    """This process's FMI 3.0 platform tuple (x86_64-linux, x86_64-windows, aarch64-darwin, ...)."""
    machine = platform.machine().lower()
    arch = {"amd64": "x86_64", "arm64": "aarch64"}.get(machine, machine)
    system = {"win32": "windows", "darwin": "darwin"}.get(
        sys.platform, "linux" if sys.platform.startswith("linux") else sys.platform
    )
    return f"{arch}-{system}"


def use_kernel(resources):
    """Load the kernel for an instance whose resources are at ``resources`` (the FMU's, or the
    package's folder when they hold no kernel) and make it this module's ``kernel``: the compiled
    library built for this platform when the FMU has one, else kernel.py."""
    global kernel
    folder = resources if resources and os.path.isfile(os.path.join(resources, KERNEL_FILE)) else _HERE
    source = os.path.join(folder, KERNEL_FILE)
    library = KERNEL_LIBRARIES.get(platform_tuple(), "")
    kernel = load_compiled_kernel(library and os.path.join(folder, *library.split("/")), source) or load_kernel(source)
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


MAX_SUBSTEPS_PER_CALL = 2_000_000


def never_raises(fallback):
    """Decorate an FMI entry point: an exception is logged as an error and ``fallback(self, *args)`` returned.

    PythonFMU turns any exception into fmi2Fatal and then releases its Python objects twice, which
    kills the host later; so no entry point of this slave lets one through.
    """

    def decorate(method):
        def failed(self, exc, args):
            self.log(f"{method.__name__} failed: {type(exc).__name__}: {exc}", Fmi2Status.error)
            return fallback(self, *args)

        # Wrappers of the exact arity for the per-step calls (no argument tuple to build each time).
        if method.__code__.co_argcount == 2:

            def guarded(self, a):
                try:
                    return method(self, a)
                except Exception as exc:  # noqa: BLE001 - the host process must survive any bug here
                    return failed(self, exc, (a,))
        elif method.__code__.co_argcount == 3:

            def guarded(self, a, b):  # type: ignore[misc]  # one arity per wrapped method
                try:
                    return method(self, a, b)
                except Exception as exc:  # noqa: BLE001
                    return failed(self, exc, (a, b))
        else:

            def guarded(self, *args):  # type: ignore[misc]
                try:
                    return method(self, *args)
                except Exception as exc:  # noqa: BLE001
                    return failed(self, exc, args)

        return functools.wraps(method)(guarded)

    return decorate


def _zeros(self, vrs):
    return [0] * len(vrs)


def _nothing(self, *args):
    return None


def _refused(self, *args):
    return False


def _drop_repeated_path(folder):
    """Keep one ``folder`` entry on ``sys.path``: PythonFMU 0.7.0 inserts the resources folder at
    every instantiation, so sys.path grew by one entry per instance."""
    if folder and sys.path.count(folder) > 1:
        first = sys.path.index(folder)
        sys.path[first + 1 :] = [p for p in sys.path[first + 1 :] if p != folder]


class StepRefused(Exception):
    """A communication step is refused; the message says why, ``status`` how (as the native runtime:
    Error for what no smaller step can take, Discard for a step the master may retry smaller)."""

    def __init__(self, message, status=Fmi2Status.error):
        super().__init__(message)
        self.status = status


# The life cycle of an instance, as the native runtime's gm_phase (gm_model.h).
INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED = 0, 1, 2, 3


class UnitReal(Real):
    """A Real variable that also declares its unit (PythonFMU 0.7 has no unit attribute)."""

    def __init__(self, name, unit=None, **kwargs):
        super().__init__(name, **kwargs)
        self.unit = unit

    def to_xml(self):
        node = super().to_xml()
        if self.unit:
            node.find("Real").set("unit", self.unit)
        return node


class GearMeshSlave(Fmi2Slave):
    """Spur-gear mesh: backlash gear equation with the pair's precomputed mesh-stiffness harmonics."""

    author = "gear-fmu"
    license = "MIT"
    version = "0.1.0"
    description = "Spur-gear mesh with load-dependent extended tooth contact (Zheng et al. 2022), backlash, damping"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        _drop_repeated_path(self.resources)
        use_kernel(self.resources)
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
        self._coef_buffer = np.zeros(4 * self._hmax + 2)
        self._coef = np.zeros(2 * self.harmonics + 1)
        self._initialize_state()

        P, I, O = Fmi2Causality.parameter, Fmi2Causality.input, Fmi2Causality.output
        fixed, cont, const, disc = (
            Fmi2Variability.fixed,
            Fmi2Variability.continuous,
            Fmi2Variability.constant,
            Fmi2Variability.discrete,
        )
        exact = Fmi2Initial.exact
        reg = self.register_variable
        reg(
            UnitReal(
                "pinion_torque",
                unit="N.m",
                causality=I,
                variability=cont,
                description="Torque applied to the pinion shaft, driving (negative: back flank loaded)",
            )
        )
        reg(
            UnitReal(
                "gear_speed",
                unit="rad/s",
                causality=I,
                variability=cont,
                description="Angular speed of the gear shaft, positive in the driven direction; sets fm = z_g w_g / 2pi",
            )
        )
        reg(
            UnitReal(
                "pinion_speed",
                unit="rad/s",
                causality=O,
                variability=cont,
                initial=exact,
                description="Pinion shaft speed (R_bg w_g + dq/dt) / R_bp",
                getter=self._pinion_speed,
            )
        )
        reg(
            UnitReal(
                "gear_torque",
                unit="N.m",
                causality=O,
                variability=cont,
                initial=exact,
                description="Torque the mesh puts on the gear shaft, R_bg x mesh force",
                getter=lambda: self._base_g * self._state[kernel.FORCE],
            )
        )
        reg(
            UnitReal(
                "dte",
                unit="m",
                causality=O,
                variability=cont,
                initial=exact,
                description="Dynamic transmission error q along the line of action",
                getter=functools.partial(self._state.item, kernel.DTE),
            )
        )
        reg(
            UnitReal(
                "dte_rate",
                unit="m/s",
                causality=O,
                variability=cont,
                initial=exact,
                description="Rate dq/dt of the dynamic transmission error",
                getter=functools.partial(self._state.item, kernel.DTE_RATE),
            )
        )
        reg(
            UnitReal(
                "mesh_force",
                unit="N",
                causality=O,
                variability=cont,
                initial=exact,
                description="Mesh force along the line of action, K_m N(q) + c dq/dt",
                getter=functools.partial(self._state.item, kernel.FORCE),
            )
        )
        reg(
            UnitReal(
                "mesh_stiffness",
                unit="N/m",
                causality=O,
                variability=cont,
                initial=exact,
                description="Instantaneous mesh stiffness K_m(t) from the Fourier table",
                getter=functools.partial(self._state.item, kernel.STIFFNESS),
            )
        )
        reg(
            Integer(
                "contact_state",
                causality=O,
                variability=disc,
                initial=exact,
                description="1 drive-flank contact, 0 teeth apart, -1 back-flank contact",
                getter=lambda item=self._state.item, i=kernel.CONTACT: int(item(i)),
            )
        )
        reg(
            UnitReal(
                "mesh_frequency",
                unit="Hz",
                causality=O,
                variability=cont,
                initial=exact,
                description="Mesh frequency z_g w_g / (2 pi)",
                getter=lambda: self._teeth_g * self.gear_speed / (2 * math.pi),
            )
        )
        reg(
            UnitReal(
                "damping_ratio",
                causality=P,
                variability=fixed,
                description="Mesh damping ratio zeta, c = 2 zeta sqrt(m_e K0), in [0, 1)",
            )
        )
        reg(
            UnitReal(
                "half_backlash",
                unit="m",
                causality=P,
                variability=fixed,
                description="Half backlash b along the line of action, >= 0 (2b total)",
            )
        )
        reg(
            Boolean(
                "etc_enabled",
                causality=P,
                variability=fixed,
                description="Use the stiffness with extended tooth contact (else theoretical intervals)",
            )
        )
        reg(
            Boolean(
                "damping_when_apart",
                causality=P,
                variability=fixed,
                description="Keep the mesh damping while the teeth are apart (the paper's choice)",
            )
        )
        reg(
            Integer(
                "harmonics",
                causality=P,
                variability=fixed,
                description=f"Mesh-stiffness harmonics N used, 1..{self._hmax}",
            )
        )
        reg(
            Integer(
                "steps_per_cycle",
                causality=P,
                variability=fixed,
                description="Integrator sub-steps per mesh cycle and per natural period, 8..4096",
            )
        )
        reg(
            Boolean(
                "static_start",
                causality=P,
                variability=fixed,
                description="Start from the static deflection (else from initial_dte, initial_dte_rate)",
            )
        )
        reg(
            UnitReal(
                "initial_dte",
                unit="m",
                causality=P,
                variability=fixed,
                description="Initial DTE q(0) when static_start is false",
            )
        )
        reg(
            UnitReal(
                "initial_dte_rate",
                unit="m/s",
                causality=P,
                variability=fixed,
                description="Initial dq/dt(0) when static_start is false",
            )
        )
        reg(
            UnitReal(
                "initial_mesh_phase",
                unit="rad",
                causality=P,
                variability=fixed,
                description="Mesh phase at t = 0 (2 pi per mesh cycle; 0: pair 1 at the pitch point)",
            )
        )
        reg(
            UnitReal(
                "equivalent_mass",
                unit="kg",
                causality=Fmi2Causality.local,
                variability=const,
                description="Equivalent mass m_e of the pair",
            )
        )
        reg(
            UnitReal(
                "torque_table_min",
                unit="N.m",
                causality=Fmi2Causality.local,
                variability=const,
                description="Lowest |T| of the stiffness table",
            )
        )
        reg(
            UnitReal(
                "torque_table_max",
                unit="N.m",
                causality=Fmi2Causality.local,
                variability=const,
                description="Highest |T| of the stiffness table",
            )
        )
        reg(
            Integer(
                "mass_model",
                causality=P,
                variability=fixed,
                description="0 paper: m_e q'' + c q' + K_m N(q) = T/R_bp, gear speed sets the mean motion (Eq. 3.7); "
                "1 pinion: the FMU holds the pinion, J_p w_p' = T - R_bp F, the gear inertia is the connected model's",
            )
        )
        reg(
            Integer(
                "damping_reference",
                causality=P,
                variability=fixed,
                description="Mass m of c = 2 zeta sqrt(m K0): 0 the pair's m_e (the same c in both mass models), "
                "1 the mass the FMU integrates (m_e with the extra pinion inertia, or J_p / R_bp^2)",
            )
        )
        reg(
            UnitReal(
                "extra_pinion_inertia",
                unit="kg.m2",
                causality=P,
                variability=fixed,
                description="Inertia added to the pinion body (a motor rotor on a torque-only motor model), >= 0",
            )
        )
        reg(
            UnitReal(
                "pinion_inertia",
                unit="kg.m2",
                causality=Fmi2Causality.local,
                variability=const,
                description="Polar inertia J_p of the pinion body",
            )
        )
        reg(
            UnitReal(
                "gear_inertia",
                unit="kg.m2",
                causality=Fmi2Causality.local,
                variability=const,
                description="Polar inertia J_g of the gear body",
            )
        )
        reg(
            UnitReal(
                "mesh_dissipated_energy",
                unit="J",
                causality=O,
                variability=cont,
                initial=exact,
                description="Energy the mesh damping has dissipated since t = 0, int c dq/dt^2 dt (also apart when damping_when_apart)",
                getter=functools.partial(self._state.item, kernel.DISSIPATED),
            )
        )
        reg(
            UnitReal(
                "mesh_potential_energy",
                unit="J",
                causality=O,
                variability=cont,
                initial=exact,
                description="Elastic energy of the mesh, K_m N(q)^2 / 2",
                getter=functools.partial(self._state.item, kernel.POTENTIAL),
            )
        )
        reg(
            UnitReal(
                "input_work",
                unit="J",
                causality=O,
                variability=cont,
                initial=exact,
                description="Work of the pinion torque since t = 0, int T w_p dt",
                getter=functools.partial(self._state.item, kernel.INPUT_WORK),
            )
        )
        reg(
            UnitReal(
                "output_work",
                unit="J",
                causality=O,
                variability=cont,
                initial=exact,
                description="Work the mesh has done on the gear shaft since t = 0, int R_bg F w_g dt",
                getter=functools.partial(self._state.item, kernel.OUTPUT_WORK),
            )
        )
        reg(
            UnitReal(
                "pinion_kinetic_energy",
                unit="J",
                causality=O,
                variability=cont,
                initial=exact,
                description="Kinetic energy of the pinion (body and extra inertia), J_p w_p^2 / 2",
                getter=self._pinion_kinetic_energy,
            )
        )
        reg(
            UnitReal(
                "mesh_damping",
                unit="N.s/m",
                causality=O,
                variability=cont,
                initial=exact,
                description="Mesh damping coefficient c in use",
                getter=lambda: self._params[kernel.DAMPING],
            )
        )
        reg(
            UnitReal(
                "unloaded_transmission_error",
                unit="m",
                causality=O,
                variability=cont,
                initial=exact,
                description="Unloaded transmission error epsilon(x) of the mesh phase (relief, ETC gaps): the mesh force is "
                "K_m N(q - epsilon) + c (dq/dt - d epsilon/dt)",
                getter=functools.partial(self._state.item, kernel.UTE),
            )
        )
        reg(
            UnitReal(
                "static_transmission_error",
                unit="m",
                causality=O,
                variability=cont,
                initial=exact,
                description="Quasi-static DTE at the current torque and mesh phase, epsilon + b sign(T) + (T/R_bp)/K_m: "
                "the loaded STE plus the backlash offset",
                getter=functools.partial(self._state.item, kernel.STE),
            )
        )
        reg(
            Boolean(
                "unloaded_error_enabled",
                causality=P,
                variability=fixed,
                description="Include the unloaded transmission error epsilon in the mesh force (Eqs. 3.4, 3.6); "
                "false: the paper's Eq. 3.7, which neglects it",
            )
        )
        self._fixed_refs = frozenset(vr for vr, v in self.vars.items() if v.causality == P)
        # The inputs a master sets every step: always settable, so setReal skips the checks for them.
        self._real_inputs = frozenset(vr for vr, v in self.vars.items() if v.causality == I and isinstance(v, Real))
        # Getters by type, for the per-step reads of the outputs (an unknown reference takes the checked path).
        self._getters = {
            kind: {vr: v.getter for vr, v in self.vars.items() if isinstance(v, kind)}
            for kind in (Real, Integer, Boolean)
        }
        # The outputs whose getters return a float (or int) as they are, for the per-step reads.
        self._real_getters = {
            vr: v.getter for vr, v in self.vars.items() if isinstance(v, Real) and v.causality == Fmi2Causality.output
        }
        self._integer_getters = {
            vr: v.getter
            for vr, v in self.vars.items()
            if isinstance(v, Integer) and v.causality == Fmi2Causality.output
        }
        try:
            hold_library_until_exit(self.resources, self.modelName)
        except OSError as exc:  # the FMU still runs; only the exit-time safeguard is missing
            self.log(f"could not hold the FMU library for a safe exit ({exc})", Fmi2Status.warning)

    # ---------------------------------------------------------------- setters and getters
    # PythonFMU raises (and so returns fmi2Fatal) for an unknown value reference, a wrong type or an
    # output; it cannot return fmi2Error. These refuse such a value with an error log instead and
    # return fmi2OK: nothing is changed, and the host process is never put at risk.
    def _accepted(self, vrs, values, kind, type_name):
        """The (vrs, values) that may be set now; every refused one is logged with the reason."""
        keep_vrs, keep_values = [], []
        for vr, value in zip(vrs, values):
            var = self.vars.get(vr)
            if var is None:
                self.log(f"value reference {vr} is not a variable of this FMU; the value is refused", Fmi2Status.error)
            elif not isinstance(var, kind):
                self.log(
                    f"value reference {vr} ({var.name}) is not {type_name} variable; the value is refused",
                    Fmi2Status.error,
                )
            elif var.causality == Fmi2Causality.output:
                self.log(f"{var.name} is an output and cannot be set; the value is refused", Fmi2Status.error)
            elif var.causality == Fmi2Causality.local:
                self.log(f"{var.name} is a constant and cannot be set; the value is refused", Fmi2Status.error)
            elif self._phase == TERMINATED:
                self.log(f"{var.name} cannot be set after terminate; the value is refused", Fmi2Status.error)
            elif self._initialized and vr in self._fixed_refs:
                self.log(f"parameter {var.name} is fixed after initialization; the value is kept", Fmi2Status.error)
            else:
                keep_vrs.append(vr)
                keep_values.append(value)
        return keep_vrs, keep_values

    @never_raises(_nothing)
    def set_real(self, vrs, values):
        if self._real_inputs.issuperset(vrs) and self._phase != TERMINATED:  # the per-step case: inputs only
            super().set_real(vrs, values)
        else:
            super().set_real(*self._accepted(vrs, values, Real, "a Real"))

    @never_raises(_nothing)
    def set_integer(self, vrs, values):
        super().set_integer(*self._accepted(vrs, values, Integer, "an Integer"))

    @never_raises(_nothing)
    def set_boolean(self, vrs, values):
        super().set_boolean(*self._accepted(vrs, values, Boolean, "a Boolean"))

    @never_raises(_nothing)
    def set_string(self, vrs, values):
        if vrs:
            self.log("this FMU has no String variables; the values are refused", Fmi2Status.error)

    def _values(self, vrs, kind, type_name, convert):
        if not self._initialized:
            self._refresh_calculated()
        getters = self._getters[kind]
        try:  # the per-step case: every reference is of this type
            return [convert(getters[vr]()) for vr in vrs]
        except KeyError:
            pass
        out = []
        for vr in vrs:
            var = self.vars.get(vr)
            if isinstance(var, kind):
                out.append(convert(var.getter()))
            else:
                what = "not a variable of this FMU" if var is None else f"{var.name}, not {type_name} variable"
                self.log(f"value reference {vr} is {what}; 0 is returned", Fmi2Status.error)
                out.append(convert(0))
        return out

    def get_real(self, vrs):
        # The per-step case, without the wrapper's call: outputs after initialization, whose getters
        # return floats as they are. Anything else (or raised) takes the checked path.
        inputs = self._output_inputs
        if (self.pinion_torque != inputs[0] or self.gear_speed != inputs[1]) and self._phase == STEPPING:
            self._feed_through()
        try:
            if self._initialized:
                getters = self._real_getters
                values = []  # a loop, not a comprehension: Python 3.11 makes a frame for each of those
                for vr in vrs:
                    values.append(getters[vr]())
                if math.isfinite(sum(values)):  # one test for all (a sum of finite values may still overflow)
                    return values
                return self._refuse_non_finite(vrs, values)
        except Exception:  # noqa: BLE001 - an unknown reference, or a bug the checked path logs
            pass
        values = self._checked_values(vrs, Real, "a Real", float)
        return values if math.isfinite(sum(values)) else self._refuse_non_finite(vrs, values)

    def _refuse_non_finite(self, vrs, values):
        """The values of a getReal, with an error log (the launcher's fmi2Error) for the first one that
        is not finite: never OK with inf or NaN, as in the native runtime (huge but finite inputs can
        drive an energy past the range of a double)."""
        for vr, value in zip(vrs, values):
            if not math.isfinite(value):
                name = self.vars[vr].name if vr in self.vars else str(vr)
                self.log(
                    f"{name} is not finite ({value}) at pinion_torque = {self.pinion_torque:g} N.m and gear_speed = "
                    f"{self.gear_speed:g} rad/s (beyond what a double represents); the values are returned with Error",
                    Fmi2Status.error,
                )
                break
        return values

    def get_integer(self, vrs):
        try:
            if self._initialized:
                getters = self._integer_getters
                values = []
                for vr in vrs:
                    values.append(getters[vr]())
                return values
        except Exception:  # noqa: BLE001
            pass
        return self._checked_values(vrs, Integer, "an Integer", int)

    @never_raises(lambda self, vrs, kind, type_name, convert: [0] * len(vrs))
    def _checked_values(self, vrs, kind, type_name, convert):
        return self._values(vrs, kind, type_name, convert)

    @never_raises(_zeros)
    def get_boolean(self, vrs):
        return self._values(vrs, Boolean, "a Boolean", bool)

    @never_raises(lambda self, vrs: [""] * len(vrs))
    def get_string(self, vrs):
        if vrs:
            self.log("this FMU has no String variables; empty strings are returned", Fmi2Status.error)
        return [""] * len(vrs)

    # ---------------------------------------------------------------- model description
    def to_xml(self, model_options=None):
        from xml.etree.ElementTree import Element, SubElement

        root = super().to_xml(model_options if model_options is not None else {})
        root.attrib.pop("generationDateAndTime", None)  # keeps the build deterministic
        units = Element("UnitDefinitions")
        for name, base in UNITS.items():
            unit = SubElement(units, "Unit", name=name)
            SubElement(unit, "BaseUnit", {k: str(v) for k, v in base.items()})
        children = list(root)
        position = next(i for i, c in enumerate(children) if c.tag == "CoSimulation") + 1
        root.insert(position, units)
        for sv in root.find("ModelVariables"):
            if sv.get("name") in DESCRIPTIONS:
                sv.set("description", DESCRIPTIONS[sv.get("name")])
            bounds = RANGES.get(sv.get("name"))
            if bounds is not None:
                typed = sv[0]
                for key, value in zip(("min", "max"), bounds):
                    if value is not None:
                        typed.set(key, repr(float(value)) if typed.tag == "Real" else str(int(value)))
        index = {v.name: i + 1 for i, v in enumerate(self.vars.values())}
        structure = root.find("ModelStructure")
        for unknown in structure.find("Outputs"):
            name = list(self.vars.values())[int(unknown.get("index")) - 1].name
            inputs = sorted(index[k] for k in DEPENDENCIES.get(name, ()) if k in ("pinion_torque", "gear_speed"))
            unknown.set("dependencies", " ".join(str(i) for i in inputs))
        # The outputs are computed from the inputs and parameters (as the native FMU declares them):
        # initial="calculated", no start value (PythonFMU writes "exact" with the value at the
        # default parameters, a promise broken as soon as one changes), each an initial unknown
        # that may depend on every known (no dependencies attribute).
        initial = SubElement(structure, "InitialUnknowns")
        for position, sv in enumerate(root.find("ModelVariables"), start=1):
            if sv.get("causality") == "output":
                sv.set("initial", "calculated")
                sv[0].attrib.pop("start", None)
                SubElement(initial, "Unknown", index=str(position))
        return root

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
    @never_raises(_nothing)
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        if self._phase != INSTANTIATED:
            self.log("fmi2SetupExperiment is only allowed after fmi2Instantiate or fmi2Reset", Fmi2Status.error)
        elif not math.isfinite(start_time):
            self.log(f"the start time must be finite (got {start_time})", Fmi2Status.error)
        else:
            self._start_time = float(start_time)

    @never_raises(_nothing)
    def enter_initialization_mode(self):
        if self._phase != INSTANTIATED:
            self.log(
                "enterInitializationMode is only allowed once, right after instantiation or reset", Fmi2Status.error
            )
        else:
            self._phase = INITIALIZATION

    @never_raises(_nothing)
    def terminate(self):
        if self._phase != STEPPING:
            self.log("terminate is only allowed after exitInitializationMode", Fmi2Status.error)
        else:
            self._phase = TERMINATED
            self._fast = (math.nan, math.nan, math.nan)  # no step after terminate takes the per-step path

    @never_raises(_nothing)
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

    @never_raises(_refused)
    def _checked_step(self, current_time, step_size):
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
        self._fast = (step_size, self.pinion_torque, self.gear_speed)
        self._output_inputs = (self.pinion_torque, self.gear_speed)
        return True

    def _bind_kernel(self):
        """The kernel's advance bound to this instance's arrays; the fast path starts empty."""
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
        state, speed = self._state, self.gear_speed
        if self._pinion_model and speed != state[kernel.GEAR_SPEED]:
            state[kernel.DTE_RATE] = state[kernel.DTE_RATE] - self._base_g * (speed - state[kernel.GEAR_SPEED])
        state[kernel.GEAR_SPEED] = speed

    @never_raises(_nothing)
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
        self._output_inputs = (self.pinion_torque, self.gear_speed)
        return float(self._state[kernel.TIME])

    def place_state(self, dte: float, dte_rate: float, mesh_phase: float) -> None:
        """Put the mesh at q = ``dte`` [m], dq/dt = ``dte_rate`` [m/s] and the mesh phase x [rad] (not an
        FMI call): what initialisation does with static_start off, so the same start state as an
        FMU initialised with initial_dte, initial_dte_rate and initial_mesh_phase, the contact state
        from u = q - epsilon(x). The shooting of :mod:`gear_fmu.analysis.response` starts its periods here."""
        s = self._state
        s[kernel.PHASE] = mesh_phase % self._params[kernel.PERIOD]
        _, e, _ = kernel.mesh_at(self._coef, int(self.harmonics), self._params, self._knots, s[kernel.PHASE])
        s[kernel.DTE], s[kernel.DTE_RATE] = dte, dte_rate
        s[kernel.CONTACT] = float(kernel.contact_state(s[kernel.DTE] - e, self.half_backlash))

    def unloaded_error_at(self, mesh_phase: float) -> float:
        """epsilon at the mesh phase x [rad] and the current torque [m] (the unloaded_transmission_error
        output at that phase, without the FMI layer)."""
        x = mesh_phase % self._params[kernel.PERIOD]
        return float(kernel.mesh_at(self._coef, int(self.harmonics), self._params, self._knots, x)[1])

    def mesh_state(self) -> tuple[float, float, int]:
        """(q [m], dq/dt [m/s], contact state) now: what a sweep samples, without the FMI layer."""
        s = self._state
        return float(s[kernel.DTE]), float(s[kernel.DTE_RATE]), int(s[kernel.CONTACT])

    def _fn_limited_step(self):
        """Sub-step limit from the natural frequency: 1 / (steps_per_cycle f_n) [s]."""
        fn = math.sqrt(max(self._coef[0], 1.0) / self._params[kernel.MASS]) / (2 * math.pi)
        return 1.0 / (int(self.steps_per_cycle) * fn)

    # ---------------------------------------------------------------- state
    @never_raises(lambda self: {"_invalid": "the state could not be read"})
    def _get_fmu_state(self):
        return {
            "guid": str(self.guid),
            "inputs": [self.pinion_torque, self.gear_speed],
            "output_inputs": list(self._output_inputs),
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

    @never_raises(_nothing)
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
