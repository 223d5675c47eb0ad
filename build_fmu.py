#!/usr/bin/env python3
"""Build the gear-mesh FMU of a spur pair: ``python build_fmu.py B-1.37 -o out/B-1.37.fmu``.

The same as ``gear-fmu build``; ``--runtime native`` builds the C runtime, ``--fmi 3`` FMI 3.0.
"""

import sys

from gear_fmu.cli import build_script_main

if __name__ == "__main__":
    sys.exit(build_script_main())
