"""gear-fmu: the spur-gear mesh of Zheng et al. (2022) as an FMI 2.0 / 3.0 co-simulation FMU.

Three kinds of module live here:

* building FMUs: ``build``, ``native_export``, ``companion_export``, ``launcher``, ``variables``,
  ``table_format``, ``cache``, ``paths``, ``fmu_info``, ``platforms``, ``compiler``;
* running inside one: ``runtime`` (the PythonFMU slave and its kernel), ``native`` (the C99
  sources), ``companions``;
* driving FMUs: ``host``, ``steppers``, ``sweep``, ``harmonics``, ``study``, ``system_spec``,
  ``system``, ``me_host``, ``systems``, ``ssp``, ``plots`` and the ``cli``.

No module imports one that imports it back, and ``model`` (the physics) and ``runtime`` import
nothing above them (``tests/test_layout.py``).
"""

__version__ = "0.1.0"
