"""The large campaign of random FMI 2.0 and 3.0 call sequences against the native FMU (the README's figures).

    python benchmarks/fuzz_calls.py [--sequences 20000] [--seed 1] [--no-sanitizers]

Ten kinds: the one-cycle and the hunting-period B-1.37 (a crack and a pitch error), native FMI 2.0
and 3.0, each in co-simulation and in Model Exchange, each its own process of
tests/c_host/call_fuzz.c (call_fuzz3.c for FMI 3.0) compiled with the FMU's sources under
AddressSanitizer and UndefinedBehaviorSanitizer (float-cast-overflow included); and the Python
runtime's co-simulation FMU of both, through its launcher (call_fuzz.c with dl_forward.c, plain). A run fails on the first crash, undefined behaviour, hang (10 minutes) or value returned
with fmi2OK that is not finite; the seed reproduces it. It prints the sequences, calls and OK
calls of each kind, the rate, and the totals.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from test_call_fuzz import compile_fuzzer, compile_python_fuzzer, run_fuzzer  # noqa: E402
from test_state_fuzz import FUZZED  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sequences", type=int, default=20_000, help="sequences per kind (default 20000)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--no-sanitizers", action="store_true", help="plain -O1 builds (about 5x faster)")
    args = ap.parse_args(argv)
    totals = [0, 0, 0]
    with tempfile.TemporaryDirectory() as tmp:
        for name, version in ((n, v) for n in sorted(FUZZED) for v in (2, 3)):
            overrides, torques = FUZZED[name]
            folder = Path(tmp) / f"{name}-fmi{version}"
            folder.mkdir()
            exe, variables, sanitized = compile_fuzzer(folder, overrides, torques, not args.no_sanitizers, version)
            for interface in ("cs", "me"):
                started = time.perf_counter()
                sequences, calls, ok = run_fuzzer(exe, variables, args.sequences, args.seed, interface, timeout=3600)
                seconds = time.perf_counter() - started
                totals = [totals[0] + sequences, totals[1] + calls, totals[2] + ok]
                print(f"{name:9s} FMI {version}.0 {interface}: {sequences} sequences, {calls} calls ({ok} OK), "
                      f"{'sanitized' if sanitized else 'plain'}, {seconds:.1f} s, {calls / seconds / 1e3:.0f} k calls/s: "
                      "0 crashes, 0 non-finite OK")
        for name in sorted(FUZZED):  # the Python runtime: its launcher in a C host, co-simulation
            folder = Path(tmp) / f"{name}-python"
            folder.mkdir()
            exe, variables, env = compile_python_fuzzer(folder, *FUZZED[name])
            started = time.perf_counter()
            sequences, calls, ok = run_fuzzer(exe, variables, args.sequences, args.seed, "cs", timeout=3600, env=env)
            seconds = time.perf_counter() - started
            totals = [totals[0] + sequences, totals[1] + calls, totals[2] + ok]
            print(f"{name:9s} Python  cs: {sequences} sequences, {calls} calls ({ok} OK), plain, {seconds:.1f} s, "
                  f"{calls / seconds / 1e3:.0f} k calls/s: 0 crashes, 0 non-finite OK")
    print(f"total: {totals[0]} sequences, {totals[1]} calls ({totals[2]} OK), no violation")
    return 0


if __name__ == "__main__":
    sys.exit(main())
