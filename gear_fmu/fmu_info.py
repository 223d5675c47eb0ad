"""Reading a gear-mesh FMU file: its embedded tables and a summary of what it is (``gear-fmu info``)."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

__all__ = ["NotAnFmuError", "tables_from_fmu", "describe_fmu"]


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
        return json.loads(text)
    except (ValueError, UnicodeDecodeError) as exc:
        raise NotAnFmuError(f"{path}: its tables are damaged ({exc})") from None


def describe_fmu(path) -> dict:
    """What a gear-mesh FMU is: pair, runtime, FMI version, torque range, and its variables.

    Returns a JSON-serialisable dict with keys ``path``, ``pair``, ``model_name``, ``runtime``,
    ``fmi_version``, ``generation_tool``, ``torque_range`` [N m], ``torque_points``, ``teeth``
    (pinion, gear), ``equivalent_mass`` [kg], and ``parameters``, ``inputs``, ``outputs`` (each a
    list of {name, type, unit, start, min, max, description}).
    """
    from fmpy import read_model_description

    tables = tables_from_fmu(path)
    md = read_model_description(str(path))
    groups = {"parameter": [], "input": [], "output": []}
    for v in md.modelVariables:
        if v.causality in groups:
            groups[v.causality].append({
                "name": v.name, "type": v.type, "unit": v.unit or (v.declaredType.unit if v.declaredType else None),
                "start": v.start, "min": v.min, "max": v.max, "description": v.description,
            })
    return {
        "path": str(path),
        "pair": tables["pair"],
        "model_name": md.coSimulation.modelIdentifier,
        "runtime": tables.get("runtime", "python"),
        "fmi_version": md.fmiVersion,
        "generation_tool": md.generationTool,
        "torque_range": [tables["torque"][0], tables["torque"][-1]],
        "torque_points": len(tables["torque"]),
        "teeth": [tables["teeth_pinion"], tables["teeth_gear"]],
        "equivalent_mass": tables["equivalent_mass"],
        "parameters": groups["parameter"],
        "inputs": groups["input"],
        "outputs": groups["output"],
    }
