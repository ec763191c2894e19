"""The discharge gauge (landlab_sph.surface.gauge) and its use in ShallowWaterSPH.

Engine: the interpolated flux through a line against a brute-force numpy
reference, a particle's whole volume crossing a line, a uniform flow's q L,
the outlets' gauge lines from the node kinds. Component: the outlet gauge's
time integral against the volume counted out at the outlets, user gauges.
"""

import math
import os
import subprocess
import sys

import numpy as np
import pytest
from landlab import NodeStatus, RasterModelGrid

from landlab_sph.components import ShallowWaterSPH
from landlab_sph.engine.kernels import CUBIC, WENDLAND
from landlab_sph.engine.nodes import OPEN, OUTLET, WALL
from landlab_sph.surface.gauge import chord_integrals, check_segments, line_discharges, outlet_fence

KERNELS = (WENDLAND, CUBIC)


def reference_kernel(kind, r, h):
    """W(r, h) in 2D, written out in numpy (Wendland C2, cubic spline)."""
    q = r / h
    if kind == WENDLAND:
        return 7.0 / (4.0 * np.pi * h * h) * np.clip(1.0 - 0.5 * q, 0.0, None) ** 4 * (2.0 * q + 1.0)
    inner = 1.0 - 1.5 * q**2 + 0.75 * q**3
    outer = 0.25 * np.clip(2.0 - q, 0.0, None) ** 3
    return 10.0 / (7.0 * np.pi * h * h) * np.where(q < 1.0, inner, outer)


def reference_discharge(seg, x, y, vol, h, vx, vy, kind, points=40001, absolute=False):
    """Simpson's rule along the segment of q(x) . n, q summed particle by particle
    (with ``absolute``, of the sum of every particle's |term|)."""
    x0, y0, x1, y1 = seg
    length = math.hypot(x1 - x0, y1 - y0)
    tx, ty = (x1 - x0) / length, (y1 - y0) / length
    s = np.linspace(0.0, length, points)
    px, py = x0 + s * tx, y0 + s * ty
    flux = np.zeros(points)
    for j in range(x.size):
        w = reference_kernel(kind, np.hypot(px - x[j], py - y[j]), h[j])
        un = vx[j] * ty - vy[j] * tx
        flux += vol[j] * (abs(un) if absolute else un) * w
    weights = np.ones(points)
    weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
    return float(np.sum(weights * flux) * (s[1] - s[0]) / 3.0)


@pytest.mark.parametrize("kind", KERNELS)
def test_discharge_matches_a_brute_force_sum_on_random_particles(kind):
    """Random particles (h over a factor 4) and random segments, some ending inside supports."""
    rng = np.random.default_rng(16 + kind)
    n = 60
    x, y = rng.uniform(0.0, 6.0, n), rng.uniform(0.0, 6.0, n)
    h = rng.uniform(0.2, 0.8, n)
    vol = rng.uniform(0.01, 0.1, n)
    vx, vy = rng.normal(0.0, 1.0, n), rng.normal(0.0, 1.0, n)
    segments = rng.uniform(0.5, 5.5, (8, 4))
    got = line_discharges(segments, x, y, vol, h, vx, vy, kind)
    want = np.array([reference_discharge(seg, x, y, vol, h, vx, vy, kind) for seg in segments])
    absolute = np.array([reference_discharge(seg, x, y, vol, h, vx, vy, kind, absolute=True) for seg in segments])
    assert np.all(np.abs(got - want) < 1e-7 * absolute)
    assert np.all(absolute > 0.0)  # every segment cuts through the water


@pytest.mark.parametrize("kind", KERNELS)
def test_a_particle_that_crosses_a_line_carries_its_whole_volume(kind):
    r"""Integrated over every offset of its path across a line longer than its
    support, a particle's kernel integral along the line is 1 (so a particle
    crossing at speed u gives :math:`\int Q\,dt = V`), at any angle."""
    rng = np.random.default_rng(3)
    for _ in range(3):
        h = rng.uniform(0.1, 2.0)
        angle = rng.uniform(0.0, np.pi)
        t = np.array([np.cos(angle), np.sin(angle)])
        n = np.array([t[1], -t[0]])
        centre = rng.uniform(-1.0, 1.0, 2)
        seg = np.array([[*(centre - 5.0 * h * t), *(centre + 5.0 * h * t)]])
        e = np.linspace(-2.0 * h, 2.0 * h, 8001)
        along = rng.uniform(-2.0 * h, 2.0 * h)  # where the path crosses, within the segment's middle
        px, py = (centre[:, None] + along * t[:, None] + e * n[:, None])
        integral = chord_integrals(seg, px, py, np.full(e.size, h), kind)[0]
        weights = np.ones(e.size)
        weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
        assert np.sum(weights * integral) * (e[1] - e[0]) / 3.0 == pytest.approx(1.0, abs=2e-7)


def lattice_discharge(offset, kind, spacing=0.5, eta=1.5, depth=0.3, u=(0.7, 0.2), columns=12):
    """Discharge through the line y = 0, x in [0, columns * spacing], of a square
    lattice moving at ``u``, its rows at ``offset + k * spacing``."""
    reach = 2.0 * eta * spacing + spacing
    xs = np.arange(-reach, columns * spacing + reach, spacing) + 0.5 * spacing
    ys = np.arange(-reach, reach + spacing, spacing) + offset
    px, py = (a.ravel() for a in np.meshgrid(xs, ys))
    vol = np.full(px.size, depth * spacing**2)
    h = np.full(px.size, eta * spacing)
    seg = np.array([[columns * spacing, 0.0, 0.0, 0.0]])  # normal +y
    return line_discharges(seg, px, py, vol, h, np.full(px.size, u[0]), np.full(px.size, u[1]), kind)[0]


@pytest.mark.parametrize("kind", KERNELS)
def test_uniform_flow_gives_depth_times_speed_times_length(kind):
    r"""A square lattice of depth d moving at u across a line of length L (a
    whole number of columns): Q = d u_n L. Averaged over the rows' offset (the
    lattice passing the line) it is exact but for the quadrature (measured
    < 1e-9 relative); at any one offset the lattice ripple of the SPH sum
    remains, within 0.5 % at the smoothing factor 1.5 (0.1 % at 2)."""
    depth, un, length = 0.3, 0.2, 12 * 0.5
    offsets = np.linspace(0.0, 0.5, 64, endpoint=False)
    q = np.array([lattice_discharge(p, kind) for p in offsets])
    assert np.mean(q) == pytest.approx(depth * un * length, rel=1e-8)
    assert np.max(np.abs(q / (depth * un * length) - 1.0)) < 5e-3
    q2 = np.array([lattice_discharge(p, kind, eta=2.0) for p in offsets[::4]])
    assert np.max(np.abs(q2 / (depth * un * length) - 1.0)) < 1e-3


def test_same_bits_with_one_and_two_threads(tmp_path):
    script = r"""
import sys, numpy as np, numba
from landlab_sph.surface.gauge import line_discharges
rng = np.random.default_rng(0)
n = 20000
x, y, h = rng.uniform(0, 50, n), rng.uniform(0, 50, n), rng.uniform(0.3, 1.5, n)
v = rng.normal(size=(3, n))
seg = rng.uniform(0, 50, (5, 4))
np.save(sys.argv[1], line_discharges(seg, x, y, np.abs(v[0]), h, v[1], v[2], 0))
print(numba.get_num_threads())
"""
    out = []
    for n in (1, 2):
        path = tmp_path / f"q{n}.npy"
        res = subprocess.run([sys.executable, "-c", script, str(path)], capture_output=True, text=True,
                             env={**os.environ, "NUMBA_NUM_THREADS": str(n)})
        assert res.returncode == 0, res.stderr
        assert res.stdout.strip() == str(n)
        out.append(np.load(path))
    assert np.array_equal(out[0], out[1])


# ------------------------------------------------------------ outlet lines
def faces_between(zone, outside):
    """Unit faces between zone cells and the other open cells (4-neighbours)."""
    return (np.count_nonzero(zone[:, 1:] & outside[:, :-1]) + np.count_nonzero(zone[:, :-1] & outside[:, 1:])
            + np.count_nonzero(zone[1:, :] & outside[:-1, :]) + np.count_nonzero(zone[:-1, :] & outside[1:, :]))


def kind_at(kind, x, y, dx):
    i, j = int(math.floor(x / dx + 0.5)), int(math.floor(y / dx + 0.5))
    return kind[j, i]


@pytest.mark.parametrize("layout", ["edge", "corner", "all", "two"])
def test_outlet_lines_fence_off_the_cells_touching_the_outlets(layout):
    """Every face between a zone cell (open, touching an outlet at a side or a
    corner) and another open cell is on exactly one line, whose normal points
    into the zone; no line runs elsewhere."""
    ny, nx, dx = 9, 12, 2.0
    kind = np.full((ny, nx), WALL, dtype=np.int8)
    kind[1:-1, 1:-1] = OPEN
    if layout == "edge":
        kind[0, 4:8] = OUTLET
    elif layout == "corner":  # an L of outlets round the bottom-left corner
        kind[0, 0:5] = OUTLET
        kind[0:4, 0] = OUTLET
    elif layout == "all":
        kind[[0, -1], :] = OUTLET
        kind[:, [0, -1]] = OUTLET
    else:  # two outlets on opposite sides, and a wall block beside one
        kind[0, 3] = OUTLET
        kind[-1, 8:10] = OUTLET
        kind[-2, 7] = WALL
    fence = outlet_fence(kind, 0.0, 0.0, dx, dx)
    zone = fence.zone
    outside = (kind == OPEN) & ~zone
    touching = np.zeros_like(zone)
    for j, i in np.argwhere(kind == OUTLET):
        touching[max(j - 1, 0):j + 2, max(i - 1, 0):i + 2] = True
    assert np.array_equal(zone, (kind == OPEN) & touching)
    seg = fence.segments
    lengths = np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1])
    assert math.fsum(lengths) == pytest.approx(faces_between(zone, outside) * dx, rel=1e-14)
    for x0, y0, x1, y1 in seg:  # each unit face of each line: zone ahead of the normal, outside behind
        n = np.array([y1 - y0, x0 - x1]) / math.hypot(x1 - x0, y1 - y0)
        steps = int(round(math.hypot(x1 - x0, y1 - y0) / dx))
        for k in range(steps):
            mid = np.array([x0, y0]) + (k + 0.5) / steps * np.array([x1 - x0, y1 - y0])
            ahead, behind = mid + 0.5 * dx * n, mid - 0.5 * dx * n
            assert zone[int(round(ahead[1] / dx)), int(round(ahead[0] / dx))]
            assert outside[int(round(behind[1] / dx)), int(round(behind[0] / dx))]


def test_a_grid_all_zone_gauges_the_outlet_faces():
    kind = np.array([[1, 2, 1], [1, 0, 1], [1, 1, 1]], dtype=np.int8)
    fence = outlet_fence(kind, 0.0, 0.0, 1.0, 1.0)
    assert not fence.zone.any()
    assert fence.segments.tolist() == [[0.5, 0.5, 1.5, 0.5]]  # normal -y, into the outlet


@pytest.mark.parametrize("bad, match", [
    ([[(0.0, 0.0), (0.0, 0.0)]], "gauges: segment 0 has zero length"),
    ([[(0.0, 0.0), (1.0, np.nan)]], "gauges: expected finite"),
    ([[0.0, 1.0, 2.0]], "gauges: expected a list of segments"),
    ("line", "gauges: expected a list of segments"),
])
def test_bad_gauges_are_a_clear_error(bad, match):
    with pytest.raises(ValueError, match=match):
        check_segments(bad)
    grid = RasterModelGrid((5, 5), xy_spacing=1.0)
    grid.add_zeros("topographic__elevation", at="node")
    with pytest.raises(ValueError, match=match):
        ShallowWaterSPH(grid, gauges=bad)


# -------------------------------------------------------------- component
def channel(shape=(7, 30), dx=1.0, slope=0.01):
    """A straight channel sloping down to an outlet across its right end."""
    grid = RasterModelGrid(shape, xy_spacing=dx)
    grid.add_field("topographic__elevation", slope * (grid.x_of_node.max() - grid.x_of_node), at="node")
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    right = grid.nodes_at_right_edge[1:-1]
    grid.status_at_node[right] = NodeStatus.FIXED_VALUE
    return grid


def zone_water(sph, grid):
    """Water in the cells behind the outlet gauge lines [m^3]: particles and node stores."""
    p = sph.particles
    col = np.floor((p["x"].values - grid.x_of_node[0]) / grid.dx + 0.5).astype(int)
    row = np.floor((p["y"].values - grid.y_of_node[0]) / grid.dy + 0.5).astype(int)
    zone = sph._record.fence.zone
    return math.fsum(p["volume"].values[zone[row, col]]) + math.fsum(sph.runoff.store_at_node[zone.ravel()])


def upstream_water(sph, x):
    p = sph.particles
    return math.fsum(p["volume"].values[p["x"].values < x])


def run_draining_channel():
    """Water released in the upper two thirds of a channel (0.2 m deep), 40 s
    of it running out: the component, its grid and the water upstream of x =
    24.5 m and behind the outlet gauge at the start."""
    grid = channel()
    depth = grid.add_zeros("surface_water__depth", at="node")
    depth[grid.core_nodes] = np.where(grid.x_of_node[grid.core_nodes] < 20.0, 0.2, 0.0)  # dry near the outlet
    line = [(27.5, 0.5), (27.5, 5.5)]
    sph = ShallowWaterSPH(grid, mannings_n=0.03, gauges=[line, line[::-1], [(24.5, 0.5), (24.5, 5.5)]])
    assert sph._record.fence.segments.tolist() == [[27.5, 0.5, 27.5, 5.5]]
    start = zone_water(sph, grid), upstream_water(sph, 24.5)
    for _ in range(40):
        sph.run_one_step(1.0)
    return sph, grid, start


def test_user_gauges_measure_the_water_that_crossed():
    """A user gauge on the outlet line reads the outlet gauge, reversed it
    reads the opposite, and one downstream of the water at the start passes,
    within 1 % (measured -0.01 %), the water that left the part above it."""
    sph, grid, (_, start_up) = run_draining_channel()
    q = sph.outlet_hydrograph
    assert math.fsum(q["removal"]) == pytest.approx(sph.water_budget["removed"], rel=1e-12)
    g = sph.gauges
    assert g["discharge"].shape == (40, 3) and np.array_equal(g["time"], q["time"])
    assert np.allclose(g["discharge"][:, 0], q["discharge"], rtol=1e-12, atol=0.0)
    assert np.allclose(g["discharge"][:, 1], -g["discharge"][:, 0], rtol=1e-10, atol=1e-14)
    passed = math.fsum(g["discharge"][:, 2])
    assert passed == pytest.approx(start_up - upstream_water(sph, 24.5), rel=1e-2)


@pytest.mark.xfail(strict=True, reason="measured -6.8 %: particles reach the outlet cell thinning, their h "
                   "grows past the cell between the gauge line and the outlet, and the part of their kernels still "
                   "upstream of the line when they are removed never crosses it")
def test_outlet_gauge_integrates_to_the_water_counted_out_of_a_draining_channel():
    """The gauge's time integral is the water counted out plus the change of
    the water behind the gauge line, within 1 %."""
    sph, grid, (start_zone, _) = run_draining_channel()
    removed = sph.water_budget["removed"]
    assert removed > 0.2 * sph.water_budget["added"]
    crossed = math.fsum(sph.outlet_hydrograph["discharge"]) - (zone_water(sph, grid) - start_zone)
    assert crossed == pytest.approx(removed, rel=1e-2)


def test_outlet_gauge_of_runoff_in_channel_mode_integrates_to_the_outflow():
    """Rain on a valley (channel mode) for 2 minutes, then 2 minutes of
    recession: the gauge plus the runoff reaching the cells behind it,
    integrated, is the water counted out plus the change of the water there,
    within 1 %."""
    from test_shallow_water_runoff import valley

    grid, _ = valley()
    rate = grid.add_zeros("water__unit_flux_in", at="node")
    sph = ShallowWaterSPH(grid, channel_area_threshold=8 * 25.0, runoff_particle_volume=0.05, mannings_n=0.04)
    for k in range(24):
        rate[:] = 5e-5 if k < 12 else 0.0
        sph.run_one_step(10.0)
    q = sph.outlet_hydrograph
    removed = sph.water_budget["removed"]
    crossed = math.fsum(q["discharge"] * 10.0) - zone_water(sph, grid)
    assert crossed == pytest.approx(removed, rel=1e-2)  # measured -0.16 %


def test_gauges_without_lines_is_an_empty_table_over_the_steps(closed_box):
    """With no ``gauges``, :attr:`gauges` has one time per step and no gauge column (it raised before)."""
    sph = ShallowWaterSPH(closed_box(depth=0.2), mannings_n=0.0)
    sph.run_one_step(0.5)
    sph.run_one_step(0.5)
    g = sph.gauges
    assert g["discharge"].shape == (2, 0)
    assert np.array_equal(g["time"], [0.5, 1.0]) and np.array_equal(g["time"], sph.outlet_hydrograph["time"])
