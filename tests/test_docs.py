"""The documentation site: it builds offline with the README's command, warnings as errors, and
it holds what the README held.

Its code blocks run in tests/test_readme.py (every block of the README and of docs/**/*.md has a
test there), its docstring examples in tests/test_docstrings.py.
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGES = ("index", "install", "guide/cli", "guide/own-gears", "guide/python-api", "guide/fmu", "guide/other-tools",
         "guide/sweeps", "gallery", "model/paper", "model/notes", "references", "api", "architecture", "benchmarks")


def _readme_build_command() -> list[str]:
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## Documentation", 1)[1].split("\n## ", 1)[0]
    (line,) = re.search(r"```text\n(.*?)```", section, re.S).group(1).strip().splitlines()
    return shlex.split(line)


def test_the_site_builds_with_the_readmes_command_and_no_warning(tmp_path):
    argv = _readme_build_command()
    assert argv[:3] == ["python3", "-m", "sphinx"] and "-W" in argv and argv[-2:] == ["docs", "docs/_build/html"]
    out = tmp_path / "html"
    done = subprocess.run([sys.executable, *argv[1:-1], str(out), "-q", "--keep-going"], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-4000:]
    for page in PAGES:
        assert (out / f"{page}.html").is_file(), page
    api = (out / "api.html").read_text()
    assert "build_fmu" in api and "MeshFMU" in api and "load_pair" in api  # autodoc ran
    fmu = (out / "guide" / "fmu.html").read_text()
    assert "pinion_torque" in fmu and "<img" in fmu


def test_every_page_is_in_the_table_of_contents():
    """The index's toctrees list every page of docs/ (the figures' notes under img/ aside), and the
    build test checks the same pages."""
    index = (ROOT / "docs" / "index.md").read_text()
    listed = set()
    for block in re.findall(r"```\{toctree\}\n(.*?)```", index, re.S):
        listed |= {line.strip() for line in block.splitlines() if line.strip() and not line.startswith(":")}
    pages = {str(p.relative_to(ROOT / "docs").with_suffix("")) for p in (ROOT / "docs").rglob("*.md")}
    pages = {p for p in pages if not p.startswith("img/")} - {"index"}  # the figures' notes, not pages
    assert listed == pages
    assert pages | {"index"} == set(PAGES)


def test_the_gallery_shows_every_example():
    gallery = (ROOT / "docs" / "gallery.md").read_text()
    for script in sorted((ROOT / "examples").glob("*.py")):
        if not script.stem.startswith("_"):
            assert f"## `{script.name}`" in gallery, script.name
    for image in re.findall(r"\]\((img/[^)]+)\)", gallery):
        assert (ROOT / "docs" / image).is_file(), image


def test_the_readme_is_a_front_page_that_links_every_page():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 200
    for page in PAGES:
        if page != "index":
            assert f"(docs/{page}.md)" in readme, page
