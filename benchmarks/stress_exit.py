"""Exit stress test: N fresh Python host processes load the PythonFMU gear-mesh FMU, step and exit.

    python benchmarks/stress_exit.py [--runs 500] [--variant plain|unload|several|refused|all]

Counts abnormal exits (any non-zero status, e.g. 134 for an abort) per variant of
tests/exit_child.py, two processes at a time. Before the slave's exit hook, about one exit in
eight aborted on this machine; the expected count now is 0.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from test_exit import abnormal_exits  # noqa: E402

from gear_fmu.export.build import build_fmu  # noqa: E402
from model import load_pair  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=500, help="processes per variant (default 500)")
    ap.add_argument("--variant", choices=["plain", "unload", "several", "refused", "all"], default="plain")
    args = ap.parse_args(argv)
    variants = ["plain", "unload", "several", "refused"] if args.variant == "all" else [args.variant]
    with tempfile.TemporaryDirectory() as tmp:
        paths = [build_fmu(load_pair(name), Path(tmp) / f"{name}.fmu").path for name in ("B-1.37", "B-1.77")]
        total = 0
        for variant in variants:
            started = time.perf_counter()
            failures = abnormal_exits(variant, paths if variant == "several" else paths[:1], args.runs)
            total += len(failures)
            print(f"{variant:8s} {len(failures)} abnormal exits of {args.runs} processes "
                  f"({time.perf_counter() - started:.0f} s)")
            for status, tail in failures[:5]:
                print(f"   status {status}: {tail.strip().splitlines()[-1] if tail.strip() else ''}")
    return 1 if total else 0


if __name__ == "__main__":
    sys.exit(main())
