"""The numba kernel's on-disk cache: a second process loads the machine code, and without a
writable folder the kernel still loads (compiled in place), quietly."""

import json
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

from gear_fmu.runtime import kernel as package_kernel
from gear_fmu.runtime import kernel_loader

pytestmark = [pytest.mark.slow, pytest.mark.skipif(not package_kernel.COMPILED, reason="numba is not installed")]

CHILD = """
import json
import numpy as np
from gear_fmu.runtime import slave
k = slave.use_kernel(None)
state, p = k.new_state(), k.new_params()
p[:8] = [1.0, 0.1, 100.0, 1000.0, 0.0, 1.0, 1e-5, 0.0]
state[1], state[4] = 1.0, 1.0
k.advance(state, np.array([1e8, 1e6, 0.0, 0.0, 1e-7, 0.0]), 1, p, k.NO_KNOTS, 1e-4)  # K0, a1, b1, e0, e1, f1
stats = k.advance.stats
print(json.dumps({"hits": sum(stats.cache_hits.values()), "misses": sum(stats.cache_misses.values()),
                  "file": k.__file__, "q": state[1]}))
"""


def _child(env):
    done = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_second_process_loads_the_kernel_from_the_disk_cache(tmp_path):
    env = {**os.environ, "GEAR_FMU_KERNEL_CACHE": str(tmp_path / "kernels")}
    first, second = _child(env), _child(env)
    assert first["file"].startswith(str(tmp_path / "kernels")) and first["file"] == second["file"]
    assert first["misses"] >= 1 and first["hits"] == 0  # compiled, and written to the cache
    assert second["hits"] >= 1 and second["misses"] == 0  # loaded, not compiled
    assert first["q"] == second["q"]


def test_without_a_writable_folder_the_kernel_loads_in_place_quietly(tmp_path, monkeypatch):
    source = tmp_path / "kernel_copy.py"
    source.write_text(open(package_kernel.__file__, encoding="utf-8").read() + "\n# a copy for this test\n")
    blocked = tmp_path / "not_a_folder"
    blocked.write_text("a file where a folder would go")
    monkeypatch.setattr(kernel_loader, "_kernel_cache_roots", lambda: iter([str(blocked / "kernels")]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        module = kernel_loader.load_kernel(str(source))
        state, p = module.new_state(), module.new_params()
        p[:8] = [1.0, 0.1, 100.0, 1000.0, 0.0, 1.0, 1e-5, 0.0]
        state[1], state[4] = 1.0, 1.0
        assert module.advance(state, np.array([1e8, 1e6, 0.0, 0.0, 0.0, 0.0]), 1, p, module.NO_KNOTS, 1e-4) >= 0
    assert module.__file__ == str(source) and module._CACHE is False and module.COMPILED
    assert not (blocked.parent / "kernels").exists()
