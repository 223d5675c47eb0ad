"""The README's Quick start has exactly two commands, and CI runs its test command verbatim."""

import re
from pathlib import Path

import pytest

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


@pytest.mark.slow
def test_the_python_api_block_runs(tmp_path, monkeypatch):
    """The README's Python API block, as written, in a scratch folder (its out/ paths land there).
    Its platforms="all" line needs the cross toolchains; without them it is left out, and said so."""
    from gear_fmu.platforms import PLATFORMS, ToolchainMissingError, require_toolchains

    text = (ROOT / "README.md").read_text()
    section = text.split("## Python API", 1)[1].split("\n## ", 1)[0]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    try:
        require_toolchains(PLATFORMS)
    except ToolchainMissingError:
        block = "\n".join(line for line in block.splitlines() if 'platforms="all"' not in line)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("GEAR_FMU_CACHE", str(tmp_path / "cache"))
    namespace = {}
    exec(compile(block, "README.md (Python API)", "exec"), namespace)
    assert namespace["sweep"].up.arms.size == 300 and (tmp_path / "out" / "drivetrain.ssp").is_file()
    assert namespace["native_system"].component("motor").fmu.name.startswith("motor-native")
    assert len(namespace["results"]) == 6 and (tmp_path / "out" / "contour.png").is_file()
