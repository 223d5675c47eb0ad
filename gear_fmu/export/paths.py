"""Where gear-fmu keeps what it builds: the cache folder.

The lowest floor: the FMU cache (:mod:`gear_fmu.export.cache`), the cross-compilers' downloads
(:mod:`gear_fmu.export.platforms`) and the systems' FMUs (:mod:`gear_fmu.systems.library`) all live under it.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["cache_dir"]


def cache_dir() -> Path:
    """Where built FMUs are cached: $GEAR_FMU_CACHE, else ~/.cache/gear-fmu."""
    base = os.environ.get("GEAR_FMU_CACHE")
    return Path(base) if base else Path.home() / ".cache" / "gear-fmu"
