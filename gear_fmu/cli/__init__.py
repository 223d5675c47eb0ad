"""The ``gear-fmu`` command line: it parses, checks and dispatches; the work lives in the library.

JSON output is a stable contract in SI units. Every bad input gets one line on stderr,
``gear-fmu: error: ...``, and exit status 2, before any long computation where it can be checked
up front; a warning is one line, ``gear-fmu: warning: ...``. No traceback is ever shown.
"""

from gear_fmu.cli.app import build_parser, build_script_main, main

__all__ = ["main", "build_parser", "build_script_main"]
