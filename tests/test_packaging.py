"""The installed distribution carries what the FMU build and the CLI need at run time.

``python3 -m pytest`` imports the source tree, so a file missing from the wheel would go unseen by
the other tests; this one reads the installed distribution's own file list.
"""

import json
import sys
from importlib import metadata

import pytest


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
    for needed in ("gear_fmu/runtime/slave.py", "gear_fmu/runtime/kernel.py", "gear_fmu/cli.py",
                   "model/pairs/B-1.37.toml", "model/pairs/A.toml", "model/foundation.py"):
        assert needed in files, f"{needed} is not installed"
    assert any(e.name == "gear-fmu" for e in dist.entry_points if e.group == "console_scripts")
