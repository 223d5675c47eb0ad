"""Systems of FMUs: one instance under fmpy (``host``), a system's description (``system_spec``), its
co-simulation masters (``system``: fmpy and libcosim) and Model Exchange host (``me_host``), SSP
archives (``ssp``), and the built-in systems around a pair (``library``: the drivetrain and the
two-stage reducer)."""
