"""Results do not depend on the number of threads, nor on whether the code was just compiled or loaded from
numba's cache (bitwise); a ``pjit`` function's serial and parallel builds agree to round-off."""

import os
import subprocess
import sys

import numpy as np
import pytest

SCRIPT = r"""
import sys, numpy as np, numba
from landlab_sph.engine.neighbours import build_cells, neighbour_lists
from landlab_sph.engine.sums import density_sum_2d, pressure_force_2d
rng = np.random.default_rng(42)
pos = rng.random((20000, 2)) * 60.0
h = 1.2 * (0.8 + 0.4 * rng.random(20000))
order, cells = build_cells(pos, 2.0 * h.max())
p = pos[order]; h = h[order]; m = np.ones(len(p))
rho = density_sum_2d(p[:, 0], p[:, 1], m, h, 0, *cells)
ax, ay = pressure_force_2d(p[:, 0], p[:, 1], m, h, rho, rho ** 2, 1, *cells)
o, off, nbr = neighbour_lists(pos, 2.0 * h)
np.save(sys.argv[1], np.concatenate([rho, ax, ay, off.astype(float), nbr.astype(float)]))
print(numba.get_num_threads())
"""


def run_with_threads(n, tmp_path):
    out = tmp_path / f"out{n}.npy"
    env = {**os.environ, "NUMBA_NUM_THREADS": str(n), "LANDLAB_SPH_PARALLEL_FROM": "0"}  # the parallel builds
    res = subprocess.run([sys.executable, "-c", SCRIPT, str(out)], env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == str(n)
    return np.load(out)


def test_same_bits_with_one_and_two_threads(tmp_path):
    a = run_with_threads(1, tmp_path)
    b = run_with_threads(2, tmp_path)
    assert np.array_equal(a, b)


SWE_SCRIPT = r"""
import sys, numpy as np
from landlab_sph.components import ShallowWaterSPH
from landlab_sph.problems.setups import closed_box, lattice
grid = closed_box((20, 20), 0.2, (-0.2, -0.2), lambda x, y: 0.05 * np.sin(x) * np.cos(y))
sph = ShallowWaterSPH(grid, kernel=sys.argv[2], mannings_n=0.01)
x, y = lattice(-0.1, 1.5, -0.1, 1.5, 0.1)
sph.add_particles(x, y, 0.01)
for _ in range(3):
    sph.run_one_step(15 * sph.calc_time_step())
st = sph._store
o = np.argsort(st.ids)
np.save(sys.argv[1], np.concatenate([st[k][o] for k in ("x", "y", "vx", "vy", "h", "depth")]))
"""


@pytest.mark.slow
@pytest.mark.parametrize(
    "kernel",
    [
        "wendland",
        pytest.param("cubic", marks=pytest.mark.xfail(
            strict=False, reason="with the cubic spline, the process that compiles the code and the ones that load it "
            "from numba's cache differ in the last bits of ~3 % of the values in some runs and agree in others "
            "(found 2026-12-18; the cause, somewhere in numba's code generation, is not found)")),
    ],
)
def test_a_fresh_compile_and_the_cached_code_give_the_same_bits(kernel, tmp_path):
    """A ShallowWaterSPH run in a process that compiles everything (an empty
    NUMBA_CACHE_DIR) and in one that loads it from that cache."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "NUMBA_NUM_THREADS": "1"}
    outs = []
    for k in range(2):
        out = tmp_path / f"swe{k}.npy"
        res = subprocess.run([sys.executable, "-c", SWE_SCRIPT, str(out), kernel], env=env, capture_output=True,
                             text=True)
        assert res.returncode == 0, res.stderr
        outs.append(np.load(out))
    assert np.array_equal(outs[0], outs[1])


def _swe_run(tmp_path, name, env, kernel="wendland"):
    out = tmp_path / f"{name}.npy"
    res = subprocess.run([sys.executable, "-c", SWE_SCRIPT, str(out), kernel], env={**os.environ, **env},
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    return np.load(out)


def test_the_serial_and_the_parallel_builds_agree_to_round_off(tmp_path):
    """A ShallowWaterSPH run (bed slopes, walls, friction; ~50 substeps) on the serial builds of every ``pjit``
    function (``LANDLAB_SPH_PARALLEL_FROM`` above the particle count) and on their parallel builds (0), on two
    threads. LLVM compiles the two differently under the fastmath flags (the pair sums are reassociated in
    different orders), so they differ in the last bits (measured: 5.7e-14 m/s on speeds of ~4 m/s, 2e-14
    relative), not more: a bound of 1e-12 of each column's scale is round-off grown over the run, while an
    error in either build (a wrong row, a missed pair) is of the order of the values."""
    serial = _swe_run(tmp_path, "serial", {"LANDLAB_SPH_PARALLEL_FROM": "1000000000", "NUMBA_NUM_THREADS": "2"})
    parallel = _swe_run(tmp_path, "parallel", {"LANDLAB_SPH_PARALLEL_FROM": "0", "NUMBA_NUM_THREADS": "2"})
    assert serial.size > 0 and np.isfinite(serial).all()
    for s, p in zip(np.split(serial, 6), np.split(parallel, 6)):  # x, y, vx, vy, h, depth
        assert np.abs(s - p).max() <= 1e-12 * np.abs(p).max()


def test_a_pjit_function_runs_its_serial_build_below_the_threshold():
    from landlab_sph.engine import _numba
    from landlab_sph.surface import swe

    if _numba.JIT_DISABLED:
        pytest.skip("no builds without the JIT")
    small = np.zeros(_numba.PARALLEL_FROM - 1) if _numba.PARALLEL_FROM > 0 else None
    big = np.zeros(_numba.PARALLEL_FROM)
    if small is not None:
        assert swe.stable_time_step.build_for(small, 1.0) is swe.stable_time_step.serial
    assert swe.stable_time_step.build_for(1.0, big) is swe.stable_time_step.parallel
