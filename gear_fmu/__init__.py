"""gear-fmu: the spur-gear mesh of Zheng et al. (2022) as an FMI 2.0 / 3.0 co-simulation FMU.

Three kinds of module live here:

* building FMUs: ``build``, ``native_export``, ``companion_export``, ``variables``, ``cache``,
  ``fmu_info``, ``platforms``;
* running inside one: ``runtime`` (the PythonFMU slave and its kernel), ``native`` (the C99
  sources), ``companions``;
* driving FMUs: ``host``, ``steppers``, ``sweep``, ``harmonics``, ``study``, ``system``, ``systems``,
  ``ssp``, ``plots`` and the ``cli``.
"""

__version__ = "0.1.0"
