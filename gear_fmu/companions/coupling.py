"""Gear-mesh FMU in the coupling layout: both shaft speeds in, both mesh torques out.

The mesh between two shaft models that own the inertias (Modelica flanges, Simulink blocks, a
co-simulation of shafts). A template: ``gear_fmu.export.coupling_export`` writes it per pair, with
the pair's tables as the literal ``TABLES`` and the class named for the pair. gear_fmu/native/
coupling.c is this file in C, operation for operation (tests/test_coupling.py compares them bit for
bit).

Derivation. With theta_p, theta_g the shaft angles (the gear positive in the driven direction) the
dynamic transmission error along the line of action is q = R_bp theta_p - R_bg theta_g, so

    q' = R_bp w_p - R_bg w_g,        theta_g' = w_g,        x = x_0 + z_g theta_g,

the mesh phase x of the tables (2 pi per mesh cycle, 0 with pair 1 at the pitch point; the mesh
FMU's x' = z_g w_g). The mesh force is that of Eq. 3.6 with the unloaded transmission error
epsilon(x) (the mesh FMU's ``mesh_force``),

    F = K_m(x) N(q - epsilon(x)) + c (q' - epsilon'(x) x'),    N(u) = u - b (u > b), 0 (|u| <= b), u + b (u < -b),

and the mesh puts -R_bp F on the pinion shaft (it resists a driving pinion) and R_bg F on the gear
shaft. Those are the shaft models' equations J_p w_p' = T_drive - R_bp F and J_g w_g' = R_bg F -
T_load; with them the coupling is the mesh FMU's pinion mass model with the gear inertia added,
one ODE in (q, w_p, w_g). K_m and epsilon are the table's Fourier series cut after ``harmonics``
terms, blended linearly in |T| at T = ``load_torque`` as the mesh FMU blends them at its input
torque; c = 2 zeta sqrt(m_e K0) with the pair's m_e (the mesh FMU's ``damping_reference`` 0).

The states q and theta_g are integrated by the FMU itself. In co-simulation the speeds are held
over a communication step (zero-order hold, as the master delivers them), so both integrate
exactly: q += h (R_bp w_p - R_bg w_g), theta_g += h w_g; the outputs are those at the step's end.
In Model Exchange (the native runtime) the host integrates them. The start is static: theta_g = 0,
q = epsilon(x_0) + b sgn(T) + (T / R_bp) / K_m(x_0), the teeth deflected under the load torque.

The damping acts while the teeth are apart too (the mesh FMU's ``damping_when_apart`` default).
"""

import math

from companion_outputs import FiniteOutputs  # copied into the FMU next to this file
from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status
from pythonfmu_exit_guard import hold_library_until_exit  # copied into the FMU next to this file

TABLES: dict = {}  # @coupling-tables: the pair's, written by gear_fmu.export.coupling_export
TWO_PI = 6.283185307179586

# (name, causality, description [unit]): the order is coupling_export.coupling_variables' order.
_PARAMETERS = ("damping_ratio", "half_backlash", "harmonics", "initial_mesh_phase")
_INPUTS = ("pinion_speed", "gear_speed", "load_torque")


class GearCoupling(FiniteOutputs, Fmi2Slave):  # @coupling-class
    description = "Gear mesh as a compliant coupling: both shaft speeds in, both mesh torques out"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        t = TABLES
        self._grid = t["torque"]
        self._rows = t["rows"]
        self._hmax = int(t["harmonics"])
        self._rp, self._rg = float(t["base_radius_pinion"]), float(t["base_radius_gear"])
        self._zg = float(t["teeth_gear"])
        self._me = float(t["equivalent_mass"])
        self._backlash_max = float(t["backlash_max"])
        self._ready = False  # exitInitializationMode accepted the parameters
        for name, _, _, start in t["variables"]:
            setattr(self, name, float(start))
        causality = {
            "parameter": Fmi2Causality.parameter,
            "input": Fmi2Causality.input,
            "output": Fmi2Causality.output,
        }
        getters = {
            "pinion_torque": lambda: -(self._rp * self._mesh()[3]),
            "gear_torque": lambda: self._rg * self._mesh()[3],
            "mesh_force": lambda: self._mesh()[3],
            "dte_rate": lambda: self._mesh()[2],
            "mesh_stiffness": lambda: self._mesh()[0],
            "mesh_phase": lambda: self._mesh()[4],
            "contact_state": lambda: float(self._mesh()[5]),
            "unloaded_transmission_error": lambda: self._mesh()[1],
        }
        for name, kind, described, _ in t["variables"]:
            text = described.rsplit(" [", 1)[0]  # the unit goes in the model description's unit (to_xml)
            if kind == "local":
                continue  # Model Exchange's, native only
            if kind == "output":  # "calculated" in the model description (to_xml)
                self.register_variable(
                    Real(
                        name,
                        causality=causality[kind],
                        variability=Fmi2Variability.continuous,
                        initial=Fmi2Initial.exact,
                        description=text,
                        getter=getters.get(name),
                    )
                )
            else:
                variability = Fmi2Variability.fixed if kind == "parameter" else Fmi2Variability.continuous
                self.register_variable(Real(name, causality=causality[kind], variability=variability, description=text))
        hold_library_until_exit(self.resources, type(self).__name__)  # PythonFMU 0.7 aborts hosts at exit without it

    def to_xml(self, model_options=None):
        """PythonFMU's model description with what it leaves out: the units of every variable (FMI
        UnitDefinitions), the outputs' dependencies on the inputs, and the outputs as calculated
        initial unknowns without start values (as the native FMU declares them)."""
        from xml.etree.ElementTree import Element, SubElement

        root = super().to_xml(model_options if model_options is not None else {})
        root.attrib.pop("generationDateAndTime", None)  # keeps the build deterministic
        units = {name: text.rsplit(" [", 1)[1][:-1] for name, _, text, _ in TABLES["variables"]}
        definitions = Element("UnitDefinitions")
        for unit in sorted({u for u in units.values() if u}):
            SubElement(SubElement(definitions, "Unit", name=unit), "BaseUnit", TABLES["units"][unit])
        children = list(root)
        root.insert(next(i for i, c in enumerate(children) if c.tag == "CoSimulation") + 1, definitions)
        variables = root.find("ModelVariables")
        index = {sv.get("name"): i for i, sv in enumerate(variables, start=1)}
        structure = root.find("ModelStructure")
        for unknown in structure.find("Outputs"):
            name = variables[int(unknown.get("index")) - 1].get("name")
            inputs = sorted(index[k] for k in TABLES["dependencies"].get(name, ()))
            unknown.set("dependencies", " ".join(str(i) for i in inputs))
        initial = SubElement(structure, "InitialUnknowns")
        for position, sv in enumerate(variables, start=1):
            if units[sv.get("name")]:
                sv[0].set("unit", units[sv.get("name")])
            if sv.get("causality") == "output":
                sv.set("initial", "calculated")
                sv[0].attrib.pop("start", None)
                SubElement(initial, "Unknown", index=str(position))
        return root

    def _blend(self, torque):
        """K0, K_n cos, K_n sin, e_0, e_n cos, e_n sin at |T| (coupling.c's blend)."""
        grid, rows = self._grid, self._rows
        t = abs(torque)
        i = 0
        last = len(grid) - 1
        if t <= grid[0]:
            w = 0.0
        elif t >= grid[last]:
            i = last - 1
            w = 1.0
        else:
            while i < last - 1 and grid[i + 1] <= t:
                i += 1
            w = (t - grid[i]) / (grid[i + 1] - grid[i])
        lo, hi = rows[i], rows[i + 1]
        return [(1.0 - w) * a + w * b for a, b in zip(lo, hi)]

    def _mesh(self):
        """(K_m [N/m], epsilon [m], q' [m/s], F [N], x [rad], contact) now (coupling.c's mesh_now)."""
        coef = self._blend(self.load_torque)
        n, h = int(self.harmonics), self._hmax
        x = self.initial_mesh_phase + self._zg * self.gear_angle
        x = x - TWO_PI * math.floor(x / TWO_PI)
        k = coef[0]
        e = coef[2 * h + 1]
        de = 0.0
        for i in range(1, n + 1):
            cn, sn = math.cos(i * x), math.sin(i * x)
            k += coef[i] * cn + coef[h + i] * sn
            e += coef[2 * h + 1 + i] * cn + coef[3 * h + 1 + i] * sn
            de += i * (coef[3 * h + 1 + i] * cn - coef[2 * h + 1 + i] * sn)
        u = self.dte - e
        b = self.half_backlash
        if u > b:
            elastic, contact = u - b, 1
        elif u < -b:
            elastic, contact = u + b, -1
        else:
            elastic, contact = 0.0, 0
        c = 2.0 * self.damping_ratio * math.sqrt(self._me * max(coef[0], 0.0))
        rate = self._rp * self.pinion_speed - self._rg * self.gear_speed
        force = k * elastic + c * (rate - de * (self._zg * self.gear_speed))
        return k, e, rate, force, x, contact

    def _parameter_problem(self):
        zeta, b, n = self.damping_ratio, self.half_backlash, self.harmonics
        if not (math.isfinite(zeta) and 0.0 <= zeta < 1.0):
            return f"damping_ratio must be in [0, 1) (got {zeta:g})"
        if not (math.isfinite(b) and 0.0 <= b <= self._backlash_max):
            return f"half_backlash must be in [0, {self._backlash_max:g}] m (got {b:g})"
        if not (1.0 <= n <= self._hmax and n == math.floor(n)):
            return f"harmonics must be a whole number in [1, {self._hmax}] (got {n:g})"
        if not math.isfinite(self.initial_mesh_phase):
            return f"initial_mesh_phase must be finite (got {self.initial_mesh_phase:g} rad)"
        if not math.isfinite(self.load_torque):
            return f"input load_torque must be finite at initialization (got {self.load_torque:g} N.m)"
        return None

    def exit_initialization_mode(self):
        problem = self._parameter_problem()
        if problem:  # as companion.c: an Error, and the instance stays in initialization mode
            self.log(f"invalid parameter: {problem}; the instance stays in initialization mode", Fmi2Status.error)
            return False
        load = self.load_torque / self._rp
        self.gear_angle = 0.0
        self.dte = 0.0
        k, e, _, _, _, _ = self._mesh()
        self.dte = e + (math.copysign(self.half_backlash, load) + load / k) if load != 0.0 else e
        self._ready = True
        return True

    def do_step(self, current_time, step_size):
        if not self._ready:
            self.log("doStep called before the FMU was initialized (exitInitializationMode)", Fmi2Status.error)
            return False
        for name in _INPUTS:  # an Error (the launcher's), as native: no retry takes it
            if not math.isfinite(getattr(self, name)):
                self.log(
                    f"input {name} must be finite (got {getattr(self, name)}); step refused, state kept",
                    Fmi2Status.error,
                )
                return False
        dte = self.dte + step_size * (self._rp * self.pinion_speed - self._rg * self.gear_speed)
        angle = self.gear_angle + step_size * self.gear_speed
        if not (math.isfinite(dte) and math.isfinite(angle)):
            self.log(
                f"the step at t = {current_time:g} s ended with a non-finite value; step refused, state kept",
                Fmi2Status.discard,
            )
            return False
        self.dte, self.gear_angle = dte, angle
        return True
