"""The tables' storage format: the JSON part of FMU tables, and the knots kept apart from it.

Below both exporters: :mod:`gear_fmu.export.build` writes the Python runtime's ``tables.json`` (and a
hunting FMU's knots as a binary resource), and :mod:`gear_fmu.export.native_export` compiles the JSON part
into the native tables.
"""

from __future__ import annotations

import numpy as np

__all__ = ["json_tables"]


def json_tables(tables: dict) -> tuple[dict, np.ndarray | None]:
    """The JSON part of FMU tables, and a hunting FMU's knots as one array (2, torques, M L, 5), ETC
    first, or None: the knots go into a binary resource (``hunting_file``) instead of the JSON."""
    hunting = tables.get("hunting")
    if hunting is None or "etc" not in hunting:  # none, or the JSON part already (a native FMU's)
        return tables, None
    knots = np.stack([np.asarray(hunting["etc"], dtype=float), np.asarray(hunting["no_etc"], dtype=float)])
    meta = {
        "cycles": int(hunting["cycles"]),
        "knots_per_cycle": int(hunting["knots_per_cycle"]),
        "loose_without_etc": int(hunting.get("loose_without_etc", 0)),
    }
    return dict(tables, hunting=meta), knots
