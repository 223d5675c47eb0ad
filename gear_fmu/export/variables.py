"""The gear-mesh FMU's variables: names, value references, causality, units, start values, ranges.

One table for the native runtime's FMI 2.0 and 3.0 model descriptions and its C value-reference
macros. The PythonFMU slave (``runtime/slave.py``) registers the same variables in the same order;
``tests/test_native.py`` checks that both runtimes declare the same names, value references,
causalities, variabilities, units and start values, so a script or an SSP file can swap one
runtime for the other.

Units are SI; display units are what gear engineers read (um for the transmission error, rpm for
speeds, kN for the mesh force, N/um for the mesh stiffness), with FMI's convention
display = factor * value + offset.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "Variable",
    "UNITS",
    "DISPLAY_UNITS",
    "variables",
    "model_exchange_variables",
    "native_variables",
    "STATES",
    "DERIVATIVES",
    "EVENT_INDICATORS",
    "STATE_NOMINALS",
    "TIME_VALUE_REFERENCE",
    "MASS_MODELS",
    "DEPENDENCIES",
    "slave_rows",
]

# What each output and state derivative depends on, among the knowns (the inputs and, in Model
# Exchange, the continuous states): the C model's me_evaluate reads these and no others. A state that
# is an output depends on itself; contact_state, a discrete output, declares no list (it may depend on
# any). Co-simulation has the same dependencies on the inputs (both runtimes' direct feedthrough:
# gearmesh.c's cs_feed_through, slave.py's _feed_through), so one ModelStructure holds for both
# interfaces, and the Python FMU declares the inputs of these lists.
_MESH_KNOWNS = ("dte", "velocity_state", "mesh_phase", "pinion_torque", "gear_speed")
DEPENDENCIES: dict[str, tuple[str, ...]] = {
    "pinion_speed": ("velocity_state", "gear_speed"),
    "gear_torque": _MESH_KNOWNS,
    "dte": ("dte",),
    "dte_rate": ("velocity_state", "gear_speed"),
    "mesh_force": _MESH_KNOWNS,
    "mesh_stiffness": ("mesh_phase", "pinion_torque"),
    "mesh_frequency": ("gear_speed",),
    "mesh_dissipated_energy": ("mesh_dissipated_energy",),
    "mesh_potential_energy": ("dte", "mesh_phase", "pinion_torque"),
    "input_work": ("input_work",),
    "output_work": ("output_work",),
    "pinion_kinetic_energy": ("velocity_state", "gear_speed"),
    "mesh_damping": ("pinion_torque",),
    "unloaded_transmission_error": ("mesh_phase", "pinion_torque"),
    "static_transmission_error": ("mesh_phase", "pinion_torque"),
    "mesh_phase": ("mesh_phase",),
    "gear_angle": ("mesh_phase",),
    "der(velocity_state)": _MESH_KNOWNS,
    "der(mesh_phase)": ("gear_speed",),
    "der(mesh_dissipated_energy)": ("velocity_state", "mesh_phase", "pinion_torque", "gear_speed"),
    "der(input_work)": ("velocity_state", "pinion_torque", "gear_speed"),
    "der(output_work)": _MESH_KNOWNS,
}


# Base-unit exponents of each unit (FMI <BaseUnit>).
UNITS: dict[str, dict[str, int]] = {
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "rad/s": {"s": -1, "rad": 1},
    "rad": {"rad": 1},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N/m": {"kg": 1, "s": -2},
    "Hz": {"s": -1},
    "kg": {"kg": 1},
    "s": {"s": 1},
    "J": {"kg": 1, "m": 2, "s": -2},
    "kg.m2": {"kg": 1, "m": 2},
    "N.s/m": {"kg": 1, "s": -1},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
    "W": {"kg": 1, "m": 2, "s": -3},
    "m/s2": {"m": 1, "s": -2},
    "rad/s2": {"s": -2, "rad": 1},
}

# Display units per unit: name -> factor (display = factor * value in the unit).
DISPLAY_UNITS: dict[str, dict[str, float]] = {
    "m": {"um": 1e6, "mm": 1e3},
    "m/s": {"mm/s": 1e3},
    "rad/s": {"rpm": 60.0 / (2.0 * math.pi)},
    "rad": {"deg": 180.0 / math.pi},
    "N": {"kN": 1e-3},
    "N/m": {"N/um": 1e-6},
    "N.m": {"kN.m": 1e-3},
    "Hz": {"kHz": 1e-3},
    "J": {"mJ": 1e3},
    "W": {"kW": 1e-3},
}

# FMI 3.0 requires an independent variable; it gets the first free value reference.
TIME_VALUE_REFERENCE = 37

# Model Exchange (native runtime): the continuous states in the order of the C model's GM_ME_* layout,
# each state's derivative variable, and the event indicators in the order of getEventIndicators.
STATES = ("dte", "velocity_state", "mesh_phase", "mesh_dissipated_energy", "input_work", "output_work")
DERIVATIVES = {
    "dte": "dte_rate",
    "velocity_state": "der(velocity_state)",
    "mesh_phase": "der(mesh_phase)",
    "mesh_dissipated_energy": "der(mesh_dissipated_energy)",
    "input_work": "der(input_work)",
    "output_work": "der(output_work)",
}
EVENT_INDICATORS = ("drive_flank_overlap", "back_flank_overlap")
# The states' nominal magnitudes in modelDescription.xml (an instance returns its own from
# getNominalsOfContinuousStates: the static deflection and its rate at the natural frequency).
STATE_NOMINALS = {
    "dte": 1e-5,
    "velocity_state": 0.1,
    "mesh_phase": 1.0,
    "mesh_dissipated_energy": 1.0,
    "input_work": 1.0,
    "output_work": 1.0,
}

# The values of the mass_model parameter.
MASS_MODELS = {"paper": 0, "pinion": 1}

# The largest double below 1: damping_ratio must be < 1, and FMI's max is inclusive.
_BELOW_ONE = math.nextafter(1.0, 0.0)


@dataclass(frozen=True)
class Variable:
    """One FMU variable. ``type`` is the FMI 2.0 type name (Real, Integer, Boolean)."""

    name: str
    value_reference: int
    type: str
    causality: str
    variability: str
    description: str
    unit: str | None = None
    display_unit: str | None = None
    start: float | int | bool | None = None
    min: float | int | None = None
    max: float | int | None = None

    @property
    def initial(self) -> str | None:
        """FMI ``initial``: outputs and continuous locals are calculated at initialisation; others take
        the default."""
        calculated = self.causality == "output" or (self.causality == "local" and self.variability == "continuous")
        return "calculated" if calculated else None

    @property
    def macro(self) -> str:
        """The C macro of the value reference, e.g. VR_PINION_TORQUE, VR_DER_MESH_PHASE for der(mesh_phase)."""
        return "VR_" + self.name.upper().replace("DER(", "DER_").replace(")", "")


def variables(tables: dict) -> tuple[Variable, ...]:
    """The variables of the FMU built from ``tables`` (``gear_fmu.export.build.fmu_tables``), in XML order.

    Start values of inputs, parameters and constants come from the tables (the pair's damping
    ratio, half backlash, nominal torque, equivalent mass and torque grid); outputs have none,
    they are calculated at initialisation.
    """
    hmax = int(tables["harmonics"])
    # A hunting-period FMU's tables are band-limited to mesh order hmax at build time: N is fixed there.
    hunting = "hunting" in tables
    hmin = hmax if hunting else 1
    grid = tables["torque"]
    backlash_max = 0.1 * float(tables["module"])
    V = Variable
    return (
        V(
            "pinion_torque",
            0,
            "Real",
            "input",
            "continuous",
            "Torque applied to the pinion shaft, driving (negative: back flank loaded)",
            unit="N.m",
            start=float(tables["nominal_torque"]),
        ),
        V(
            "gear_speed",
            1,
            "Real",
            "input",
            "continuous",
            "Angular speed of the gear shaft, positive in the driven direction; sets fm = z_g w_g / 2pi",
            unit="rad/s",
            display_unit="rpm",
            start=100.0,
        ),
        V(
            "pinion_speed",
            2,
            "Real",
            "output",
            "continuous",
            "Pinion shaft speed (R_bg w_g + dq/dt) / R_bp",
            unit="rad/s",
            display_unit="rpm",
        ),
        V(
            "gear_torque",
            3,
            "Real",
            "output",
            "continuous",
            "Torque the mesh puts on the gear shaft, R_bg x mesh force",
            unit="N.m",
        ),
        V(
            "dte",
            4,
            "Real",
            "output",
            "continuous",
            "Dynamic transmission error q along the line of action",
            unit="m",
            display_unit="um",
        ),
        V(
            "dte_rate",
            5,
            "Real",
            "output",
            "continuous",
            "Rate dq/dt of the dynamic transmission error",
            unit="m/s",
            display_unit="mm/s",
        ),
        V(
            "mesh_force",
            6,
            "Real",
            "output",
            "continuous",
            "Mesh force along the line of action, K_m N(q) + c dq/dt",
            unit="N",
            display_unit="kN",
        ),
        V(
            "mesh_stiffness",
            7,
            "Real",
            "output",
            "continuous",
            "Instantaneous mesh stiffness K_m(t) from the Fourier table",
            unit="N/m",
            display_unit="N/um",
        ),
        V(
            "contact_state",
            8,
            "Integer",
            "output",
            "discrete",
            "1 drive-flank contact, 0 teeth apart, -1 back-flank contact",
        ),
        V("mesh_frequency", 9, "Real", "output", "continuous", "Mesh frequency z_g w_g / (2 pi)", unit="Hz"),
        V(
            "damping_ratio",
            10,
            "Real",
            "parameter",
            "fixed",
            "Mesh damping ratio zeta, c = 2 zeta sqrt(m_e K0), in [0, 1)",
            start=float(tables["damping_ratio"]),
            min=0.0,
            max=_BELOW_ONE,
        ),
        V(
            "half_backlash",
            11,
            "Real",
            "parameter",
            "fixed",
            "Half backlash b along the line of action, >= 0 (2b total)",
            unit="m",
            display_unit="um",
            start=float(tables["half_backlash"]),
            min=0.0,
            max=backlash_max,
        ),
        V(
            "etc_enabled",
            12,
            "Boolean",
            "parameter",
            "fixed",
            "Use the stiffness with extended tooth contact (else theoretical intervals)",
            start=True,
        ),
        V(
            "damping_when_apart",
            13,
            "Boolean",
            "parameter",
            "fixed",
            "Keep the mesh damping while the teeth are apart (the paper's choice)",
            start=True,
        ),
        V(
            "harmonics",
            14,
            "Integer",
            "parameter",
            "fixed",
            f"Mesh-stiffness harmonics N used, 1..{hmax}"
            if not hunting
            else f"Mesh orders N of the hunting-period tables ({hmax}, fixed at build time)",
            start=hmax if hunting else min(4, hmax),
            min=hmin,
            max=hmax,
        ),
        V(
            "steps_per_cycle",
            15,
            "Integer",
            "parameter",
            "fixed",
            "Integrator sub-steps per mesh cycle and per natural period, 8..4096",
            start=64,
            min=8,
            max=4096,
        ),
        V(
            "static_start",
            16,
            "Boolean",
            "parameter",
            "fixed",
            "Start from the static deflection (else from initial_dte, initial_dte_rate)",
            start=True,
        ),
        V(
            "initial_dte",
            17,
            "Real",
            "parameter",
            "fixed",
            "Initial DTE q(0) when static_start is false",
            unit="m",
            display_unit="um",
            start=0.0,
        ),
        V(
            "initial_dte_rate",
            18,
            "Real",
            "parameter",
            "fixed",
            "Initial dq/dt(0) when static_start is false",
            unit="m/s",
            display_unit="mm/s",
            start=0.0,
        ),
        V(
            "initial_mesh_phase",
            19,
            "Real",
            "parameter",
            "fixed",
            "Mesh phase at t = 0 (2 pi per mesh cycle; 0: pair 1 at the pitch point)"
            if not hunting
            else f"Mesh phase at t = 0 (2 pi per mesh cycle, over the hunting period of {tables['hunting']['cycles']} "
            "cycles: at 2 pi m + x, cycle m at x, with pinion tooth m mod z_p and gear tooth m mod z_g as pair 1)",
            unit="rad",
            display_unit="deg",
            start=0.0,
        ),
        V(
            "equivalent_mass",
            20,
            "Real",
            "local",
            "constant",
            "Equivalent mass m_e of the pair",
            unit="kg",
            start=float(tables["equivalent_mass"]),
        ),
        V(
            "torque_table_min",
            21,
            "Real",
            "local",
            "constant",
            "Lowest |T| of the stiffness table",
            unit="N.m",
            start=float(grid[0]),
        ),
        V(
            "torque_table_max",
            22,
            "Real",
            "local",
            "constant",
            "Highest |T| of the stiffness table",
            unit="N.m",
            start=float(grid[-1]),
        ),
        V(
            "mass_model",
            23,
            "Integer",
            "parameter",
            "fixed",
            "0 paper: m_e q'' + c q' + K_m N(q) = T/R_bp, gear speed sets the mean motion (Eq. 3.7); "
            "1 pinion: the FMU holds the pinion, J_p w_p' = T - R_bp F, the gear inertia is the connected model's",
            start=0,
            min=0,
            max=1,
        ),
        V(
            "damping_reference",
            24,
            "Integer",
            "parameter",
            "fixed",
            "Mass m of c = 2 zeta sqrt(m K0): 0 the pair's m_e (the same c in both mass models), "
            "1 the mass the FMU integrates (m_e with the extra pinion inertia, or J_p / R_bp^2)",
            start=0,
            min=0,
            max=1,
        ),
        V(
            "extra_pinion_inertia",
            25,
            "Real",
            "parameter",
            "fixed",
            "Inertia added to the pinion body (a motor rotor on a torque-only motor model), >= 0",
            unit="kg.m2",
            start=0.0,
            min=0.0,
            max=1000.0,
        ),
        V(
            "pinion_inertia",
            26,
            "Real",
            "local",
            "constant",
            "Polar inertia J_p of the pinion body",
            unit="kg.m2",
            start=float(tables["pinion_inertia"]),
        ),
        V(
            "gear_inertia",
            27,
            "Real",
            "local",
            "constant",
            "Polar inertia J_g of the gear body",
            unit="kg.m2",
            start=float(tables["gear_inertia"]),
        ),
        V(
            "mesh_dissipated_energy",
            28,
            "Real",
            "output",
            "continuous",
            "Energy the mesh damping has dissipated since t = 0, int c dq/dt^2 dt (also apart when damping_when_apart)",
            unit="J",
        ),
        V(
            "mesh_potential_energy",
            29,
            "Real",
            "output",
            "continuous",
            "Elastic energy of the mesh, K_m N(q)^2 / 2",
            unit="J",
            display_unit="mJ",
        ),
        V(
            "input_work",
            30,
            "Real",
            "output",
            "continuous",
            "Work of the pinion torque since t = 0, int T w_p dt",
            unit="J",
        ),
        V(
            "output_work",
            31,
            "Real",
            "output",
            "continuous",
            "Work the mesh has done on the gear shaft since t = 0, int R_bg F w_g dt",
            unit="J",
        ),
        V(
            "pinion_kinetic_energy",
            32,
            "Real",
            "output",
            "continuous",
            "Kinetic energy of the pinion (body and extra inertia), J_p w_p^2 / 2",
            unit="J",
        ),
        V("mesh_damping", 33, "Real", "output", "continuous", "Mesh damping coefficient c in use", unit="N.s/m"),
        V(
            "unloaded_transmission_error",
            34,
            "Real",
            "output",
            "continuous",
            "Unloaded transmission error epsilon(x) of the mesh phase (relief, ETC gaps): the mesh force is "
            "K_m N(q - epsilon) + c (dq/dt - d epsilon/dt)",
            unit="m",
            display_unit="um",
        ),
        V(
            "static_transmission_error",
            35,
            "Real",
            "output",
            "continuous",
            "Quasi-static DTE at the current torque and mesh phase, epsilon + b sign(T) + (T/R_bp)/K_m: the loaded STE "
            "plus the backlash offset",
            unit="m",
            display_unit="um",
        ),
        V(
            "unloaded_error_enabled",
            36,
            "Boolean",
            "parameter",
            "fixed",
            "Include the unloaded transmission error epsilon in the mesh force (Eqs. 3.4, 3.6); false: the paper's "
            "Eq. 3.7, which neglects it",
            start=True,
        ),
        V(
            "mesh_phase",
            38,
            "Real",
            "output",
            "continuous",
            "Mesh phase x = initial_mesh_phase + z_g theta_g of the excitation tables (2 pi per mesh cycle), "
            "reduced to its period in co-simulation; a continuous state of Model Exchange (native)",
            unit="rad",
        ),
        V(
            "gear_angle",
            47,
            "Real",
            "output",
            "continuous",
            "Gear shaft angle theta_g turned since t = 0, int gear_speed dt (with mesh_phase: order tracking)",
            unit="rad",
        ),
    )


def model_exchange_variables(tables: dict) -> tuple[Variable, ...]:
    """The native runtime's variables of Model Exchange: the states that are not outputs already, the
    state derivatives (dte's is dte_rate) and the event indicators, in XML order after ``variables``.

    They are locals, readable in co-simulation too (at the state the last step reached). The
    PythonFMU runtime has no Model Exchange and does not declare them.
    """
    del tables  # the same for every pair
    V = Variable
    state = "a continuous state of Model Exchange"
    return (
        V(
            "velocity_state",
            39,
            "Real",
            "local",
            "continuous",
            f"The velocity {state}: dq/dt with mass_model = 0 (paper), R_bp w_p with mass_model = 1 (pinion), so "
            "that w_p, not dq/dt, is continuous when the gear speed moves",
            unit="m/s",
        ),
        V("der(mesh_phase)", 40, "Real", "local", "continuous", "Mesh phase rate z_g w_g", unit="rad/s"),
        V(
            "der(velocity_state)",
            41,
            "Real",
            "local",
            "continuous",
            "Rate of the velocity state, (T / R_bp - mesh force) / m with m the integrated mass",
            unit="m/s2",
        ),
        V(
            "der(mesh_dissipated_energy)",
            42,
            "Real",
            "local",
            "continuous",
            "Mesh damping loss rate c (dq/dt - d epsilon/dt)^2",
            unit="W",
        ),
        V("der(input_work)", 43, "Real", "local", "continuous", "Input power T w_p of the pinion torque", unit="W"),
        V(
            "der(output_work)",
            44,
            "Real",
            "local",
            "continuous",
            "Output power gear_torque x gear_speed delivered to the gear shaft",
            unit="W",
        ),
        V(
            "drive_flank_overlap",
            45,
            "Real",
            "local",
            "continuous",
            "Event indicator q - epsilon - b: the drive flanks' overlap, > 0 in drive-flank contact",
            unit="m",
            display_unit="um",
        ),
        V(
            "back_flank_overlap",
            46,
            "Real",
            "local",
            "continuous",
            "Event indicator -(q - epsilon) - b: the back flanks' overlap, > 0 in back-flank contact",
            unit="m",
            display_unit="um",
        ),
    )


def native_variables(tables: dict) -> tuple[Variable, ...]:
    """Every variable of a native FMU: ``variables`` and ``model_exchange_variables``."""
    return variables(tables) + model_exchange_variables(tables)


def slave_rows(tables: dict) -> tuple[tuple, ...]:
    """``variables(tables)`` as plain tuples ``(name, type, causality, variability, unit, description,
    min, max, value reference)``, in XML order: what the PythonFMU slave registers
    (``runtime/slave_variables.py``). The build writes them into each FMU as a literal, so the FMU
    needs no gear_fmu package."""
    return tuple(
        (v.name, v.type, v.causality, v.variability, v.unit, v.description, v.min, v.max, v.value_reference)
        for v in variables(tables)
    )
