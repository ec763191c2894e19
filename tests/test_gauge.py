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
from landlab_sph.problems.setups import v_catchment_grid
from landlab_sph.surface.gauge import (chord_integrals, check_segments, kernel_beyond_lines, line_discharges,
                                      line_flux_terms, outlet_fence,
                                      outlet_gauge_cells, smoothing_length_changes, hydrograph_jitter)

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


@pytest.mark.parametrize("kind", KERNELS)
def test_the_shift_of_h_is_the_change_of_the_kernel_volume_inside_a_polygon(kind):
    r"""Round a unit square (clockwise, normals inwards) the shift of a change
    dh of h is :math:`-V\, dF/dh\, dh`, F the part of the particle's kernel
    inside the square, by a central difference of F summed on a numpy grid
    (midpoint rule, 2000^2 points): the divergence theorem holds for any
    polygon, corners and segment ends included (measured within 4e-6)."""
    square = np.array([[0.0, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 1.0], [1.0, 1.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
    cells = (np.arange(2000) + 0.5) / 2000
    gx, gy = np.meshgrid(cells, cells)

    def inside(px, py, h):
        return np.sum(reference_kernel(kind, np.hypot(gx - px, gy - py), h)) / cells.size**2

    for px, py, h in ((0.3, 0.5, 0.4), (0.15, 0.8, 0.3), (0.5, 0.5, 0.3)):  # an edge, a corner, all four edges
        vol, dh = 0.7, 1e-3 * h
        shift = line_flux_terms(square, np.array([px]), np.array([py]), np.array([vol]), np.array([h]),
                                np.zeros(1), np.zeros(1), np.array([dh]), kind)[:, 1]
        want = -vol * (inside(px, py, h + 0.5 * dh) - inside(px, py, h - 0.5 * dh))
        assert math.fsum(shift) == pytest.approx(want, rel=1e-5, abs=1e-12 * vol)


@pytest.mark.parametrize("kind", KERNELS)
def test_the_kernel_beyond_a_polygon_against_a_brute_force_sum(kind):
    """C = F - H round a unit square (normals inwards): F the part of the
    kernel inside, summed on a numpy grid (midpoint rule, 4000^2 points over
    [-0.5, 1.5]^2), H whether the centre is inside; for particles inside,
    outside, at a corner, and 1 mm from an edge (measured within 2e-7)."""
    square = np.array([[0.0, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 1.0], [1.0, 1.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
    cells = (np.arange(4000) - 1000 + 0.5) / 2000
    gx, gy = np.meshgrid(cells, cells)
    inside = (gx > 0.0) & (gx < 1.0) & (gy > 0.0) & (gy < 1.0)
    cases = ((0.3, 0.5, 0.4), (0.15, 0.8, 0.3), (-0.1, 0.5, 0.3), (1.05, 1.1, 0.2), (0.5, 0.5, 0.3), (0.001, 0.4, 0.3))
    px, py, h = (np.array(c) for c in zip(*cases))
    got = kernel_beyond_lines(square, px, py, h, kind).sum(axis=0)
    for k, (x, y, hk) in enumerate(cases):
        w = reference_kernel(kind, np.hypot(gx - x, gy - y), hk) / 2000**2
        assert got[k] == pytest.approx(np.sum(w[inside]) - float(0.0 < x < 1.0 and 0.0 < y < 1.0), abs=1e-6)


def test_smoothing_length_changes_follow_the_ids():
    """Matched by id whatever the order; 0 for a particle that was not there."""
    got = smoothing_length_changes(np.array([7, 3, 5]), np.array([0.7, 0.3, 0.5]), np.array([5, 9, 7]),
                                   np.array([0.55, 0.9, 0.75]))
    assert np.allclose(got, [0.05, 0.0, 0.05], rtol=0.0, atol=1e-15)
    assert not smoothing_length_changes(np.zeros(0, dtype=np.int64), np.zeros(0), np.array([1]), np.ones(1)).any()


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
    # a first run fills numba's cache: a fresh compile and a cached load differ by ~3e-15 (measured), which
    # is not the thread count's doing; both compared runs then load the same code
    for n in (1, 1, 2):
        path = tmp_path / f"q{n}.npy"
        res = subprocess.run([sys.executable, "-c", script, str(path)], capture_output=True, text=True,
                             env={**os.environ, "NUMBA_NUM_THREADS": str(n)})
        assert res.returncode == 0, res.stderr
        assert res.stdout.strip() == str(n)
        out.append(np.load(path))
    assert np.array_equal(out[1], out[2])


def test_jitter_is_the_noise_about_a_savitzky_golay_trend():
    """The jitter measure against scipy's Savitzky-Golay filter (11 samples,
    quadratic), and none for a quadratic hydrograph of any slope."""
    from scipy.signal import savgol_filter

    rng = np.random.default_rng(5)
    t = np.arange(80.0)
    q = 2.0 + np.sin(t / 9.0) + 0.05 * rng.normal(size=t.size)
    want = np.std(np.diff(q - savgol_filter(q, 11, 2))) / q.max()
    assert hydrograph_jitter(q) == pytest.approx(want, rel=1e-9)
    assert hydrograph_jitter(1.0 + 0.3 * t + 0.01 * t**2) < 1e-12
    with pytest.raises(ValueError, match="discharge: expected at least window = 11"):
        hydrograph_jitter(q[:10])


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


def kernel_water_beyond(sph, x_line):
    r"""Water beyond the line x = ``x_line`` as the SPH depth field sees it
    [m^3]: :math:`\sum_j V_j F_j`, F_j the part of particle j's kernel at
    x > x_line, :math:`\int_{x_{line}}^\infty \int W\, dy\, dx`, by Simpson's
    rule in numpy on the reference kernel (the walls along the channel mirror
    the kernels' parts beyond them back, which leaves F_j as it is)."""
    p = sph.particles
    x, h, vol = p["x"].values, p["smoothing_length"].values, p["volume"].values
    q = np.linspace(-2.0, 2.0, 801)  # offsets / h across the line, and along it
    weights = np.ones(q.size)
    weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
    weights *= (q[1] - q[0]) / 3.0
    r = np.hypot(q[:, None], q[None, :])
    strip = reference_kernel(sph._kind, r, 1.0) @ weights  # the kernel of h = 1 integrated along the line
    part = np.array([np.sum(weights * strip * (q * hj > x_line - xj)) for xj, hj in zip(x, h)])
    return math.fsum(vol * np.clip(part, 0.0, 1.0))


@pytest.fixture(scope="module")
def draining_channel():
    """Water released in the upper two thirds of a channel (0.2 m deep), 40 s
    of it running out: the component, its grid, and at the start the water
    upstream of x = 24.5 m and the water beyond the outlet gauge line."""
    grid = channel()
    depth = grid.add_zeros("surface_water__depth", at="node")
    depth[grid.core_nodes] = np.where(grid.x_of_node[grid.core_nodes] < 20.0, 0.2, 0.0)  # dry near the outlet
    line = [(25.5, 0.5), (25.5, 5.5)]
    sph = ShallowWaterSPH(grid, mannings_n=0.03, gauges=[line, line[::-1], [(24.5, 0.5), (24.5, 5.5)]])
    assert sph._record.fence.segments.tolist() == [[25.5, 0.5, 25.5, 5.5]]  # 3 cells inside the outlets at x = 29 m
    start = kernel_water_beyond(sph, 25.5), upstream_water(sph, 24.5)
    for _ in range(40):
        sph.run_one_step(1.0)
    return sph, grid, start


def test_user_gauges_measure_the_water_that_crossed(draining_channel):
    """A user gauge on the outlet line reads the outlet gauge, reversed it
    reads the opposite, and one downstream of the water at the start passes,
    within 1 %, the water that left the part above it."""
    sph, grid, (_, start_up) = draining_channel
    q = sph.outlet_hydrograph
    assert math.fsum(q["removal"]) == pytest.approx(sph.water_budget["removed"], rel=1e-12)
    g = sph.gauges
    assert g["discharge"].shape == (40, 3) and np.array_equal(g["time"], q["time"])
    assert np.allclose(g["discharge"][:, 0], q["discharge"], rtol=1e-12, atol=0.0)
    assert np.allclose(g["discharge"][:, 1], -g["discharge"][:, 0], rtol=1e-10, atol=1e-14)
    passed = math.fsum(g["discharge"][:, 2])
    assert passed == pytest.approx(start_up - upstream_water(sph, 24.5), rel=1e-2)


def test_outlet_gauge_integrates_to_the_water_counted_out_of_a_draining_channel(draining_channel):
    """The gauge's time integral is the water counted out plus the change of
    the water beyond the gauge line as the SPH depth field sees it, within
    1 % (measured +0.06 %; with the change of h left out, +0.7 %; with the
    line one cell inside the outlets, where the kernels of the particles
    removed still reach back across it, -6.8 %)."""
    sph, grid, (start, _) = draining_channel
    removed = sph.water_budget["removed"]
    assert removed > 0.5 * sph.water_budget["added"]
    crossed = math.fsum(sph.outlet_hydrograph["discharge"]) - (kernel_water_beyond(sph, 25.5) - start)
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
    assert crossed == pytest.approx(removed, rel=1e-2)  # measured +0.11 %


@pytest.fixture(scope="module")
def v_catchment_10m():
    """Steady rain on the V-catchment of 10 m nodes (as in
    test_shallow_water_runoff), 40 coupling steps of 60 s: the outlet
    hydrograph over minutes 20-40 and Q_ss = rain x area."""
    from landlab_sph.problems.v_catchment import RAIN_RATE, steady_discharge

    grid = v_catchment_grid(10.0)
    grid.add_field("water__unit_flux_in", np.full(grid.number_of_nodes, RAIN_RATE), at="node")
    sph = ShallowWaterSPH(grid, channel_area_threshold=1e4, particle_spacing=5.0, runoff_particle_volume=2.88,
                          mannings_n=0.015)
    for _ in range(40):
        sph.run_one_step(60.0)
    q = sph.outlet_hydrograph
    return q["discharge"][20:], q["removal"][20:], steady_discharge(RAIN_RATE, grid.core_nodes.size * grid.dx**2)


@pytest.mark.slow
def test_v_catchment_gauge_gives_the_steady_outflow(v_catchment_10m):
    """The outlet gauge's mean over minutes 20-40 is rain x area within 2 %
    (measured 1.0008 Q_ss; counted out 0.9997 Q_ss)."""
    gauge, _, q_ss = v_catchment_10m
    assert np.mean(gauge) == pytest.approx(q_ss, rel=2e-2)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured std 8.6 % of Q_ss (counted out: 8.8 %): the flow's own swing, "
                   "not the gauge's; every bank node's store fills at the same rate and gives birth every second "
                   "step, all together")
def test_v_catchment_gauge_is_steady_within_two_percent(v_catchment_10m):
    gauge, _, q_ss = v_catchment_10m
    assert np.std(gauge) < 2e-2 * q_ss


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured 4.7 % of the peak (counted out: 8.7 %; the mean of 8 parallel "
                   "lines 2-9 cells inside: 1.5 %): most of the noise has periods of 20-60 s, the flow's own surges, "
                   "which no 10 s mean of a gauge takes out")
def test_default_scene_hydrograph_jitter_is_below_one_percent_of_the_peak():
    """`landlab-sph run`'s built-in scene: the jitter of the outlet hydrograph
    (:func:`~landlab_sph.surface.gauge.hydrograph_jitter`: std of the first
    difference about an 11-step Savitzky-Golay trend, over the peak; its rise
    of 3 m3/s in ~15 steps gives 1.5 % on the first difference alone) below 1 %."""
    from landlab_sph.job.driver import FloodRun
    from landlab_sph.job.scene import load_scene

    run = FloodRun(load_scene(None))
    run.run()
    assert hydrograph_jitter(run.sph.outlet_hydrograph["discharge"]) < 1e-2


def test_outlet_gauge_of_the_cli_test_scene_integrates_to_the_outflow(tmp_path):
    """The small valley scene of test_cli (10 x 14 nodes of 5 m, channel mode, particles of 0.31 m^3
    born within a kernel's reach of the gauge line, 200 s of rain and 200 s of
    recession): the gauge integrated, less the water beyond its line at the
    end (the kernels' part beyond it, and the node stores there), is the
    water counted out within 1 % (measured +0.21 %; without counting the
    kernel volume that births and removals put across the line, -1.6 %)."""
    from landlab.io import esri_ascii
    from test_cli import tiny_scene, valley

    from landlab_sph.job.driver import FloodRun
    from landlab_sph.job.scene import load_scene

    path = tmp_path / "valley.asc"
    path.write_text(esri_ascii.dump(valley(), name="topographic__elevation"))
    run = FloodRun(load_scene(tiny_scene(path)))
    run.run()
    sph = run.sph
    (x_line, *_), = sph._record.fence.segments.tolist()  # one line across the valley
    beyond = kernel_water_beyond(sph, x_line) + math.fsum(sph.runoff.store_at_node[sph._record.fence.zone.ravel()])
    q = sph.outlet_hydrograph
    removed = math.fsum(q["removal"]) * 20.0
    assert removed == pytest.approx(sph.water_budget["removed"], rel=1e-12) and beyond > 0.05 * removed
    assert math.fsum(q["discharge"]) * 20.0 - beyond == pytest.approx(removed, rel=1e-2)


def test_gauges_without_lines_is_an_empty_table_over_the_steps(closed_box):
    """With no ``gauges``, :attr:`gauges` has one time per step and no gauge column (it raised before)."""
    sph = ShallowWaterSPH(closed_box(depth=0.2), mannings_n=0.0)
    sph.run_one_step(0.5)
    sph.run_one_step(0.5)
    g = sph.gauges
    assert g["discharge"].shape == (2, 0)
    assert np.array_equal(g["time"], [0.5, 1.0]) and np.array_equal(g["time"], sph.outlet_hydrograph["time"])
