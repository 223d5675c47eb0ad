"""The C compiler that builds native binaries, and the errors of a build that cannot be made.

The lowest floor of the exporters: :mod:`gear_fmu.export.platforms`, :mod:`gear_fmu.export.native_export` and
:mod:`gear_fmu.export.launcher` all need to find a compiler and to say why a binary could not be built.
"""

from __future__ import annotations

import os
import shutil

__all__ = ["NativeBuildError", "CompilerNotFoundError", "find_compiler"]


class NativeBuildError(RuntimeError):
    """The native binary could not be built (no compiler, or the compiler failed)."""


class CompilerNotFoundError(NativeBuildError):
    """No C compiler to build the native binary with."""


def find_compiler() -> str | None:
    """The C compiler to use: $CC, else the first of cc, gcc, clang on PATH; None when there is none."""
    candidates = [os.environ["CC"]] if os.environ.get("CC") else ["cc", "gcc", "clang"]
    for name in candidates:
        path = shutil.which(name)
        if path:
            return path
    return None
