"""The random-scene battery (issue 14, item 5): seeded random DEMs, boundaries,
water, rain, sediment and channel mode for both components
(:mod:`landlab_sph.problems.random_scenes`), with after every step:

* the water and sediment budgets close: |residual| <= 1e-9 of the largest
  volume involved (added, removed, stored), and the residual is
  added - removed - stored;
* the bed's change is the net deposit: sum over nodes of dz (1 - porosity) dx dy
  = deposited - eroded of the step, to 1e-9 of the exchange (no morphological
  factor in these scenes);
* nothing is NaN or infinite in the particles or in the output fields, no depth
  is negative, and no particle is over a CLOSED node, an outlet, or off the grid;
* the energy does not grow without a source (see :func:`energy_gain_bound`);
* a step that raises the component's step failure leaves the component and the
  grid exactly as they were, and the case fails.
"""

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_sph.components import ShallowWaterSPH, WaterSedimentSPH3D
from landlab_sph.engine.nodes import OPEN, classify_nodes
from landlab_sph.problems.random_scenes import CLOSED, random_scene
from landlab_sph.wcsph.wcsph3d import tait_coefficient

def _parameters(scene):
    return dict(scene.parameters)


def _step_error():
    from landlab_sph import SPHStepError

    return SPHStepError


def budgets(sph):
    """``(water, sediment)`` budgets with the public keys (issue 15) [m^3]."""
    return dict(sph.water_budget), dict(sph.sediment_budget)


# --------------------------------------------------------------------------------------------
BUDGET_TOLERANCE = 1e-9


def build(scene):
    """The grid and component of a :class:`~landlab_sph.problems.random_scenes.RandomScene`."""
    grid = RasterModelGrid(scene.shape, xy_spacing=scene.spacing)
    grid.add_field("topographic__elevation", scene.elevation.copy(), at="node")
    grid.status_at_node[:] = scene.status
    if scene.rain is not None:
        grid.add_field("water__unit_flux_in", scene.rain.copy(), at="node")
    if scene.soil is not None:
        grid.add_field("soil__depth", scene.soil.copy(), at="node")
    cls = ShallowWaterSPH if scene.model == "shallow_water" else WaterSedimentSPH3D
    sph = cls(grid, **_parameters(scene))
    if np.size(scene.particles["x"]):
        sph.add_particles(**scene.particles)
    return grid, sph


def snapshot(sph, grid):
    """Everything a failed step must leave as it was: particles, budgets, grid fields."""
    p = sph.particles
    return (
        {k: p[k].values.copy() for k in p.variables},
        budgets(sph),
        {k: np.array(grid.at_node[k]) for k in grid.at_node},
    )


def assert_same(before, after):
    for a, b in zip(before, after):
        if isinstance(a, tuple):
            assert a == b
            continue
        assert a.keys() == b.keys()
        for k in a:
            np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def assert_budget_closes(budget, what):
    scale = max(abs(budget["added"]), abs(budget["removed"]), abs(budget["stored"]), 1e-300)
    assert abs(budget["residual"]) <= BUDGET_TOLERANCE * scale, f"{what} residual {budget['residual']:.3e} of {scale:.3e}"
    identity = budget["added"] - budget["removed"] - budget["stored"]
    assert abs(identity - budget["residual"]) <= 1e-12 * scale, f"{what}: residual is not added - removed - stored"


def particle_positions(sph):
    p = sph.particles
    return p["x"].values, p["y"].values


def assert_particles_sane(sph, grid, kinds):
    p = sph.particles
    for k in p.variables:
        assert np.all(np.isfinite(p[k].values)), f"particle {k} not finite"
    x, y = particle_positions(sph)
    col = np.floor((x - grid.x_of_node[0]) / grid.dx + 0.5).astype(int)
    row = np.floor((y - grid.y_of_node[0]) / grid.dy + 0.5).astype(int)
    inside = (col >= 0) & (col < grid.shape[1]) & (row >= 0) & (row < grid.shape[0])
    assert inside.all(), f"{int((~inside).sum())} particle(s) off the grid"
    bad = kinds[row, col] != OPEN
    assert not bad.any(), f"{int(bad.sum())} particle(s) over a closed or outlet node, e.g. ({x[bad][0]}, {y[bad][0]})"
    if isinstance(sph, ShallowWaterSPH):
        assert np.all(p["volume"].values > 0.0) and np.all(p["depth"].values >= 0.0)


def assert_fields_sane(grid, open_node):
    for name in ("surface_water__depth", "surface_water__velocity", "surface_water__discharge",
                 "sediment__erosion_flux", "sediment__deposition_flux", "soil__depth"):
        if name in grid.at_node:
            a = grid.at_node[name]
            assert np.all(np.isfinite(a)), f"{name} not finite"
            assert np.all(a >= 0.0), f"{name} negative at node {int(np.flatnonzero(a < 0)[0])}"
    z = grid.at_node["topographic__elevation"]
    assert np.all(np.isfinite(z[open_node])), "topographic__elevation not finite at an open node"


# ------------------------------------------------------------------------------------ energy
G = 9.81


def total_energy(sph):
    """Mechanical energy [J per (kg/m^3) of water density in 2D: m^5/s^2; J in 3D].

    2D: the component's own :meth:`ShallowWaterSPH.energy` (kinetic on the
    surface, potential, hydrostatic). 3D: kinetic + potential m g z + the Tait
    internal energy m e(rho), e = (B / rho0) ((rho/rho0)^6 / 6 + rho0 / rho - 7/6),
    the integral of p / rho^2 from rho0 (zero at rest density, >= 0).
    """
    if isinstance(sph, ShallowWaterSPH):
        return float(sum(sph.energy()))
    p = sph.particles
    if p.sizes["particle"] == 0:
        return 0.0
    m = p["mass"].values
    v2 = p["u"].values ** 2 + p["v"].values ** 2 + p["w"].values ** 2
    rho0 = sph._rho0
    b = tait_coefficient(sph.sound_speed, rho0)
    r = p["density"].values / rho0
    e = b / rho0 * (r**6 / 6.0 + 1.0 / r - 7.0 / 6.0)
    return float(np.sum(m * (0.5 * v2 + G * p["z"].values + e)))


def energy_scale(sph, grid, open_node):
    """The energy [as :func:`total_energy`] the water could release: its total
    minus the potential energy it would have all at the lowest open bed."""
    z_min = float(grid.at_node["topographic__elevation"][open_node].min())
    if isinstance(sph, ShallowWaterSPH):
        mass = float(sph.particles["volume"].values.sum())
    else:
        mass = float(sph.particles["mass"].values.sum())
    return total_energy(sph) - G * mass * z_min


def energy_gain_bound(sph, scale):
    """Largest gain of energy [as :func:`total_energy`] in a step with no
    source: cfl^2 / 2 of the releasable energy ``scale``. Both models step
    with kick-drift-kick leapfrog, which conserves a shadow energy: the energy
    error of a mode of frequency omega stays within (omega dt)^2 / 8 of its
    energy. The fastest SPH mode has omega ~ c k_max with k_max ~ 2 / h, and the
    sub-step is at most cfl h / c, so omega dt <= 2 cfl: (2 cfl)^2 / 8 = cfl^2 / 2
    (4.5 % at the 2D default cfl of 0.3, 2 % at the 3D default of 0.2)."""
    return 0.5 * sph._cfl**2 * scale


# ------------------------------------------------------------------------------------- a run
def run_scene(scene):
    """Run a scene step by step with every check; returns a record of what was checked."""
    grid, sph = build(scene)
    kinds = classify_nodes(grid.status_at_node, grid.shape)
    open_node = grid.status_at_node != CLOSED
    porosity = sph._sediment.params.porosity if isinstance(sph, ShallowWaterSPH) else sph.porosity
    record = {"steps": 0, "energy_checks": 0, "max_gain": -np.inf}
    assert_particles_sane(sph, grid, kinds)
    for dt in scene.steps:
        before = snapshot(sph, grid)
        e0 = total_energy(sph)
        scale = energy_scale(sph, grid, open_node)
        z0 = np.array(grid.at_node["topographic__elevation"])
        ids0 = set(sph.particles["particle" if isinstance(sph, WaterSedimentSPH3D) else "id"].values.tolist())
        _, sed0 = budgets(sph)
        try:
            sph.run_one_step(dt)
        except _step_error() as err:
            assert_same(before, snapshot(sph, grid))
            pytest.fail(f"step {record['steps']} failed (state restored): {err}\n{scene.describe()}")
        record["steps"] += 1
        water, sediment = budgets(sph)
        assert_budget_closes(water, "water")
        assert_budget_closes(sediment, "sediment")
        exchange = (sediment["deposited"] - sed0["deposited"]) - (sediment["eroded"] - sed0["eroded"])
        dz = grid.at_node["topographic__elevation"] - z0
        bed_volume = float(np.sum(dz[open_node])) * (1.0 - porosity) * grid.dx * grid.dy
        gross = (sediment["deposited"] - sed0["deposited"]) + (sediment["eroded"] - sed0["eroded"])
        # z + dz rounds each changed node's elevation to its ulp: eps |z| per node
        z1 = grid.at_node["topographic__elevation"]
        rounding = np.finfo(float).eps * float(np.sum(np.abs(z1[open_node & (dz != 0.0)])))
        rounding *= (1.0 - porosity) * grid.dx * grid.dy
        assert abs(bed_volume - exchange) <= 1e-9 * gross + rounding, (
            f"bed change {bed_volume:.6e} m^3 is not the net deposit {exchange:.6e} m^3"
        )
        assert_particles_sane(sph, grid, kinds)
        assert_fields_sane(grid, open_node)
        ids1 = set(sph.particles["particle" if isinstance(sph, WaterSedimentSPH3D) else "id"].values.tolist())
        born = bool(ids1 - ids0)
        if not born and not np.any(dz != 0.0):
            gain = total_energy(sph) - e0
            record["energy_checks"] += 1
            record["max_gain"] = max(record["max_gain"], gain / scale if scale > 0 else 0.0)
            assert gain <= energy_gain_bound(sph, scale), (
                f"energy grew by {gain / scale:.3g} of {scale:.4g} in step {record['steps']} with no source"
            )
    return record


# ------------------------------------------------------------------------------------ the cases
KNOWN_2D = {}
"""Battery seeds that fail on a known defect, with the defect (strict xfail: each must fail until fixed)."""

FAST_2D = range(0, 24)
FAST_3D = range(0, 8)
SLOW_2D = range(24, 150)
SLOW_3D = range(8, 40)


def _cases(model, seeds, known, slow=False):
    marks = [pytest.mark.slow] if slow else []
    return [
        pytest.param(seed, marks=marks + ([pytest.mark.xfail(strict=True, reason=known[seed])] if seed in known else []),
                     id=f"{model}-{seed}")
        for seed in seeds
    ]


@pytest.mark.parametrize("seed", _cases("2d", FAST_2D, KNOWN_2D))
def test_random_scene_2d(seed):
    record = run_scene(random_scene(seed, "shallow_water"))
    assert record["steps"] == 4


@pytest.mark.parametrize("seed", _cases("3d", FAST_3D, {}))
def test_random_scene_3d(seed):
    record = run_scene(random_scene(seed, "water_sediment_3d"))
    assert record["steps"] == 3


@pytest.mark.parametrize("seed", _cases("2d", SLOW_2D, KNOWN_2D, slow=True))
def test_random_scene_2d_slow(seed):
    record = run_scene(random_scene(seed, "shallow_water"))
    assert record["steps"] == 4


@pytest.mark.parametrize("seed", _cases("3d", SLOW_3D, {}, slow=True))
def test_random_scene_3d_slow(seed):
    record = run_scene(random_scene(seed, "water_sediment_3d"))
    assert record["steps"] == 3


def test_the_battery_covers_every_feature():
    """The fast cases draw every bed feature, rain, sediment and channel mode on and off, both models."""
    scenes = [random_scene(s, "shallow_water") for s in FAST_2D] + [random_scene(s, "water_sediment_3d") for s in FAST_3D]
    features = {f for sc in scenes for f in sc.features}
    assert features == {"flat", "tilt", "noise", "pits", "steep_wall", "holes"}
    for model in ("shallow_water", "water_sediment_3d"):
        mine = [sc for sc in scenes if sc.model == model]
        assert {sc.rain is not None for sc in mine} == {True, False}
        assert {sc.sediment for sc in mine} == {True, False}
    assert {sc.channel_mode for sc in scenes if sc.model == "shallow_water"} == {True, False}
    assert any(sc.parameters["mannings_n"] == 0.0 for sc in scenes if sc.model == "shallow_water")
    assert any((sc.status == 1).any() or (sc.status == 2).any() for sc in scenes)  # outlets


def test_random_scene_is_reproducible():
    a, b = random_scene(7), random_scene(7)
    np.testing.assert_array_equal(a.elevation, b.elevation)
    np.testing.assert_array_equal(a.particles["x"], b.particles["x"])
    assert a.parameters == b.parameters
    c = random_scene(8)
    assert c.shape != a.shape or not np.array_equal(c.elevation, a.elevation)


# ------------------------------------------------------------------- minimal reproducers found
def _strip_in_a_box(closed_nodes):
    """A closed 7 x 12 box of 1 m nodes, flat, with extra CLOSED nodes (row, col), and a
    5 m x 1 m strip of 0.2 m of water at rest (spacing 0.5 m), frictionless and inviscid."""
    grid = RasterModelGrid((7, 12), xy_spacing=1.0)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.add_zeros("topographic__elevation", at="node")
    for row, col in closed_nodes:
        grid.status_at_node[row * 12 + col] = grid.BC_NODE_IS_CLOSED
    kwds = {"artificial_viscosity": 0.0}
    sph = ShallowWaterSPH(grid, mannings_n=0.0, particle_spacing=0.5, **kwds)
    x, y = np.meshgrid(np.arange(3.75, 8.5, 0.5), np.arange(2.75, 3.5, 0.5))
    sph.add_particles(x.ravel(), y.ravel(), 0.2 * 0.25)
    return sph


def _largest_energy_ratio(sph, duration=3.0, dt=0.05):
    e0 = sum(sph.energy())
    largest = 1.0
    for _ in range(int(round(duration / dt))):
        sph.run_one_step(dt)
        largest = max(largest, sum(sph.energy()) / e0)
    return largest


def test_energy_beside_a_straight_interior_wall():
    """The companion of the corner case: a wall across the whole box (no end
    inside the water) keeps the energy within the integrator's bound."""
    sph = _strip_in_a_box([(4, c) for c in range(1, 11)])
    assert _largest_energy_ratio(sph) <= 1.0 + 0.5 * sph._cfl**2


def test_energy_at_a_convex_wall_corner():
    """One CLOSED node (a NODATA hole) in a flat frictionless box: the dam-break
    strip's energy must stay within the integrator's bound, as beside a straight wall.
    Measured: largest E/E0 1.035 (1.467 when ghosts paired with particles that
    have no image across the same face; the rest are jumps at list builds)."""
    sph = _strip_in_a_box([(4, 6)])
    assert _largest_energy_ratio(sph) <= 1.0 + 0.5 * sph._cfl**2
