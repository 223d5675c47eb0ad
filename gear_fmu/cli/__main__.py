"""``python -m gear_fmu.cli``: the ``gear-fmu`` command."""

import sys

from gear_fmu.cli.app import main

sys.exit(main())
