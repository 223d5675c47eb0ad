"""The README's Quick start has exactly two commands, and CI runs its test command verbatim."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def quick_start_commands():
    text = (ROOT / "README.md").read_text()
    section = text.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    block = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
    return [line for line in block.splitlines() if line.strip()]


def test_quick_start_has_two_commands_and_ci_runs_the_test_one():
    main_job, tests = quick_start_commands()
    assert "gear-fmu sweep" in main_job and "--plot" in main_job
    install, test_command = (s.strip() for s in tests.split("&&"))
    assert install == "python3 -m pip install '.[test]'"
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert ci[-1] == test_command
    assert any("pip install --quiet '.[test]'" in line for line in ci)
