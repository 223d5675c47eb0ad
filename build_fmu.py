#!/usr/bin/env python3
"""Build the gear-mesh FMU of a spur pair: ``python build_fmu.py B-1.37 -o out/B-1.37.fmu``."""

import sys

from gear_fmu.build import main

if __name__ == "__main__":
    sys.exit(main())
