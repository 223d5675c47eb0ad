"""gear-fmu: the spur-gear mesh of Zheng et al. (2022) as an FMI 2.0 / 3.0 co-simulation FMU.

Its packages show the roles:

* ``export``: building FMUs (the tables, both runtimes' FMUs, the companions, platforms, the cache);
* ``runtime`` (the PythonFMU slave and its kernel), ``native`` (the C99 sources) and ``companions``:
  what runs inside an FMU;
* ``analysis``: driving one mesh FMU (sweeps, the frequency response, studies);
* ``systems``: systems of FMUs (one instance under fmpy, the masters, the Model Exchange host, SSP);
* at the top, the ``cli``, the ``plots`` and ``fmu_info``.

No module imports one that imports it back, and ``model`` (the physics) and ``runtime`` import
nothing above them (``tests/test_layout.py``).
"""

__version__ = "0.1.0"
