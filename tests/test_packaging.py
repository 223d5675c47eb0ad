"""The installed distribution carries what the FMU build and the CLI need at run time.

``python3 -m pytest`` imports the source tree, so a file missing from the wheel would go unseen by
the other tests; this one reads the installed distribution's own file list.
"""

import json
import sys
from importlib import metadata

import pytest

from gear_fmu.export.native_export import KERNEL_SOURCE, MODEL_SOURCES, WRAPPERS

pytestmark = pytest.mark.slow  # pytest -m 'not slow' leaves it out (README)


def test_installed_distribution_has_runtime_files_and_pairs():
    # The installed copy, not a build's egg-info that may sit in the source tree (on sys.path here).
    site = [p for p in sys.path if p.endswith("site-packages")]
    found = list(metadata.distributions(name="gear-fmu", path=site))
    if not found:
        pytest.skip("gear-fmu is not installed in site-packages")
    dist = found[0]
    direct = dist.read_text("direct_url.json")
    if direct and json.loads(direct).get("dir_info", {}).get("editable"):
        pytest.skip("editable install: files come from the source tree")
    files = {str(f) for f in dist.files or []}
    native = [f"gear_fmu/native/{name}" for name in (*MODEL_SOURCES, KERNEL_SOURCE, *WRAPPERS.values())]
    for needed in ("gear_fmu/runtime/slave.py", "gear_fmu/runtime/kernel.py", "gear_fmu/cli/app.py",
                   "model/pairs/B-1.37.toml", "model/pairs/A.toml", "model/foundation.py", *native,
                   "gear_fmu/native/companion.c", "gear_fmu/native/companion.h", "gear_fmu/native/load.c"):
        assert needed in files, f"{needed} is not installed"
    assert any(e.name == "gear-fmu" for e in dist.entry_points if e.group == "console_scripts")


def test_built_fmus_run_in_a_fresh_venv_with_only_fmpy(tmp_path, fmus):
    """A user's environment: a new venv with fmpy (and so numpy) only, `python -I`, the repository off
    sys.path and not the working directory. The PythonFMU FMU carries all its run-time code (its
    kernel runs interpreted without numba there); the native one needs no Python at all."""
    import subprocess
    import venv

    from gear_fmu.export.build import build_fmu
    from gear_fmu.export.native_export import find_compiler
    from model import load_pair

    paths = [fmus["B-1.37"].path]
    if find_compiler():
        paths.append(build_fmu(load_pair("B-1.37"), tmp_path / "native.fmu", runtime="native").path)
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    python = env_dir / "bin" / "python"
    install = subprocess.run([str(python), "-m", "pip", "install", "--quiet", "fmpy"], capture_output=True, text=True,
                             timeout=900)
    assert install.returncode == 0, install.stderr[-1000:]
    code = (
        "import sys\n"
        "from fmpy import simulate_fmu\n"
        "assert not any('gear_fmu' in p or p.endswith('/main') for p in sys.path), sys.path\n"
        "for path in sys.argv[1:]:\n"
        "    r = simulate_fmu(path, stop_time=0.002, output_interval=1e-4)\n"
        "    print(r['dte'][-1])\n"
    )
    done = subprocess.run([str(python), "-I", "-c", code, *map(str, paths)], capture_output=True, text=True,
                          cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    values = [float(v) for v in done.stdout.split()]
    assert len(values) == len(paths) and all(1e-5 < v < 5e-5 for v in values)
    assert len(set(values)) == 1  # both runtimes, the same trajectory
    check = subprocess.run([str(python), "-I", "-c", "import gear_fmu"], capture_output=True, text=True, cwd=tmp_path)
    assert check.returncode != 0  # the project itself is not installed there
