"""gear-fmu: the spur-gear mesh of Zheng et al. (2022) as an FMI 2.0 / 3.0 co-simulation FMU."""

__version__ = "0.1.0"
