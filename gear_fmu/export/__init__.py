"""Building FMUs: from a pair's model to a .fmu file.

* ``build``: the tables from the model, the Python FMU (PythonFMU slave, ``gear_fmu/runtime``), and
  the one entry point ``build_fmu`` for both runtimes; ``table_format`` the tables' storage;
* ``variables``: the variables, units, ranges and dependencies both runtimes declare;
* ``native_export``: the native FMU (``gear_fmu/native``), FMI 2.0 and 3.0; ``companion_export`` the
  motor, shaft and load FMUs; ``launcher`` what lets the Python FMU load in any host;
* ``platforms`` and ``compiler``: the targets and their toolchains; ``cache`` and ``paths``: the
  FMU cache.
"""
