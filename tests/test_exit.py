"""Python host processes that load the PythonFMU FMU exit normally: no abort, at exit included.

PythonFMU 0.7.0's library frees its interpreter state in a C++ static destructor and then writes
into it from its library destructor; before the slave's exit hook (runtime/slave.py,
``hold_library_until_exit``) about one exit in eight aborted here ("corrupted double-linked list",
exit status 134). Each case runs fresh processes (tests/exit_child.py) and counts abnormal exits;
``benchmarks/stress_exit.py`` runs 500.
"""

import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # pytest -m 'not slow' leaves it out (README)


CHILD = Path(__file__).with_name("exit_child.py")


def abnormal_exits(variant: str, paths: list, runs: int) -> list[tuple[int, str]]:
    """Run ``runs`` fresh host processes, two at a time; the (status, stderr tail) of each failure."""

    def one(_):
        done = subprocess.run([sys.executable, str(CHILD), variant, *map(str, paths)], capture_output=True, text=True,
                              timeout=300)
        ok = done.returncode == 0 and done.stdout.strip() == "ok"
        return None if ok else (done.returncode, done.stderr[-300:])

    with ThreadPoolExecutor(max_workers=2) as pool:
        return [r for r in pool.map(one, range(runs)) if r is not None]


def test_50_processes_load_step_and_exit_normally(fmus):
    assert abnormal_exits("plain", [fmus["B-1.37"].path], 50) == []


def test_early_unload_by_the_host_is_safe(fmus):
    """fmpy unloads the library (dlclose) before the exit: the hook's own handle keeps it loaded."""
    assert abnormal_exits("unload", [fmus["B-1.37"].path], 10) == []


def test_several_fmus_in_one_process_exit_normally(fmus):
    assert abnormal_exits("several", [fmus["B-1.37"].path, fmus["B-1.77"].path], 10) == []


def test_invalid_parameter_then_a_new_instance_runs_and_the_process_exits(fmus):
    """Refused at initialisation without fmi2Fatal, so no double release: a new instance runs 1000 steps."""
    assert abnormal_exits("refused", [fmus["B-1.37"].path], 5) == []
