"""The files of the native runtime (``gear_fmu/native/``) and the flags every build compiles them with.

One model, split by job into translation units (``gm_internal.h`` names each one's job), the thin
wrapper of each FMI version, the standard's headers, and the kernel library the PythonFMU slave may
call instead of kernel.py.
"""

from __future__ import annotations

__all__ = [
    "GENERATION_TOOL",
    "MODEL_UNITS",
    "MODEL_HEADERS",
    "MODEL_SOURCES",
    "KERNEL_SOURCE",
    "KERNEL_UNITS",
    "WRAPPERS",
    "STANDARD_HEADERS",
    "SOURCES",
    "CFLAGS",
]

GENERATION_TOOL = "gear-fmu native exporter"
# The model's translation units (gearmesh.c the instance; gm_internal.h names each one's job) and its
# headers; the kernel library is kernel_abi.c over the kernel headers and the tables.
MODEL_UNITS = (
    "gearmesh.c",
    "gm_exchange.c",
    "gm_step.c",
    "gm_variables.c",
    "gm_validate.c",
    "gm_tables.c",
    "gm_state.c",
)
MODEL_HEADERS = (
    "gearmesh.h",
    "gm_model.h",
    "gm_names.h",
    "gm_internal.h",
    "gm_kernel.h",
    "gm_kernel_terms.h",
    "gm_tables.h",
)
MODEL_SOURCES = (*MODEL_UNITS, *MODEL_HEADERS)
KERNEL_SOURCE = "kernel_abi.c"  # the kernel alone, as a library for the PythonFMU slave
KERNEL_UNITS = (KERNEL_SOURCE, "gm_tables.c")
WRAPPERS = {2: "fmi2Functions.c", 3: "fmi3Functions.c"}
STANDARD_HEADERS = {
    2: ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
    3: ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h"),
}
SOURCES = {v: (*MODEL_UNITS, WRAPPERS[v]) for v in (2, 3)}  # the translation units
CFLAGS = (
    "-std=c99",
    "-O2",
    "-fPIC",
    "-shared",
    "-fvisibility=hidden",
    "-ffp-contract=off",
    "-Wall",
    "-Wextra",
    "-pedantic",
)
