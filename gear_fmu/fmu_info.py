"""Reading a gear-mesh FMU file: its embedded tables and a summary of what it is (``gear-fmu info``)."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

__all__ = ["mean_stiffness_phase", "NotAnFmuError", "tables_from_fmu", "describe_fmu", "input_derivative_order"]


class NotAnFmuError(ValueError):
    """The file is not a readable gear-fmu FMU; the message says why."""


def tables_from_fmu(path) -> dict:
    """The coefficient tables embedded in a gear-mesh FMU (``resources/*_tables.json``)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"FMU not found: {path}")
    try:
        with zipfile.ZipFile(path) as z:
            names = [n for n in z.namelist() if n.startswith("resources/") and n.endswith("_tables.json")]
            text = z.read(names[0]) if len(names) == 1 else None
    except (zipfile.BadZipFile, EOFError, OSError) as exc:
        raise NotAnFmuError(f"{path} is not a readable FMU: not a zip archive, or a truncated one ({exc})") from None
    if text is None:
        raise NotAnFmuError(f"{path} is not a gear-fmu FMU (no resources/*_tables.json)")
    try:
        tables = json.loads(text)
    except (ValueError, UnicodeDecodeError) as exc:
        raise NotAnFmuError(f"{path}: its tables are damaged ({exc})") from None
    hunting = tables.get("hunting") if isinstance(tables, dict) else None
    if isinstance(hunting, dict) and "file" in hunting:  # a Python hunting-period FMU: its knots too
        tables["hunting"] = dict(hunting, **_knots_from_fmu(path, hunting["file"]))
    return tables


def _knots_from_fmu(path: Path, name: str) -> dict:
    """{"etc": array, "no_etc": array} from a Python hunting-period FMU's ``resources/<name>``."""
    import io

    import numpy as np

    try:
        with zipfile.ZipFile(path) as z:
            knots = np.load(io.BytesIO(z.read(f"resources/{name}")), allow_pickle=False)
    except (KeyError, ValueError, OSError, EOFError) as exc:
        raise NotAnFmuError(f"{path}: its hunting tables resources/{name} are missing or damaged ({exc})") from None
    if knots.ndim != 4 or knots.shape[0] != 2 or knots.shape[3] != 5:
        raise NotAnFmuError(
            f"{path}: its hunting tables resources/{name} have the shape {knots.shape}, not (2, T, J, 5)"
        )
    return {"etc": knots[0], "no_etc": knots[1]}


def describe_fmu(path) -> dict:
    """What a gear-mesh FMU is: pair, runtime, FMI version, torque range, and its variables.

    Returns a JSON-serialisable dict with keys ``path``, ``pair``, ``model_name``, ``runtime``,
    ``fmi_version``, ``generation_tool``, ``ports`` (the layout: ``torque``, or ``coupling`` with both shaft speeds in and
    both mesh torques out), ``binaries`` (the ``binaries/`` folders: the platforms the
    FMU runs on), ``kernel_platforms`` (a Python FMU's compiled kernel libraries, by FMI 3.0
    platform tuple; elsewhere its slave runs kernel.py, with numba or interpreted), ``interfaces``
    (ModelExchange and/or CoSimulation), ``input_derivatives`` (whether co-simulation takes input
    derivatives) and ``input_derivative_order`` (their highest order), ``torque_range`` [N m],
    ``torque_points``, ``teeth`` (pinion, gear), ``equivalent_mass`` [kg], ``hunting_cycles`` (the
    mesh cycles a hunting-period FMU's tables span, 1 for one cycle), and ``parameters``,
    ``inputs``, ``outputs`` and ``constants`` (the pair's fixed values a connected model needs:
    inertias, mass, the table's range; each a list of {name, type, unit, start, min, max,
    description}).
    """
    import zipfile

    from fmpy import read_model_description

    tables = tables_from_fmu(path)
    with zipfile.ZipFile(path) as z:
        binaries = sorted({n.split("/")[1] for n in z.namelist() if n.startswith("binaries/") and n.count("/") >= 2})
        kernels = sorted(
            {n.split("/")[2] for n in z.namelist() if n.startswith("resources/kernels/") and n.count("/") >= 3}
        )
    md = read_model_description(str(path))
    groups: dict[str, list[dict]] = {"parameter": [], "input": [], "output": [], "constant": []}
    for v in md.modelVariables:
        group = "constant" if v.variability == "constant" and v.causality in ("local", "output") else v.causality
        if group in groups:
            groups[group].append(
                {
                    "name": v.name,
                    "type": v.type,
                    "unit": v.unit or (v.declaredType.unit if v.declaredType else None),
                    "start": v.start,
                    "min": v.min,
                    "max": v.max,
                    "description": v.description,
                }
            )
    return {
        "path": str(path),
        "pair": tables["pair"],
        "model_name": md.coSimulation.modelIdentifier,
        "runtime": tables.get("runtime", "python"),
        "ports": tables.get("ports", "torque"),
        "fmi_version": md.fmiVersion,
        "generation_tool": md.generationTool,
        "binaries": binaries,
        "kernel_platforms": kernels,
        "interfaces": [
            name
            for name, offered in (("ModelExchange", md.modelExchange), ("CoSimulation", md.coSimulation))
            if offered is not None
        ],
        "input_derivatives": bool(md.coSimulation.canInterpolateInputs),
        "input_derivative_order": input_derivative_order(path),
        "torque_range": [tables["torque"][0], tables["torque"][-1]],
        "torque_points": len(tables["torque"]),
        "teeth": [tables["teeth_pinion"], tables["teeth_gear"]],
        "equivalent_mass": tables["equivalent_mass"],
        "hunting_cycles": int(tables["hunting"]["cycles"]) if "hunting" in tables else 1,
        "parameters": groups["parameter"],
        "inputs": groups["input"],
        "outputs": groups["output"],
        "constants": groups["constant"],
    }


def mean_stiffness_phase(fmu, torque: float, harmonics: int = 4, etc: bool = True) -> tuple[float, float]:
    """(K0 [N/m], a mesh phase x0 [rad] where K_m(x0) = K0) of an FMU's table at |T| = ``torque``.

    With the mesh phase held there (a ring-down at standstill), the FMU's stiffness is its mean:
    the lumped models that use K0 then apply without the waveform's ripple. ``harmonics`` is the
    FMU's parameter of that name (4 by default); the table is interpolated linearly in |T| like the
    FMU does.
    """
    import numpy as np

    tables = tables_from_fmu(fmu)
    grid = np.asarray(tables["torque"], dtype=float)
    t = tables["etc" if etc else "no_etc"]
    value = abs(float(torque))
    k0 = float(np.interp(value, grid, t["mean"]))
    cos = np.array([np.interp(value, grid, col) for col in np.asarray(t["cos"]).T])[:harmonics]
    sin = np.array([np.interp(value, grid, col) for col in np.asarray(t["sin"]).T])[:harmonics]
    n = np.arange(1, harmonics + 1)
    x = np.linspace(0.0, 2.0 * np.pi, 4001)
    ripple = cos @ np.cos(np.outer(n, x)) + sin @ np.sin(np.outer(n, x))
    i = int(np.nonzero(np.sign(ripple[:-1]) != np.sign(ripple[1:]))[0][0])
    x0 = x[i] - ripple[i] * (x[i + 1] - x[i]) / (ripple[i + 1] - ripple[i])
    return k0, float(x0)


def input_derivative_order(path: str | Path) -> int:
    """The highest order of input derivative an FMI 2.0 co-simulation FMU takes: 0 without
    ``canInterpolateInputs``, else the ``maxOrder`` of its gear-fmu tool annotation
    (``<VendorAnnotations><Tool name="gear-fmu"><InputDerivatives maxOrder="2"/>``), or 1 when it has
    none (FMI 2.0 itself declares no order)."""
    from xml.etree import ElementTree

    with zipfile.ZipFile(path) as archive:
        root = ElementTree.fromstring(archive.read("modelDescription.xml"))
    cosim = root.find("CoSimulation")
    if root.get("fmiVersion") != "2.0" or cosim is None or cosim.get("canInterpolateInputs") not in ("true", "1"):
        return 0
    annotation = root.find("VendorAnnotations/Tool[@name='gear-fmu']/InputDerivatives")
    try:
        return max(1, int(annotation.get("maxOrder", "1"))) if annotation is not None else 1
    except ValueError:
        return 1
