"""The README's Quick start has exactly two commands, and CI runs its test command verbatim; every
code block of the README and of the documentation site's pages (docs/**/*.md) is run by a test."""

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
    from gear_fmu.export.platforms import PLATFORMS, ToolchainMissingError, require_toolchains

    (block,) = [code for title, lang, code in _code_blocks() if title == "Python API" and lang == "python"]
    try:
        require_toolchains(PLATFORMS)
    except ToolchainMissingError:
        block = "\n".join(line for line in block.splitlines() if 'platforms="all"' not in line)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("GEAR_FMU_CACHE", str(tmp_path / "cache"))
    namespace = {}
    exec(compile(block, "docs/guide/python-api.md", "exec"), namespace)
    assert namespace["sweep"].up.arms.size == 300 and (tmp_path / "out" / "drivetrain.ssp").is_file()
    assert namespace["native_system"].component("motor").fmu.name.startswith("motor-native")
    assert len(namespace["results"]) == 6 and (tmp_path / "out" / "contour.png").is_file()


def _code_blocks() -> list[tuple[str, str, str]]:
    """(section, language, code) of every fenced block in the README (its "## " sections) and in the
    site's pages (each page's "# " title: the README section it was before)."""
    out = []
    text = (ROOT / "README.md").read_text()
    for section in text.split("\n## ")[1:]:
        title = section.split("\n", 1)[0]
        out += [(title, lang, code) for lang, code in re.findall(r"```(\w*)\n(.*?)```", section, re.S)]
    for page in sorted((ROOT / "docs").rglob("*.md")):
        if "img" in page.relative_to(ROOT / "docs").parts:
            continue  # the figures' notes, not a page
        body = page.read_text()
        title = re.search(r"^# (.+)$", body, re.M).group(1)
        for lang, code in re.findall(r"```([\w{}-]*)[^\n]*\n(.*?)```", body, re.S):
            if not lang.startswith("{"):  # a MyST directive (toctree, include, eval-rst), not code
                out.append((title, lang, code))
    return out


def test_every_readme_code_block_is_run_by_a_test():
    """A new block must get its test here: the known blocks are the Quick start (test_readme,
    .ci/run), the Python API block, the build commands and the Model Exchange example of "Use the FMU
    in other tools", the pair file and its commands, and the site's build command (tests/test_docs.py)."""
    known = {("Quick start", "sh"), ("Python API", "python"), ("Use the FMU in other tools", "sh"),
             ("Use the FMU in other tools", "python"), (OWN_GEARS, "sh"), (OWN_GEARS, "toml"),
             ("Documentation", "text"), ("Install and the first FMU", "text")}
    blocks = {(title, lang) for title, lang, _ in _code_blocks()}
    assert blocks == known, blocks ^ known
    assert len(_code_blocks()) == 8


OWN_GEARS = "Your own gears: profile shift, the centre distance and the body"


def test_the_pair_file_block_names_every_key_and_loads():
    """The annotated pair file: every key the loader knows appears in it, and it loads (with the
    built-in FZG C's [gear] table for the one it leaves out)."""
    import tomllib

    from model.pairfile import _BODY_KEYS, _TOP_KEYS, pair_from_dict

    (code,) = [code for title, lang, code in _code_blocks() if title == OWN_GEARS and lang == "toml"]
    data = tomllib.loads(code)
    named = set(data) | set(data["pinion"]) | set(re.findall(r"\b([a-z_]+)\b", code))
    assert set(_TOP_KEYS) <= named and set(_BODY_KEYS) <= named, (set(_TOP_KEYS) | set(_BODY_KEYS)) - named
    gear = tomllib.loads((ROOT / "model" / "pairs" / "fzg-c.toml").read_text())["gear"]
    pair = pair_from_dict({**data, "gear": gear})
    assert pair.pinion.profile_shift == 0.1817 and pair.pinion.root_diameter == 0.06238


def test_the_own_gears_commands_run(tmp_path, monkeypatch, capsys):
    import shlex

    from gear_fmu.cli import main

    (code,) = [code for title, lang, code in _code_blocks() if title == OWN_GEARS and lang == "sh"]
    monkeypatch.chdir(tmp_path)
    lines = [line for line in code.splitlines() if line.strip()]
    assert lines and all(line.startswith("gear-fmu ") for line in lines)
    for line in lines:
        assert main(shlex.split(line)[1:]) == 0, line
    out = capsys.readouterr().out
    assert "working pressure angle alpha_w 22.438791 deg" in out and "the bodies (foundation)" in out
    assert (tmp_path / "out" / "geometry_fzg-c.png").is_file()


def test_the_model_exchange_block_runs(tmp_path, monkeypatch):
    """The Model Exchange example, as written: CVODE through tooth separation."""
    import numpy as np

    (code,) = [code for title, lang, code in _code_blocks() if title == "Use the FMU in other tools" and lang == "python"]
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(code, "docs/guide/other-tools.md (Model Exchange)", "exec"), namespace)
    assert len(namespace["me"]) == 5001 and np.sum(np.diff(namespace["me"]["contact_state"]) != 0) > 200


@pytest.mark.slow
def test_the_build_commands_block_runs(tmp_path, monkeypatch, capsys):
    """Each line of the README's build block, through the CLI, in a scratch folder; the
    --platforms lines need the cross toolchains and are left out without them, as the API block's."""
    import shlex

    from gear_fmu.cli import main
    from gear_fmu.export.platforms import PLATFORMS, ToolchainMissingError, require_toolchains

    (code,) = [code for title, lang, code in _code_blocks() if title == "Use the FMU in other tools" and lang == "sh"]
    lines = [line.split("#", 1)[0].strip() for line in code.splitlines() if line.strip()]
    try:
        require_toolchains(PLATFORMS)
    except ToolchainMissingError:
        lines = [line for line in lines if "--platforms" not in line]
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("GEAR_FMU_CACHE", str(tmp_path / "cache"))
    assert len(lines) >= 3
    for line in lines:
        argv = shlex.split(line)
        assert argv[0] == "gear-fmu", line
        before = set(tmp_path.rglob("*.fmu"))
        assert main(argv[1:]) == 0, line
        made = set(tmp_path.rglob("*.fmu")) - before - set((tmp_path / "cache").rglob("*.fmu"))
        out = tmp_path / argv[argv.index("-o") + 1] if "-o" in argv else tmp_path / "GearMesh_B_1_37.fmu"
        assert made == {out}, line
    capsys.readouterr()
