"""The coupling layout of a pair's mesh FMU: both shaft speeds in, both mesh torques out.

``build_fmu(pair, ports="coupling")`` and ``gear-fmu build PAIR --ports coupling`` come here. The
FMU is the mesh between two shaft models that own the inertias; its equations are derived in
``gear_fmu/companions/coupling.py`` (the PythonFMU slave, the reference) and implemented again in
``gear_fmu/native/coupling.c`` on the companions' native instance (``companion.c``), which gives it
co-simulation and Model Exchange from one binary, FMU states and input derivatives. Both read the
pair's ETC tables (``gear_fmu.export.build.fmu_tables``): the Python one as a literal in its
module, the native one as ``coupling_tables.h``.
"""

from __future__ import annotations

import hashlib
import json
import uuid
from importlib import resources
from pathlib import Path

from gear_fmu.export.companion_export import (
    COMMON_SOURCES,
    CompanionVariable,
    build_python_companion,
    config_header,
    model_description,
    python_support_digest,
)
from gear_fmu.export.variables import UNITS

__all__ = ["coupling_variables", "coupling_tables", "build_coupling_fmu", "source_digest", "COUPLING_STATES"]

COUPLING_STATES = ("dte", "gear_angle")
_INPUTS = ("pinion_speed", "gear_speed", "load_torque")
# The inputs each output reads directly (FMI ModelStructure dependencies): the damping term reads
# both speeds, the tables the load torque; dte and gear_angle are states.
FEEDTHROUGH: dict[str, tuple[str, ...]] = {
    **{v: _INPUTS for v in ("pinion_torque", "gear_torque", "mesh_force")},
    "dte_rate": ("pinion_speed", "gear_speed"),
    "mesh_stiffness": ("load_torque",),
    "unloaded_transmission_error": ("load_torque",),
}


def coupling_variables(tables: dict) -> tuple[CompanionVariable, ...]:
    """The variables of the coupling FMU built from ``tables`` (``fmu_tables``), in value-reference
    order, with the pair's start values."""
    V, P, I, O, L = CompanionVariable, "parameter", "input", "output", "local"
    hmax = int(tables["harmonics"])
    return (
        V(
            "damping_ratio",
            P,
            "Mesh damping ratio zeta, c = 2 zeta sqrt(m_e K0), in [0, 1)",
            "",
            float(tables["damping_ratio"]),
        ),
        V(
            "half_backlash",
            P,
            f"Half backlash b along the line of action, in [0, {0.1 * tables['module']:g}] m",
            "m",
            float(tables["half_backlash"]),
        ),
        V(
            "harmonics",
            P,
            f"Fourier harmonics N of K_m and epsilon, a whole number in [1, {hmax}]",
            "",
            float(min(4, hmax)),
        ),
        V(
            "initial_mesh_phase",
            P,
            "Mesh phase x at t = 0 (2 pi per mesh cycle; 0: pair 1 at the pitch point)",
            "rad",
            0.0,
        ),
        V("pinion_speed", I, "Speed of the pinion shaft w_p, positive driving", "rad/s"),
        V("gear_speed", I, "Speed of the gear shaft w_g, positive in the driven direction", "rad/s"),
        V(
            "load_torque",
            I,
            "Pinion torque T the stiffness table is read at and the static start deflects under "
            "(connect the driving torque, or keep the nominal)",
            "N.m",
            float(tables["nominal_torque"]),
        ),
        V("pinion_torque", O, "Torque the mesh puts on the pinion shaft, -R_bp F (it resists a driving pinion)", "N.m"),
        V("gear_torque", O, "Torque the mesh puts on the gear shaft, R_bg F", "N.m"),
        V(
            "mesh_force",
            O,
            "Mesh force along the line of action, F = K_m N(q - epsilon) + c (dq/dt - d epsilon/dt)",
            "N",
        ),
        V("dte", O, "Dynamic transmission error q = R_bp theta_p - R_bg theta_g, a state", "m"),
        V("dte_rate", O, "dq/dt = R_bp w_p - R_bg w_g", "m/s"),
        V("mesh_stiffness", O, "Mesh stiffness K_m(x) at the load torque", "N/m"),
        V("mesh_phase", O, "Mesh phase x = initial_mesh_phase + z_g theta_g, reduced to [0, 2 pi)", "rad"),
        V("gear_angle", O, "Gear shaft angle theta_g since t = 0 (z_g theta_g / 2 pi mesh cycles), a state", "rad"),
        V("contact_state", O, "1 drive-flank contact, 0 teeth apart, -1 back-flank contact", ""),
        V("unloaded_transmission_error", O, "Unloaded transmission error epsilon(x) at the load torque", "m"),
        V("der(dte)", L, "Rate of the DTE state, R_bp w_p - R_bg w_g", "m/s"),
        V("der(gear_angle)", L, "Rate of the gear angle state, w_g", "rad/s"),
    )


def coupling_tables(tables: dict) -> dict:
    """What the coupling FMU embeds: the torque grid, the ETC rows (K0, K_n cos, K_n sin, e_0, e_n cos,
    e_n sin for n = 1..harmonics), the pair's constants and the variables (name, causality,
    description with unit, start)."""
    etc = tables["etc"]
    variables = coupling_variables(tables)
    rows = [
        [etc["mean"][i], *etc["cos"][i], *etc["sin"][i], etc["ute_mean"][i], *etc["ute_cos"][i], *etc["ute_sin"][i]]
        for i in range(len(tables["torque"]))
    ]
    return {
        "pair": tables["pair"],
        "torque": [float(t) for t in tables["torque"]],
        "rows": [[float(v) for v in row] for row in rows],
        "harmonics": int(tables["harmonics"]),
        "base_radius_pinion": float(tables["base_radius_pinion"]),
        "base_radius_gear": float(tables["base_radius_gear"]),
        "teeth_gear": int(tables["teeth_gear"]),
        "equivalent_mass": float(tables["equivalent_mass"]),
        "backlash_max": 0.1 * float(tables["module"]),
        "variables": [[v.name, v.causality, f"{v.description} [{v.unit}]", float(v.start)] for v in variables],
        "units": {u: {k: str(e) for k, e in UNITS[u].items()} for u in sorted({v.unit for v in variables} - {""})},
        "dependencies": {k: list(v) for k, v in FEEDTHROUGH.items()},
    }


def _tables_header(data: dict) -> str:
    rows = ",\n    ".join("{" + ", ".join(repr(v) for v in row) + "}" for row in data["rows"])
    return "\n".join(
        [
            f"/* coupling_tables.h - generated by gear_fmu.export.coupling_export for pair {data['pair']}; do not edit. */",
            "#ifndef COUPLING_TABLES_H",
            "#define COUPLING_TABLES_H",
            f"#define CT_TORQUES {len(data['torque'])}",
            f"#define CT_HARMONICS {data['harmonics']}",
            f"#define CT_BASE_PINION {data['base_radius_pinion']!r}",
            f"#define CT_BASE_GEAR {data['base_radius_gear']!r}",
            f"#define CT_TEETH_GEAR {float(data['teeth_gear'])!r}",
            f"#define CT_EQUIVALENT_MASS {data['equivalent_mass']!r}",
            f"#define CT_BACKLASH_MAX {data['backlash_max']!r}",
            "static const double CT_GRID[CT_TORQUES] = {" + ", ".join(repr(t) for t in data["torque"]) + "};",
            "static const double CT_ROWS[CT_TORQUES][4 * CT_HARMONICS + 2] = {\n    " + rows + "\n};",
            "#endif",
            "",
        ]
    )


def source_digest() -> str:
    """SHA-256 of what a coupling FMU is made of besides its tables: the slave template, this
    exporter, the companions' exporter and instance, coupling.c, and what every Python companion
    carries (``python_support_digest``)."""
    h = hashlib.sha256()
    files = [
        ("gear_fmu.companions", "coupling.py"),
        ("gear_fmu.export", "coupling_export.py"),
        ("gear_fmu.export", "companion_export.py"),
    ]
    files += [("gear_fmu.native", f) for f in sorted((*COMMON_SOURCES, "coupling.c"))]
    for package, name in files:
        h.update(name.encode() + b"\0" + resources.files(package).joinpath(name).read_bytes())
    h.update(python_support_digest().encode())
    return h.hexdigest()


def _units() -> tuple[str, ...]:
    return ("companion.c", "gm_state.c", "coupling.c", "fmi2Functions.c")


def _native_sources(data: dict, model: str, token: str) -> dict[str, bytes]:
    from gear_fmu.export.native_export import standard_header

    native = resources.files("gear_fmu.native")
    files = {f: native.joinpath(f).read_bytes() for f in (*COMMON_SOURCES, "coupling.c")}
    variables = coupling_variables_from(data)
    files["config.h"] = config_header("coupling", model, variables, COUPLING_STATES, token).encode()
    files["coupling_tables.h"] = _tables_header(data).encode()
    for header in ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"):
        files[header] = standard_header(header)
    return files


def coupling_variables_from(data: dict) -> tuple[CompanionVariable, ...]:
    """The variables of ``coupling_tables`` data, as CompanionVariables (the unit back out of the text)."""
    out = []
    for name, causality, text, start in data["variables"]:
        description, unit = text.rsplit(" [", 1)
        out.append(CompanionVariable(name, causality, description, unit[:-1], float(start)))
    return tuple(out)


def _described_tables(tables: dict, runtime: str) -> bytes:
    """``resources/<model>_tables.json``: the tables as a mesh FMU carries them, with the layout and
    the runtime, for ``gear_fmu.fmu_info`` (the FMU itself reads its literal or its header)."""
    return json.dumps({**tables, "ports": "coupling", "runtime": runtime}, sort_keys=True).encode()


def _python_script(data: dict, model: str) -> str:
    template = resources.files("gear_fmu").joinpath("companions", "coupling.py").read_text(encoding="utf-8")
    table_line = "TABLES: dict = {}  # @coupling-tables: the pair's, written by gear_fmu.export.coupling_export"
    class_line = "class GearCoupling(FiniteOutputs, Fmi2Slave):  # @coupling-class"
    if table_line not in template or class_line not in template:
        raise RuntimeError("gear_fmu/companions/coupling.py has lost its @coupling markers")
    text = template.replace(table_line, "TABLES: dict = " + json.dumps(data, separators=(",", ":")))
    return text.replace(class_line, f"class {model}(FiniteOutputs, Fmi2Slave):")


def build_coupling_fmu(
    tables: dict, model: str, output: str | Path, runtime: str = "python", platforms=None
) -> tuple[Path, str]:
    """Write the coupling FMU of ``tables`` (``fmu_tables``) to ``output``: the PythonFMU slave
    (``runtime="python"``) or the native one (FMI 2.0 co-simulation and Model Exchange, binaries for
    ``platforms`` as in ``gear_fmu.export.platforms.parse_platforms``), its model identifier ``model``.
    Returns the path and, for the Python runtime, what its binaries/linux64 holds (the launcher's note)."""
    data = coupling_tables(tables)
    output = Path(output)
    if runtime == "native":
        from gear_fmu.export.native_export import _zip, compile_binaries
        from gear_fmu.export.platforms import parse_platforms

        digest = hashlib.sha256(json.dumps(data, sort_keys=True).encode() + source_digest().encode()).hexdigest()
        token = str(uuid.uuid5(uuid.NAMESPACE_URL, f"gear-fmu:coupling:{digest}"))
        sources = _native_sources(data, model, token)
        variables = coupling_variables_from(data)
        description = f"gear-fmu mesh of pair {tables['pair']} in the coupling layout (native runtime)"
        members = {
            "modelDescription.xml": model_description(
                model, variables, COUPLING_STATES, token, description, _units(), FEEDTHROUGH
            )
        }
        members[f"resources/{model}_tables.json"] = _described_tables(tables, "native")
        members.update({f"sources/{f}": blob for f, blob in sources.items()})
        binaries = compile_binaries(sources, _units(), parse_platforms(platforms, 2), 2, model)
        members.update({f"binaries/{f}": blob for f, blob in binaries.items()})
        _zip(members, output)
        return output, ""
    if runtime != "python":
        raise ValueError(f"--runtime must be python or native (got {runtime!r})")
    # gear-fmu info reads the tables file; the slave has its literal
    described = {f"{model}_tables.json": _described_tables(tables, "python")}
    launcher = build_python_companion(model, _python_script(data, model), output, described)
    return output, launcher
