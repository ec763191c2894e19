"""Stale numba cache files are dropped when a compiled module's source changes; a ``pjit`` function
compiles (and caches) only the build its problem size uses."""

import json
import os
import subprocess
import sys

from landlab_sph.engine._numba import clear_stale_cache


def make_package(root):
    (root / "__pycache__").mkdir(parents=True)
    (root / "kernels.py").write_text("from landlab_sph.engine._numba import jit\n")
    (root / "cli.py").write_text("print('no numba here')\n")
    for name in ("swe.pair-1.py311.nbi", "swe.pair-1.py311.1.nbc"):
        (root / "__pycache__" / name).write_bytes(b"cached")


def cache_files(root):
    return sorted(p.name for p in (root / "__pycache__").glob("*.nb?"))


def test_cache_is_kept_while_the_sources_are_unchanged_and_dropped_when_they_change(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    make_package(tmp_path)
    assert clear_stale_cache((tmp_path,)) == 2  # no digest yet: nothing can be trusted
    (tmp_path / "__pycache__" / "swe.pair-1.py311.nbi").write_bytes(b"cached again")
    assert clear_stale_cache((tmp_path,)) == 0  # same sources: kept
    assert cache_files(tmp_path) == ["swe.pair-1.py311.nbi"]
    (tmp_path / "cli.py").write_text("print('changed, still no numba')\n")
    assert clear_stale_cache((tmp_path,)) == 0  # a module without compiled code does not count
    (tmp_path / "kernels.py").write_text("from landlab_sph.engine._numba import jit  # edited\n")
    assert clear_stale_cache((tmp_path,)) == 1  # a compiled module changed: dropped
    assert cache_files(tmp_path) == []


def test_a_user_cache_dir_is_left_alone(tmp_path, monkeypatch):
    make_package(tmp_path)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "elsewhere"))
    assert clear_stale_cache((tmp_path,)) == 0
    assert len(cache_files(tmp_path)) == 2


SIZED_MODULE = """
import numpy as np
from landlab_sph.engine._numba import pjit, prange

@pjit
def doubled(a, offset=0.0):
    out = np.empty_like(a)
    for i in prange(a.shape[0]):
        out[i] = 2.0 * a[i] + offset
    return out
"""

SIZED_SCRIPT = """
import json, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
import sized
from landlab_sph.engine._numba import is_cached
f = sized.doubled
seen = {"cached_before": is_cached(f)}
small = f(np.arange(4.0), offset=1.0)  # below PARALLEL_FROM (5): the serial build only
seen.update(small=small.tolist(), serial=len(f.serial.signatures), parallel=len(f.parallel.signatures),
            cached_after=is_cached(f))
big = f(np.arange(5.0), offset=1.0)
seen.update(big=big.tolist(), parallel_after_big=len(f.parallel.signatures))
print(json.dumps(seen))
"""


def test_a_pjit_function_compiles_its_parallel_build_only_when_a_problem_is_large_enough(tmp_path):
    (tmp_path / "sized.py").write_text(SIZED_MODULE)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "LANDLAB_SPH_PARALLEL_FROM": "5",
           "NUMBA_NUM_THREADS": "1"}
    env.pop("LANDLAB_SPH_DISABLE_JIT", None)
    res = subprocess.run([sys.executable, "-c", SIZED_SCRIPT, str(tmp_path)], env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    seen = json.loads(res.stdout.strip().splitlines()[-1])
    assert seen["cached_before"] is False  # an empty cache: the first call compiles
    assert seen["small"] == [1.0, 3.0, 5.0, 7.0]
    assert (seen["serial"], seen["parallel"]) == (1, 0)  # the parallel build never compiled for 4 entries
    assert seen["cached_after"] is True  # the serial build is what a small problem needs
    assert seen["big"] == [1.0, 3.0, 5.0, 7.0, 9.0]
    assert seen["parallel_after_big"] == 1
