"""ShallowWaterSPH sharing its grid with other Landlab components (issue 18).

``surface_water__depth`` is ``inout``: what other components take from it or
add to it between steps is taken from or given to the particles, with budget
entries; channel mode routes on a private grid and leaves the user's fields alone.
"""

import numpy as np
import pytest
from landlab import NodeStatus, RasterModelGrid
from landlab.components import FlowAccumulator

from landlab_sph.components import ShallowWaterSPH
from landlab_sph.engine.nodes import nodes_at
from landlab_sph.engine.runoff import RunoffSource
from landlab_sph.surface.losses import column_takes

CUT = np.array([33, 34, 44, 45, 56])  # core nodes of the 10 x 10 pond


def pond(depth=0.4, **kw):
    """Still water ``depth`` deep in a closed flat 10 x 10 box of 1 m cells, after one step."""
    grid = RasterModelGrid((10, 10), xy_spacing=1.0)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.add_zeros("topographic__elevation", at="node")
    d = grid.add_zeros("surface_water__depth", at="node")
    d[grid.core_nodes] = depth
    sph = ShallowWaterSPH(grid, mannings_n=0.02, **kw)
    sph.run_one_step(0.5)
    return grid, sph


def node_under(grid, sph):
    p = sph.particles
    return nodes_at(p.x.values, p.y.values, float(grid.x_of_node[0]), float(grid.y_of_node[0]), grid.dx, grid.dy,
                    *grid.shape)


# ------------------------------------------------------------------ engine
def test_column_takes_meets_each_nodes_demand_from_its_own_columns():
    """Random columns over 6 nodes: each node's columns give min(demand, what they hold) to round-off,
    area-weighted (V/d) where no column is used up, and nothing from another node's columns."""
    rng = np.random.default_rng(3)
    k = 200
    volume = rng.uniform(0.01, 1.0, k)
    depth = rng.uniform(0.05, 1.0, k)
    node = rng.integers(0, 6, k)
    held = np.bincount(node, weights=volume, minlength=7)  # node 6 has no columns
    demand = np.array([0.1, 0.5, 0.9, 1.5, 0.0, 2.0, 0.3]) * np.append(held[:6], 1.0)
    taken, short = column_takes(volume, depth, node, demand)
    got = np.bincount(node, weights=taken, minlength=7)
    assert np.all(taken >= 0.0) and np.all(taken <= volume)
    np.testing.assert_allclose(got, np.minimum(demand, held), rtol=1e-13, atol=0.0)
    np.testing.assert_allclose(short, np.maximum(demand - held, 0.0), rtol=1e-13, atol=1e-15)
    assert short[6] == demand[6]
    # the whole demand of node 3 (1.5 x its water) and 5 (2 x): all its columns used up, exactly
    assert np.all(taken[np.isin(node, [3, 5])] == volume[np.isin(node, [3, 5])])
    # node 0 asks for 10 %: no column runs dry, each gives the same depth (taken / area)
    at0 = node == 0
    drop = taken[at0] / (volume[at0] / depth[at0])
    np.testing.assert_allclose(drop, drop[0], rtol=1e-12)


def test_runoff_source_give_is_born_and_counted():
    """Water given to the stores is born in particle volumes, routed like
    runoff (to an outlet it passes at once), none on a wall; the source's budget closes."""
    kind = np.array([0, 0, 1, 2], dtype=np.int8)  # open, open, wall, outlet
    src = RunoffSource(4, 2.0, 0.25, node_kind=kind, receiver=np.array([1, 1, 2, 3]),
                       is_channel=np.array([False, True, False, False]))
    given = src.give(np.array([0.3, 0.4, 5.0, 0.2]))
    assert given == pytest.approx(0.9, rel=1e-15) and src.given == given
    nodes, volumes = src.step(np.zeros(4), 1.0)
    assert nodes.tolist() == [1, 1] and volumes.tolist() == [0.25, 0.25]  # 0.7 at node 1: two births
    b = src.budget
    assert b["passed"] == pytest.approx(0.2, rel=1e-15) and b["stored"] == pytest.approx(0.2, rel=1e-14)
    assert abs(b["residual"]) < 1e-15
    with pytest.raises(ValueError, match="volume_at_node"):
        src.give(np.array([0.0, -1.0, 0.0, 0.0]))


# --------------------------------------------------------- the shared depth
def test_a_cut_of_the_depth_is_taken_from_the_particles_over_the_nodes():
    """Another component takes 30 % of the depth at five nodes between steps:
    the particles over those nodes lose exactly that volume (x cell area), no
    other particle loses any, ``taken_by_grid`` counts it, the budget closes."""
    grid, sph = pond()
    d = grid.at_node["surface_water__depth"]
    b0 = sph.water_budget
    p0 = sph.particles
    under = node_under(grid, sph)
    cut = 0.3 * d[CUT]
    d[CUT] -= cut
    # no motion: a step short enough that the pond stays where it is, to see each particle's loss
    sph.run_one_step(1e-9)
    b1 = sph.water_budget
    asked = float(np.sum(cut)) * grid.dx * grid.dy
    assert b1["taken_by_grid"] == pytest.approx(asked, rel=1e-13)
    assert b0["in_particles"] - b1["in_particles"] == pytest.approx(asked, rel=1e-12)
    assert abs(b1["residual"]) < 1e-12 * b1["added"]
    assert b1["removed"] == b1["at_outlets"] + b1["infiltrated"] + b1["evaporated"] + b1["taken_by_grid"]
    p1 = sph.particles
    assert np.array_equal(p1.id.values, p0.id.values)
    lost = p0.volume.values - p1.volume.values
    over = np.isin(under, CUT)
    assert np.all(lost[~over] == 0.0) and np.all(lost[over] > 0.0)
    for n, c in zip(CUT, cut):
        assert np.sum(lost[under == n]) == pytest.approx(c * grid.dx * grid.dy, rel=1e-11)
    # and on: the budget stays closed while the water moves
    sph.run_one_step(0.5)
    assert abs(sph.water_budget["residual"]) < 1e-12 * b1["added"]


def test_a_cut_where_no_particle_is_over_the_node_comes_from_its_runoff_store():
    """The depth of a particle at node 44 reaches into cell 45, whose runoff
    store holds 0.01 m^3 (below a particle volume): setting the depth at 45 to
    0 takes from that store what was asked, up to what it holds; the particle,
    over another node, keeps its water."""
    grid, sph = pond(depth=0.0)
    rate = grid.add_zeros("water__unit_flux_in", at="node")
    rate[45] = 0.01 / 0.5  # 0.01 m^3 in 0.5 s on the 1 m^2 cell; a particle is 0.025 m^3
    sph.run_one_step(0.5)
    assert sph.number_of_particles == 0 and sph.water_budget["in_node_stores"] == pytest.approx(0.01, rel=1e-12)
    rate[45] = 0.0
    sph.add_particles([4.0], [4.0], 0.2)
    sph.run_one_step(1e-9)
    d = grid.at_node["surface_water__depth"]
    asked = d[45] * grid.dx * grid.dy
    assert asked > 0.0
    d[45] = 0.0
    sph.run_one_step(1e-9)
    b = sph.water_budget
    assert b["taken_by_grid"] == pytest.approx(min(asked, 0.01), rel=1e-12)
    assert b["in_node_stores"] == pytest.approx(0.01 - min(asked, 0.01), abs=1e-15)
    assert sph.particles.volume.values.tolist() == [0.2]
    assert abs(b["residual"]) < 1e-12 * b["added"]


def test_water_added_to_the_depth_is_born_as_particles_within_the_step():
    """An increase of 0.2 m at five nodes: 0.2 m^3 each given to the node stores
    and born at once as particles of 0.025 m^3 over those nodes; the budget closes."""
    grid, sph = pond()
    d = grid.at_node["surface_water__depth"]
    b0 = sph.water_budget
    n0 = sph.number_of_particles
    d[CUT] += 0.2
    sph.run_one_step(1e-9)
    b1 = sph.water_budget
    assert b1["given_by_grid"] == pytest.approx(5 * 0.2, rel=1e-13)
    assert b1["added"] - b0["added"] == pytest.approx(1.0, rel=1e-13)
    assert b1["in_particles"] - b0["in_particles"] == pytest.approx(1.0, rel=1e-12)
    assert b1["in_node_stores"] < 1e-12 and sph.number_of_particles == n0 + 5 * 8
    ids = sph.particles.id.values
    born = node_under(grid, sph)[ids >= ids.max() - 39]
    assert np.bincount(born, minlength=grid.number_of_nodes)[CUT].tolist() == [8] * 5
    assert abs(b1["residual"]) < 1e-12 * b1["added"]


def test_a_step_with_the_depth_untouched_is_bitwise_the_same():
    """Untouched (or rewritten with its own values), the field changes nothing:
    the same particles bit for bit as a run whose sharing is switched off."""
    runs = []
    for share in (True, False):
        grid, sph = pond()
        if not share:
            sph._shared.exchange = lambda *args: None
        d = grid.at_node["surface_water__depth"]
        for _ in range(3):
            d[:] = d.copy()
            sph.run_one_step(0.5)
        runs.append((sph.particles, sph.water_budget))
    assert runs[0][0].equals(runs[1][0]) and runs[0][1] == runs[1][1]
    assert runs[0][1]["taken_by_grid"] == 0.0 and runs[0][1]["given_by_grid"] == 0.0


def test_a_negative_depth_is_a_clear_error_and_changes_nothing():
    grid, sph = pond()
    d = grid.at_node["surface_water__depth"]
    d[CUT[0]] = -0.1
    before = (sph.particles.copy(deep=True), sph.water_budget, d.copy())
    with pytest.raises(ValueError, match=r"^surface_water__depth"):
        sph.run_one_step(0.5)
    assert sph.particles.equals(before[0]) and sph.water_budget == before[1]
    assert np.array_equal(d, before[2])


def test_the_change_survives_a_checkpoint(tmp_path):
    """A cut made before save_state is honoured by the restored component as by the original."""
    grid, sph = pond()
    grid.at_node["surface_water__depth"][CUT] *= 0.7
    sph.save_state(tmp_path / "s.nc")
    grid2 = RasterModelGrid((10, 10), xy_spacing=1.0)
    grid2.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid2.add_zeros("topographic__elevation", at="node")
    again = ShallowWaterSPH.from_state(grid2, tmp_path / "s.nc")
    for comp in (sph, again):
        comp.run_one_step(0.5)
    assert again.water_budget == sph.water_budget and again.particles.equals(sph.particles)
    assert sph.water_budget["taken_by_grid"] > 0.0


# ------------------------------------------------------------ channel mode
def valley(shape=(9, 14), dx=5.0):
    grid = RasterModelGrid(shape, xy_spacing=dx)
    yc = grid.y_of_node.max() / 2.0
    grid.add_field("topographic__elevation",
                   0.2 * np.abs(grid.y_of_node - yc) + 0.05 * (grid.x_of_node.max() - grid.x_of_node), at="node")
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.status_at_node[grid.grid_coords_to_node_id(shape[0] // 2, shape[1] - 1)] = NodeStatus.FIXED_VALUE
    return grid


def test_channel_mode_adds_only_its_output_fields_to_the_grid():
    """Channel mode routes on a private grid: after construction, steps and a
    reroute (the bed changed), the grid's fields are the user's plus the
    component's declared outputs, and the user's fields other than those are
    bitwise unchanged."""
    grid = valley()
    grid.add_full("water__unit_flux_in", 1e-3, at="node")
    grid.add_ones("user__field", at="node")
    before = {name: grid.at_node[name].copy() for name in grid.at_node}
    sph = ShallowWaterSPH(grid, channel_area_threshold=8 * 25.0, runoff_particle_volume=0.05)
    sph.run_one_step(1.0)
    grid.at_node["topographic__elevation"][grid.core_nodes[:5]] += 0.01
    before["topographic__elevation"] = grid.at_node["topographic__elevation"].copy()
    sph.run_one_step(1.0)
    outputs = {name for name, meta in ShallowWaterSPH._info.items() if "out" in meta["intent"]}
    assert set(grid.at_node) - set(before) <= outputs
    assert set(grid.at_node) - set(before) == {"surface_water__depth", "surface_water__velocity",
                                               "surface_water__discharge"}
    for name in set(before) - outputs:
        assert np.array_equal(grid.at_node[name], before[name]), name
    assert sph.number_of_particles > 0


def test_channel_mode_leaves_the_users_flow_accumulator_fields_alone():
    """With the user's FlowAccumulator fields on the grid, the component reads
    them and writes none of them (nor its discharge over theirs but as its
    own output, depth x speed x dx)."""
    grid = valley()
    grid.add_full("water__unit_flux_in", 1e-3, at="node")
    FlowAccumulator(grid, flow_director="D8").run_one_step()
    routing = {name: grid.at_node[name].copy() for name in grid.at_node
               if name not in ("surface_water__discharge", "water__unit_flux_in")}
    sph = ShallowWaterSPH(grid, channel_area_threshold=8 * 25.0, runoff_particle_volume=0.05)
    for _ in range(2):
        sph.run_one_step(1.0)
    for name, values in routing.items():
        assert np.array_equal(grid.at_node[name], values), name
    q = grid.at_node["surface_water__discharge"]
    d, u = grid.at_node["surface_water__depth"], grid.at_node["surface_water__velocity"]
    assert q.any() and np.array_equal(q, d * u * grid.dx)


# ------------------------------------------------- sediment with Landlab's names
def test_sediment_outflux_integrates_to_the_sediment_budgets_outflow():
    """Water eroding a flume runs out at its right edge: the time integral of
    ``sediment__outflux`` [m^3/s] (Landlab's name and units) over the run is
    the grain volume the sediment budget counts out at the outlets, to
    round-off; the field is 0 at every node but the outlets."""
    grid = RasterModelGrid((5, 12), xy_spacing=1.0)
    grid.set_closed_boundaries_at_grid_edges(False, True, True, True)
    grid.add_field("topographic__elevation", 0.05 * (11.0 - grid.x_of_node), at="node")
    d = grid.add_zeros("surface_water__depth", at="node")
    d[grid.core_nodes] = 0.1
    sph = ShallowWaterSPH(grid, mannings_n=0.03, erosion_coefficient=2e-5, grain_size=2e-4)
    assert ShallowWaterSPH._info["sediment__outflux"]["units"] == "m**3/s"
    outlet = grid.status_at_node == NodeStatus.FIXED_VALUE
    out = 0.0
    dt = 0.5
    for _ in range(8):
        sph.run_one_step(dt)
        q = grid.at_node["sediment__outflux"]
        assert np.all(q[~outlet] == 0.0) and np.all(q >= 0.0)
        out += float(np.sum(q)) * dt
    s = sph.sediment_budget
    at_outlets = s["removed"] - s["deposited"]
    assert at_outlets > 0.1 * s["eroded"] > 0.0  # 0.0078 of 0.032 m^3 eroded
    assert out == pytest.approx(at_outlets, rel=1e-12)
    assert abs(s["residual"]) < 1e-12 * s["added"]


# ---------------------------------------------------------------- rainfall
def test_rainfall_to_runoff_converts_precipitation_distributions_mm_per_hour():
    """PrecipitationDistribution's storm intensity (``rainfall__flux`` at the
    grid, mm/h) becomes ``water__unit_flux_in`` = I / 3.6e6 m/s at every node:
    36 mm/h is 1e-5 m/s; a node field (SpatialPrecipitationDistribution) node by node."""
    from landlab.components import PrecipitationDistribution

    import landlab_sph

    grid = RasterModelGrid((4, 5), xy_spacing=10.0)
    precip = PrecipitationDistribution(grid, mean_storm_duration=1.0, mean_interstorm_duration=2.0,
                                       mean_storm_depth=10.0, total_t=20.0, random_seed=3)
    seen = 0
    for _, intensity in precip.yield_storm_interstorm_duration_intensity():
        rate = landlab_sph.rainfall_to_runoff(grid)
        assert float(np.asarray(grid.at_grid["rainfall__flux"]).ravel()[0]) == intensity
        assert np.all(rate == intensity / 3.6e6) and rate is grid.at_node["water__unit_flux_in"]
        seen += intensity > 0.0
    assert seen >= 2
    grid.at_grid["rainfall__flux"] = 36.0
    assert np.all(landlab_sph.rainfall_to_runoff(grid) == 1e-5)
    grid.add_field("rainfall__flux", np.arange(20.0) * 3.6, at="node")  # the node field wins
    assert np.allclose(landlab_sph.rainfall_to_runoff(grid), np.arange(20.0) * 1e-6, rtol=1e-15, atol=0.0)
    grid.at_node["rainfall__flux"][3] = -1.0
    with pytest.raises(ValueError, match="^rainfall__flux: expected finite values >= 0"):
        landlab_sph.rainfall_to_runoff(grid)


# ------------------------------------------- SoilInfiltrationGreenAmpt on the same grid
def test_green_ampt_on_the_same_grid_takes_what_it_reports():
    """SoilInfiltrationGreenAmpt and ShallowWaterSPH on one grid, alternating:
    the volume Landlab's component reports infiltrated (the change of
    ``soil_water_infiltration__depth`` x cell area) is the water budget's
    ``taken_by_grid`` to round-off, it left the particles, and the budget closes."""
    from landlab.components import SoilInfiltrationGreenAmpt

    grid, sph = pond(depth=0.2)
    soil = grid.add_full("soil_water_infiltration__depth", 0.01, at="node")
    ga = SoilInfiltrationGreenAmpt(grid, hydraulic_conductivity=1e-5, soil_type="sandy loam")
    soil0 = soil.copy()
    in_particles0 = sph.water_budget["in_particles"]
    for _ in range(6):
        ga.run_one_step(5.0)
        sph.run_one_step(5.0)  # takes what the soil took in the 5 s before
    reported = float(np.sum(soil - soil0)) * grid.dx * grid.dy
    b = sph.water_budget
    assert reported > 0.01 * in_particles0  # 0.15 m^3 of the 12.8 m^3 pond
    assert b["taken_by_grid"] == pytest.approx(reported, rel=1e-12)
    assert in_particles0 - b["in_particles"] == pytest.approx(reported, rel=1e-11)
    assert abs(b["residual"]) < 1e-12 * b["added"]


def test_a_failed_step_leaves_the_cut_to_the_next_one():
    """A step that fails after taking a cut puts everything back (particles,
    budget, the user's cut field); the next step takes the cut once."""
    import landlab_sph

    grid, sph = pond()
    d = grid.at_node["surface_water__depth"]
    d[CUT] *= 0.7
    cut_field = d.copy()
    asked = float(np.sum(sph._shared.written[CUT] - d[CUT])) * grid.dx * grid.dy
    before = (sph.particles.copy(deep=True), sph.water_budget)

    def fail(dt):
        raise FloatingPointError("injected")

    sph._step = fail
    with pytest.raises(landlab_sph.SPHStepError):
        sph.run_one_step(0.5)
    assert sph.particles.equals(before[0]) and sph.water_budget == before[1]
    assert np.array_equal(d, cut_field)
    del sph._step
    sph.run_one_step(0.5)
    assert sph.water_budget["taken_by_grid"] == pytest.approx(asked, rel=1e-13)
