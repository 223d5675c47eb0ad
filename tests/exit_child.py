"""One host process for the exit tests: load gear-mesh FMUs, step them, exit normally.

    python tests/exit_child.py VARIANT FMU [FMU ...]

VARIANT is one of
  plain     one instance, 200 steps, freed, then a normal interpreter exit;
  unload    the same, then fmpy unloads the FMU's library (dlclose) before the exit;
  several   one instance of every FMU given (different pairs), stepped side by side;
  refused   an invalid parameter (refused at initialisation), the instance freed, a new one
            stepped 1000 times.
It prints "ok" and returns 0; any abort at exit shows as a non-zero exit status of the process.
"""

import math
import sys

from gear_fmu.systems.host import FMUInitializationError, MeshFMU

SPEED = {"gear_speed": 2 * math.pi * 2650 / 50}


def main(variant: str, paths: list[str]) -> None:
    if variant == "plain":
        with MeshFMU(paths[0], parameters=SPEED) as fmu:
            for _ in range(200):
                fmu.step(1e-4)
    elif variant == "unload":
        fmu = MeshFMU(paths[0], parameters=SPEED)
        for _ in range(200):
            fmu.step(1e-4)
        raw = fmu.raw
        fmu.close()
        raw.freeLibrary()  # the host unloads the FMU early
        with MeshFMU(paths[0], parameters=SPEED) as again:  # and loads it again
            again.step(1e-4)
    elif variant == "several":
        fmus = [MeshFMU(p, f"mesh{i}", parameters=SPEED) for i, p in enumerate(paths)]
        for _ in range(200):
            for fmu in fmus:
                fmu.step(1e-4)
        for fmu in fmus:
            fmu.close()
    elif variant == "refused":
        try:
            MeshFMU(paths[0], parameters={"half_backlash": -1.0})
        except FMUInitializationError:
            pass
        else:
            raise SystemExit("the invalid parameter was not refused")
        with MeshFMU(paths[0], parameters=SPEED) as fmu:
            for _ in range(1000):
                fmu.step(1e-5)
    else:
        raise SystemExit(f"unknown variant {variant!r}")
    print("ok", flush=True)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
