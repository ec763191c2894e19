"""ShallowWaterSPH checkpoints: save_state / from_state restart bitwise."""

import numpy as np
import pytest
import xarray as xr
from landlab import NodeStatus, RasterModelGrid
from landlab.components import LinearDiffuser

from landlab_sph.components import ShallowWaterSPH, WaterSedimentSPH3D
from landlab_sph.engine.particles import ParticleStore


def valley(shape=(9, 14), dx=5.0, origin=(0.0, 0.0)):
    """A bumpy V-shaped valley draining to one outlet, with a pond seeded in it."""
    grid = RasterModelGrid(shape, xy_spacing=dx, xy_of_lower_left=origin)
    x, y = grid.x_of_node - origin[0], grid.y_of_node - origin[1]
    z = 0.2 * np.abs(y - y.max() / 2.0) + 0.05 * (x.max() - x) + 0.2 * np.sin(x / 7.0) * np.cos(y / 5.0)
    grid.add_field("topographic__elevation", z, at="node")
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.status_at_node[grid.grid_coords_to_node_id(shape[0] // 2, shape[1] - 1)] = NodeStatus.FIXED_VALUE
    pond = (np.abs(x - 20.0) < 8.0) & (grid.status_at_node == NodeStatus.CORE)
    grid.add_field("surface_water__depth", np.where(pond, 0.15, 0.0), at="node")
    grid.add_zeros("water__unit_flux_in", at="node")
    return grid


PARAMS = dict(channel_area_threshold=200.0, runoff_particle_volume=0.05, mannings_n=0.04, seed=5)


def drive(sph, steps):
    """Steps ``(k, rate)``; the bed creeps before step 6."""
    grid = sph.grid
    for k, rate in steps:
        if k == 6:
            LinearDiffuser(grid, linear_diffusivity=2.0).run_one_step(1.0)
        grid.at_node["water__unit_flux_in"][:] = rate
        sph.run_one_step(7.0)


STEPS = [(k, 1e-4 * (1.0 + np.sin(k))) for k in range(10)]


def saved_state(sph, path):
    """The checkpoint of ``sph`` (:meth:`save_state`), loaded: every particle column with the ids and the
    next id, the budgets, counters and clocks, the runoff stores and generator, the bed and the tables."""
    sph.save_state(path)
    with xr.open_dataset(path) as ds:
        return ds.load()


def assert_same_state(a, b, tmp_path):
    """``a`` and ``b`` write the same checkpoint, bit for bit, and show the same particles."""
    sa, sb = saved_state(a, tmp_path / "a.nc"), saved_state(b, tmp_path / "b.nc")
    assert set(sa.attrs) == set(sb.attrs) and set(sa.data_vars) == set(sb.data_vars)
    for key in sa.attrs:
        assert np.array_equal(sa.attrs[key], sb.attrs[key]), key
    for name in sa.data_vars:
        assert np.array_equal(sa[name].values, sb[name].values), name
    assert a.particles.equals(b.particles)


def assert_same(a, b, tmp_path):
    assert a.number_of_particles == b.number_of_particles > 0
    assert_same_state(a, b, tmp_path)
    for name in ("surface_water__depth", "surface_water__velocity", "surface_water__discharge",
                 "topographic__elevation"):
        assert np.array_equal(a.grid.at_node[name], b.grid.at_node[name]), name
    assert a.water_budget == b.water_budget and a.time == b.time
    assert np.array_equal(a.runoff.store_at_node, b.runoff.store_at_node)
    for key in ("time", "discharge"):
        assert np.array_equal(a.outlet_hydrograph[key], b.outlet_hydrograph[key])


SEDIMENT = dict(erosion_coefficient=1e-5, critical_shear_stress=0.5, settling_velocity=0.01, porosity=0.4)


@pytest.mark.parametrize("extra", [{}, SEDIMENT], ids=["water", "sediment"])
def test_an_interrupted_run_continues_bitwise(tmp_path, extra):
    params = {**PARAMS, **extra}
    whole = ShallowWaterSPH(valley(), **params)
    drive(whole, STEPS)
    first = ShallowWaterSPH(valley(), **params)
    drive(first, STEPS[:4])
    first.save_state(tmp_path / "state.nc")
    grid = valley()  # a fresh grid, as in a new process
    grid.at_node["topographic__elevation"][:] = first.grid.at_node["topographic__elevation"]
    second = ShallowWaterSPH.from_state(grid, tmp_path / "state.nc")
    assert second.time == first.time and second.water_budget == first.water_budget
    assert np.array_equal(grid.at_node["surface_water__depth"], first.grid.at_node["surface_water__depth"])
    drive(second, STEPS[4:])
    assert_same(whole, second, tmp_path)
    assert whole.runoff.born > 0.0 and whole.water_budget["removed"] > 0.0
    if extra:
        assert whole.sediment_budget == second.sediment_budget and whole.sediment_budget["eroded"] > 0.0
        assert np.any(whole.particles.concentration > 0.0)
        for name in ("sediment__erosion_flux", "sediment__deposition_flux"):
            assert np.array_equal(whole.grid.at_node[name], second.grid.at_node[name]), name


def test_every_particle_column_is_saved(tmp_path):
    """Columns the store has (sediment, tracers, ...) travel with the state."""
    sph = ShallowWaterSPH(valley(), **PARAMS)
    drive(sph, STEPS[:2])
    st = sph._store
    spec = {name: st[name].dtype for name in st.fields}
    tagged = ParticleStore({**spec, "tracer": np.float64, "colour": (np.int32, (3,))})
    n = len(st)
    tagged.add(**{name: st[name] for name in st.fields}, tracer=np.linspace(0.0, 1.0, n),
               colour=np.arange(3 * n).reshape(n, 3))
    tagged.ids[:] = st.ids
    tagged._next_id = st.next_id
    sph._store = tagged
    sph.save_state(tmp_path / "s.nc")
    with xr.open_dataset(tmp_path / "s.nc") as ds:
        saved = {v[len("particle__"):] for v in ds.data_vars if v.startswith("particle__")}
    assert saved == set(tagged.fields) | {"id"}
    back = ShallowWaterSPH.from_state(valley(), tmp_path / "s.nc")
    assert np.array_equal(back._store["tracer"], tagged["tracer"])
    assert np.array_equal(back._store["colour"], tagged["colour"]) and back._store["colour"].dtype == np.int32
    assert np.array_equal(back._store.ids, st.ids)


@pytest.mark.parametrize(
    "grid, message",
    [
        (lambda: valley(shape=(9, 15)), r"grid: shape \(9, 15\) does not match the saved state's \(9, 14\)"),
        (lambda: valley(dx=4.0), r"grid: spacing \(4.0, 4.0\) does not match"),
        (lambda: valley(origin=(10.0, 0.0)), r"grid: origin \(10.0, 0.0\) does not match"),
    ],
)
def test_a_mismatched_grid_is_refused(tmp_path, grid, message):
    sph = ShallowWaterSPH(valley(), **PARAMS)
    sph.save_state(tmp_path / "s.nc")
    with pytest.raises(ValueError, match=message):
        ShallowWaterSPH.from_state(grid(), tmp_path / "s.nc")


def test_changed_status_and_foreign_files_are_refused(tmp_path):
    sph = ShallowWaterSPH(valley(), **PARAMS)
    sph.save_state(tmp_path / "s.nc")
    grid = valley()
    grid.status_at_node[grid.grid_coords_to_node_id(0, 5)] = NodeStatus.FIXED_VALUE
    with pytest.raises(ValueError, match="grid: status_at_node does not match"):
        ShallowWaterSPH.from_state(grid, tmp_path / "s.nc")
    xr.Dataset({"a": ("x", [1.0])}).to_netcdf(tmp_path / "other.nc")
    with pytest.raises(ValueError, match="is not a saved ShallowWaterSPH state"):
        ShallowWaterSPH.from_state(valley(), tmp_path / "other.nc")


def rewrite(src, dst, change):
    """Copy the checkpoint ``src`` to ``dst`` with ``change(dataset)`` applied."""
    with xr.open_dataset(src) as ds:
        ds = ds.load()
    change(ds)
    ds.to_netcdf(dst)


def test_a_state_of_another_format_version_is_refused(tmp_path):
    sph = ShallowWaterSPH(valley(), **PARAMS)
    sph.save_state(tmp_path / "s.nc")
    with xr.open_dataset(tmp_path / "s.nc") as ds:
        assert int(ds.attrs["format_version"]) == 2
    rewrite(tmp_path / "s.nc", tmp_path / "v1.nc", lambda ds: ds.attrs.update(format_version=1))
    with pytest.raises(ValueError, match="format_version 1, expected 2"):
        ShallowWaterSPH.from_state(valley(), tmp_path / "v1.nc")
    rewrite(tmp_path / "s.nc", tmp_path / "v0.nc", lambda ds: ds.attrs.pop("format_version"))
    with pytest.raises(ValueError, match="format_version none, expected 2"):
        ShallowWaterSPH.from_state(valley(), tmp_path / "v0.nc")


def _corrupt_x(ds):
    ds["particle__x"].values[3] = np.nan


def _move_into_wall(ds):
    ds["particle__y"].values[0] = -2.0  # the row of closed nodes at y = 0


def _drain_volume(ds):
    ds["particle__volume"].values[1] = 0.0


def _negative_store(ds):
    ds["node__runoff_store"].values[20] = -1e-3


@pytest.mark.parametrize(
    "change, message",
    [
        (_corrupt_x, r"particle column 'x' is not finite \(particle 3\)"),
        (_move_into_wall, r"x, y: particle 0 at .* is not inside an open cell of the grid \(a wall"),
        (_drain_volume, r"volume: expected values > 0 \[m\^3\], got 0.0 for particle 1"),
        (_negative_store, r"node runoff stores: expected finite values >= -5e-12 \[m\*\*3\]"),  # -1e-10 V_p
    ],
)
def test_invalid_restored_data_is_refused_and_leaves_no_new_fields(tmp_path, change, message):
    sph = ShallowWaterSPH(valley(), **PARAMS)
    drive(sph, STEPS[:2])
    sph.save_state(tmp_path / "s.nc")
    rewrite(tmp_path / "s.nc", tmp_path / "bad.nc", change)
    grid = valley()
    grid.delete_field("node", "surface_water__depth")  # an output field from_state would create
    before = {name: grid.at_node[name].copy() for name in grid.at_node}
    with pytest.raises(ValueError, match=message):
        ShallowWaterSPH.from_state(grid, tmp_path / "bad.nc")
    # channel mode ran a FlowAccumulator on the grid and the constructor made the output fields:
    # all gone again, the old fields unchanged
    assert set(grid.at_node) == set(before)
    for name, values in before.items():
        assert np.array_equal(grid.at_node[name], values), name


# ---------------------------------------------------------------- the 3D model
def basin():
    """A 0.8 m x 0.5 m basin tilted to its open east edge (an outlet), 0.1 m cells."""
    grid = RasterModelGrid((5, 8), xy_spacing=0.1)
    grid.set_closed_boundaries_at_grid_edges(False, True, True, True)
    grid.add_field("topographic__elevation", 0.05 * (0.7 - grid.x_of_node), at="node")
    grid.add_zeros("water__unit_flux_in", at="node")
    return grid


SEDIMENT_3D = dict(erosion_coefficient=1e-4, critical_shear_stress=0.01, settling_velocity=0.01, porosity=0.4)


def basin_model(grid, extra):
    sph = WaterSedimentSPH3D(grid, particle_spacing=0.025, channel_area_threshold=0.03, seed=3, **extra)
    s = 0.025
    k = (np.arange(8) + 0.5) * s
    X, Y, Z = (a.ravel() for a in np.meshgrid(0.45 + k, 0.05 + k[:6] * 2.0, 0.02 + k[:4], indexing="ij"))
    sph.add_particles(X, Y, Z, u=np.full(X.size, 0.5), concentration=np.full(X.size, 0.01 if extra else 0.0))  # heading for the outlet
    return sph


def drive_3d(sph, steps):
    """Steps of 0.01 s; no rain in steps 3 to 5, so that the pair tables of
    step 3 last into step 4 (a birth rebuilds them)."""
    for k in steps:
        sph.grid.at_node["water__unit_flux_in"][sph.grid.core_nodes] = 0.0 if 3 <= k <= 5 else 4e-2 * (1.0 + np.sin(k))
        sph.run_one_step(0.01)


def assert_same_3d(a, b, tmp_path):
    assert a.number_of_particles == b.number_of_particles > 0
    assert_same_state(a, b, tmp_path)
    for name in a.grid.at_node:
        assert np.array_equal(a.grid.at_node[name], b.grid.at_node[name]), name
    assert a.water_budget == b.water_budget and a.sediment_budget == b.sediment_budget
    assert a.time == b.time and a.table_builds == b.table_builds and a.guard_count == b.guard_count
    assert np.array_equal(a.runoff.store_at_node, b.runoff.store_at_node)
    for key in ("time", "discharge"):
        assert np.array_equal(a.outlet_hydrograph[key], b.outlet_hydrograph[key])


@pytest.mark.parametrize("extra", [{}, SEDIMENT_3D], ids=["water", "sediment"])
def test_3d_an_interrupted_run_continues_bitwise(tmp_path, extra):
    """Runoff born in channel mode, an outlet, pair tables kept between calls
    (water) or a bed moved by erosion and deposition (sediment)."""
    whole = basin_model(basin(), extra)
    drive_3d(whole, range(8))
    first = basin_model(basin(), extra)
    drive_3d(first, range(4))
    kept_tables = "array__table_positions" in saved_state(first, tmp_path / "state.nc")
    grid = basin()  # a copy of the grid, as in a new process
    grid.at_node["topographic__elevation"][:] = first.grid.at_node["topographic__elevation"]
    second = WaterSedimentSPH3D.from_state(grid, tmp_path / "state.nc")
    assert second.time == first.time and second.water_budget == first.water_budget
    assert np.array_equal(grid.at_node["surface_water__depth"], first.grid.at_node["surface_water__depth"])
    drive_3d(second, range(4, 8))
    assert_same_3d(whole, second, tmp_path)
    w = whole.water_budget
    assert whole.runoff.born > 0.0 and w["removed"] > 0.0 and abs(w["residual"]) < 1e-15
    if extra:
        assert whole.sediment_budget["eroded"] > 0.0 and whole.sediment_budget["deposited"] > 0.0
    else:
        assert kept_tables  # the restart went through the kept pair tables


def test_3d_a_state_is_refused_by_the_other_model_and_when_invalid(tmp_path):
    sph = basin_model(basin(), {})
    sph.save_state(tmp_path / "s.nc")
    with pytest.raises(ValueError, match="is not a saved ShallowWaterSPH state"):
        ShallowWaterSPH.from_state(basin(), tmp_path / "s.nc")
    rewrite(tmp_path / "s.nc", tmp_path / "bad.nc", lambda ds: ds["particle__rho"].values.__setitem__(2, -1.0))
    grid = basin()
    before = set(grid.at_node)
    with pytest.raises(ValueError, match=r"volume: expected values > 0 \[m\^3\], got -0.0156.* for particle 2"):
        WaterSedimentSPH3D.from_state(grid, tmp_path / "bad.nc")
    assert set(grid.at_node) == before


def test_a_long_term_run_interrupted_between_storms_ends_on_the_same_landscape(tmp_path):
    """A landscape run (issue 17): storms with dry spells, adaptive morphological
    factor, uplift and hillslope diffusion between storms. Saved between two storms
    and continued from the file on a fresh grid, it ends on the same landscape, bit
    for bit, with the same morphology record and budgets."""
    params = {**PARAMS, **SEDIMENT, "morphological_factor": 50.0, "bed_change_fraction": 0.1}
    storms = [(3e-4, 40.0), (0.0, 100.0), (2e-4, 40.0), (0.0, 100.0), (4e-4, 40.0), (0.0, 60.0)]

    def landscape(sph, storms):
        grid = sph.grid
        core = grid.status_at_node == NodeStatus.CORE
        diffuser = LinearDiffuser(grid, linear_diffusivity=0.05)
        for rate, duration in storms:
            grid.at_node["water__unit_flux_in"][:] = rate
            for _ in range(int(duration // 20.0)):
                sph.run_one_step(20.0)
            if rate == 0.0:  # between storms: uplift and creep
                grid.at_node["topographic__elevation"][core] += 1e-3
                diffuser.run_one_step(10.0 * duration)

    whole = ShallowWaterSPH(valley(), **params)
    landscape(whole, storms)
    first = ShallowWaterSPH(valley(), **params)
    landscape(first, storms[:2])
    first.save_state(tmp_path / "state.nc")
    grid = valley()
    grid.at_node["topographic__elevation"][:] = first.grid.at_node["topographic__elevation"]
    second = ShallowWaterSPH.from_state(grid, tmp_path / "state.nc")
    landscape(second, storms[2:])
    assert whole.morphology["limited_steps"] > 0 and whole.sediment_budget["eroded"] > 0.0
    assert whole.morphology == second.morphology
    assert whole.sediment_budget == second.sediment_budget
    assert_same(whole, second, tmp_path)
