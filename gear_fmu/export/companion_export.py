"""The native companions: the motor, load and shaft FMUs of the drivetrain and the reducer in plain C.

Each is an FMI 2.0 co-simulation FMU built from ``gear_fmu/native/``: the mesh's own FMI wrapper
(``fmi2Functions.c``), the companion instance (``companion.c``) and the companion's physics file
(``motor.c``, ``load.c``, ``shaft.c``), with a generated ``config.h`` that lists its variables. They
have the same variables as the PythonFMU companions (``gear_fmu/companions/*.py``), so a system
swaps one for the other by path, and the same numbers (tests/test_companions.py). With them, a
system of native FMUs needs no Python at run time.
"""

from __future__ import annotations

import hashlib
import uuid
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from xml.etree.ElementTree import SubElement, indent, tostring

from gear_fmu.export.native_description import (
    _log_categories,
    _number,
    _root,
    _unit_definitions,
    _vendor_annotations,
)
from gear_fmu.export.native_export import _zip, compile_binaries, standard_header

__all__ = [
    "CompanionVariable",
    "COMPANIONS",
    "STATES",
    "companion_variables",
    "build_native_companion",
    "build_python_companion",
    "python_support_digest",
]

COMMON_SOURCES = ("companion.c", "gm_state.c", "companion.h", "gm_model.h", "gm_names.h", "fmi2Functions.c")


@dataclass(frozen=True)
class CompanionVariable:
    """One Real variable of a companion; the value reference is its index in the companion's list."""

    name: str
    causality: str  # parameter, input, output or local (Model Exchange's states and derivatives)
    description: str
    unit: str
    start: float = 0.0


P, I, O, L = "parameter", "input", "output", "local"
V = CompanionVariable
COMPANIONS: dict[str, tuple[str, tuple[CompanionVariable, ...]]] = {
    "motor": (
        "Motor",
        (
            V("stall_torque", P, "Torque at zero speed T_stall", "N.m", 200.0),
            V("no_load_speed", P, "Speed at zero torque w_0, > 0", "rad/s", 400.0),
            V("speed", I, "Shaft speed w", "rad/s"),
            V("torque", O, "Shaft torque T_stall (1 - w / w_0)", "N.m"),
        ),
    ),
    "load": (
        "Load",
        (
            V("inertia", P, "Load inertia J, > 0", "kg.m2", 0.05),
            V("viscous", P, "Viscous coefficient c, >= 0", "N.m.s/rad", 0.5),
            V("load_torque", P, "Constant resisting torque T_c", "N.m", 100.0),
            V("load_step_time", P, "Time of the load step", "s", 1e9),
            V("load_step_torque", P, "T_c after the step", "N.m", 100.0),
            V("initial_speed", P, "Speed at t = 0", "rad/s", 0.0),
            V("torque", I, "Driving torque from the gear", "N.m"),
            V("speed", O, "Load speed w", "rad/s"),
            V("work", O, "Energy consumed by the load since t = 0, int (c w^2 + T_c w) dt", "J"),
            V("input_work", O, "Work of the driving torque since t = 0, int T w dt", "J"),
            V("kinetic_energy", O, "J w^2 / 2", "J"),
            V("der(speed)", L, "Acceleration (T - c w - T_c) / J", "rad/s2"),
            V("der(work)", L, "Power consumed by the load, c w^2 + T_c w", "W"),
            V("der(input_work)", L, "Power of the driving torque, T w", "W"),
        ),
    ),
    "shaft": (
        "Shaft",
        (
            V("inertia", P, "Inertia J of the gear end, > 0", "kg.m2", 0.0077),
            V("stiffness", P, "Torsional stiffness k, >= 0", "N.m/rad", 2.0e4),
            V("damping", P, "Torsional damping c, >= 0", "N.m.s/rad", 1.0),
            V("initial_twist", P, "Twist phi at t = 0", "rad", 0.0),
            V("initial_speed", P, "Speed w at t = 0", "rad/s", 0.0),
            V("torque", I, "Torque on the gear end", "N.m"),
            V("output_speed", I, "Speed of the output end w_out", "rad/s"),
            V("speed", O, "Speed of the gear end w", "rad/s"),
            V("shaft_torque", O, "Torque the shaft passes to the output end, k phi + c (w - w_out)", "N.m"),
            V("twist", L, "Twist phi of the shaft, a continuous state of Model Exchange", "rad"),
            V("der(speed)", L, "Acceleration of the gear end (T - k phi - c (w - w_out)) / J", "rad/s2"),
            V("der(twist)", L, "Twist rate w - w_out", "rad/s"),
        ),
    ),
}
# Model Exchange: each companion's continuous states, in the order of its physics file's
# cp_get_states; each state's derivative variable is der(<state>). The motor has none.
STATES: dict[str, tuple[str, ...]] = {"motor": (), "load": ("speed", "work", "input_work"), "shaft": ("speed", "twist")}
# Outputs that read an input directly (FMI ModelStructure dependencies).
FEEDTHROUGH = {("motor", "torque"): "speed", ("shaft", "shaft_torque"): "output_speed"}


def companion_variables(name: str) -> tuple[CompanionVariable, ...]:
    """The variables of companion ``name`` (``motor``, ``load`` or ``shaft``), in value-reference order."""
    if name not in COMPANIONS:
        raise ValueError(f"unknown companion {name!r}; choose one of {', '.join(COMPANIONS)}")
    return COMPANIONS[name][1]


def _config_header(name: str, token: str) -> str:
    model, variables = COMPANIONS[name]
    return config_header(name, model, variables, STATES[name], token)


def config_header(
    name: str, model: str, variables: tuple[CompanionVariable, ...], states: tuple[str, ...], token: str
) -> str:
    """config.h of a companion-framework FMU (companion.c): its variables, states and token."""
    causality = {P: "CP_PARAMETER", I: "CP_INPUT", O: "CP_OUTPUT", L: "CP_LOCAL"}
    index = {v.name: i for i, v in enumerate(variables)}
    state_vrs = [str(index[x]) for x in states] or ["-1"]
    derivative_vrs = [str(index[f"der({x})"]) for x in states] or ["-1"]
    lines = [
        f"/* config.h - generated by gear_fmu.export.companion_export for the {name} companion; do not edit. */",
        "#ifndef COMPANION_CONFIG_H",
        "#define COMPANION_CONFIG_H",
        "",
        f"#define MODEL_IDENTIFIER {model}",
        f'#define INSTANTIATION_TOKEN "{token}"',
        '#define GM_MODEL_HEADER "companion.h" /* the model the FMI wrapper calls (gm_model.h) */',
        f"#define CP_VARIABLES {len(variables)}",
        "",
    ]
    lines += [
        f"#define VR_{v.name.upper().replace('DER(', 'DER_').replace(')', '')} {i}u" for i, v in enumerate(variables)
    ]
    lines += [
        "",
        "#define CP_NAMES {" + ", ".join(f'"{v.name}"' for v in variables) + "}",
        "#define CP_CAUSALITIES {" + ", ".join(causality[v.causality] for v in variables) + "}",
        "#define CP_STARTS {" + ", ".join(repr(float(v.start)) for v in variables) + "}",
        f"#define CP_STATES {len(states)}",
        "#define CP_STATE_VRS {" + ", ".join(state_vrs) + "}",
        "#define CP_DERIVATIVE_VRS {" + ", ".join(derivative_vrs) + "}",
        "",
        "#endif",
        "",
    ]
    return "\n".join(lines)


def _model_description(name: str, token: str) -> bytes:
    """FMI 2.0 ``modelDescription.xml``: co-simulation and Model Exchange from one binary."""
    model, variables = COMPANIONS[name]
    inputs = {v.name: (FEEDTHROUGH[(name, v.name)],) for v in variables if (name, v.name) in FEEDTHROUGH}
    return model_description(
        model, variables, STATES[name], token, f"gear-fmu {name} companion (native runtime)", _units(name), inputs
    )


def model_description(
    model: str,
    variables: tuple[CompanionVariable, ...],
    states: tuple[str, ...],
    token: str,
    description: str,
    units: tuple[str, ...],
    feedthrough: Mapping[str, tuple[str, ...]],
) -> bytes:
    """FMI 2.0 ``modelDescription.xml`` of a companion-framework FMU: co-simulation and Model Exchange
    from one binary. ``feedthrough`` names, per output, the inputs it reads directly; a state's
    derivative is the variable ``der(<state>)``."""
    root = _root(2, model, token, description, indicators=0)
    common = {
        "modelIdentifier": model,
        "needsExecutionTool": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false",
        "canNotUseMemoryManagementFunctions": "true",
        "canGetAndSetFMUstate": "true",
        "canSerializeFMUstate": "true",
        "providesDirectionalDerivative": "false",
    }
    me = SubElement(root, "ModelExchange", {**common, "completedIntegratorStepNotNeeded": "true"})
    cosim = SubElement(
        root,
        "CoSimulation",
        {
            **common,
            "canHandleVariableCommunicationStepSize": "true",
            "canInterpolateInputs": "true",  # first-order input derivatives (companion.c's ramp_step)
            "maxOutputDerivativeOrder": "0",
            "canRunAsynchronuously": "false",
        },
    )
    for element in (me, cosim):
        files = SubElement(element, "SourceFiles")  # for tools that compile sources/ themselves
        for unit in units:
            SubElement(files, "File", name=unit)
    _unit_definitions(root, {v.unit for v in variables})
    _log_categories(root)
    _vendor_annotations(root, 2)
    model_vars = SubElement(root, "ModelVariables")
    index = {v.name: i + 1 for i, v in enumerate(variables)}
    for i, v in enumerate(variables):
        attrs = {
            "name": v.name,
            "valueReference": str(i),
            "description": v.description,
            "causality": v.causality,
            "variability": "fixed" if v.causality == P else "continuous",
        }
        if v.causality in (O, L):
            attrs["initial"] = "calculated"
        sv = SubElement(model_vars, "ScalarVariable", attrs)
        real = {"unit": v.unit} if v.unit else {}  # a dimensionless quantity declares none
        if v.causality in (P, I):
            real["start"] = _number(float(v.start))
        if v.name.startswith("der("):
            real["derivative"] = str(index[v.name[4:-1]])
        SubElement(sv, "Real", real)
    inputs = [index[v.name] for v in variables if v.causality == I]
    state_indices = [index[x] for x in states]
    structure = SubElement(root, "ModelStructure")
    outputs = SubElement(structure, "Outputs")
    for v in variables:
        if v.causality == O:  # in Model Exchange an output may read every state, and its feedthrough input
            deps = sorted(state_indices + [index[source] for source in feedthrough.get(v.name, ())])
            SubElement(outputs, "Unknown", index=str(index[v.name]), dependencies=" ".join(map(str, deps)))
    if states:
        derivatives = SubElement(structure, "Derivatives")
        for x in states:
            deps = sorted(state_indices + inputs)
            SubElement(derivatives, "Unknown", index=str(index[f"der({x})"]), dependencies=" ".join(map(str, deps)))
    initial = SubElement(structure, "InitialUnknowns")
    unknown = {v.name for v in variables if v.causality == O} | set(states) | {f"der({x})" for x in states}
    for i in sorted(index[n] for n in unknown):
        SubElement(initial, "Unknown", index=str(i))
    indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="utf-8") + b"\n"


def _units(name: str) -> tuple[str, ...]:
    """The translation units of a companion's binary."""
    return ("companion.c", "gm_state.c", f"{name}.c", "fmi2Functions.c")


def _sources(name: str, token: str) -> dict[str, bytes]:
    native = resources.files("gear_fmu.native")
    files = {f: native.joinpath(f).read_bytes() for f in (*COMMON_SOURCES, f"{name}.c")}
    files["config.h"] = _config_header(name, token).encode()
    for header in ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"):
        files[header] = standard_header(header)
    return files


def source_digest(name: str) -> str:
    """Hash of what a companion FMU is made of: its sources and its variables."""
    native = resources.files("gear_fmu.native")
    h = hashlib.sha256(repr(COMPANIONS[name]).encode())
    for f in sorted((*COMMON_SOURCES, f"{name}.c")):
        h.update(f.encode() + b"\0" + native.joinpath(f).read_bytes())
    return h.hexdigest()


def build_native_companion(name: str, output: Path | str, platforms=None) -> Path:
    """Write the native FMU of companion ``name`` to ``output`` (FMI 2.0, binaries for ``platforms``
    as in ``gear_fmu.export.platforms.parse_platforms``, default this machine's); returns the path.
    Deterministic: the same sources give the same bytes."""
    model, _ = COMPANIONS.get(name, (None, None))
    if model is None:
        raise ValueError(f"unknown companion {name!r}; choose one of {', '.join(COMPANIONS)}")
    from gear_fmu.export.platforms import parse_platforms

    token = str(uuid.uuid5(uuid.NAMESPACE_URL, f"gear-fmu:companion:{name}:{source_digest(name)}"))
    sources = _sources(name, token)
    members = {"modelDescription.xml": _model_description(name, token)}
    members.update({f"sources/{f}": data for f, data in sources.items()})
    binaries = compile_binaries(sources, _units(name), parse_platforms(platforms, 2), 2, model)
    members.update({f"binaries/{f}": data for f, data in binaries.items()})
    _zip(members, Path(output))
    return Path(output)


# The module name of gear_fmu/companions/finite_outputs.py inside a Python companion FMU.
COMPANION_OUTPUTS = "companion_outputs"


def _python_support() -> dict[str, bytes]:
    """The modules every Python companion FMU carries next to its own, by their in-FMU names: the
    exit guard and the output checks."""
    from gear_fmu.export.python_export import EXIT_GUARD

    files = resources.files("gear_fmu")
    return {
        EXIT_GUARD: files.joinpath("runtime", "exit_guard.py").read_bytes(),
        COMPANION_OUTPUTS: files.joinpath("companions", "finite_outputs.py").read_bytes(),
    }


def python_support_digest() -> str:
    """SHA-256 of what a Python companion FMU carries besides its module: the support modules and
    the launcher put in front of PythonFMU's library."""
    from gear_fmu.export.launcher import launcher_digest

    h = hashlib.sha256()
    for name, text in sorted(_python_support().items()):
        h.update(name.encode() + b"\0" + text)
    h.update(launcher_digest().encode())
    return h.hexdigest()


def build_python_companion(
    module: str, text: str | bytes, output: Path, resources_files: dict[str, bytes] | None = None
) -> str:
    """Build the PythonFMU companion whose module ``module`` has the source ``text`` into ``output``
    (the class in it names the FMU), with the support modules and ``resources_files``
    ({file name: bytes}) in its resources and gear-fmu's launcher in front; returns the launcher's note.
    Raises RuntimeError where PythonFMU's builder is not the installed one (an FMU's copy was
    imported first), as the mesh FMU's build does."""
    import shutil
    import sys
    import tempfile

    from gear_fmu.export.launcher import add_launcher
    from gear_fmu.export.python_export import installed_builder

    builder = installed_builder()
    if builder is None:
        raise RuntimeError(
            "PythonFMU's builder is not the installed one (an FMU's copy was imported first): build the companion "
            "FMU in a fresh process"
        )
    support = _python_support()
    with tempfile.TemporaryDirectory(prefix="gear_fmu_companion_") as tmp:
        folder = Path(tmp)
        script = folder / f"{module}.py"
        script.write_bytes(text.encode("utf-8") if isinstance(text, str) else text)
        extra = []
        for name, blob in support.items():
            (folder / f"{name}.py").write_bytes(blob)
            extra.append(folder / f"{name}.py")
        for name, blob in (resources_files or {}).items():
            (folder / name).write_bytes(blob)
            extra.append(folder / name)
        sys.path.insert(0, tmp)  # the builder imports the script, which imports the support modules
        try:
            built = builder.build_FMU(script, dest=folder / "out", project_files=extra)
            note = add_launcher(Path(built)).note
        finally:
            sys.path.remove(tmp)
            for loaded in (*support, module):
                sys.modules.pop(loaded, None)
        output.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, output)
    return note
