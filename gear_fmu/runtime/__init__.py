"""Run-time code copied into every FMU: the integrator kernel and the PythonFMU slave template."""
