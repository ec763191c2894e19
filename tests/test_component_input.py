"""Both components at the door and when a step fails (issue 14, items 2 and 3;
issue 15, one vocabulary): the same bad input gives the same error in both,
naming the parameter; a failed constructor adds no field to the grid; any
error inside a step restores the state and raises SPHStepError."""

import inspect
import warnings

import numpy as np
import pytest
from landlab import HexModelGrid, RasterModelGrid

from landlab_sph import SPHStepError
from landlab_sph.components import ShallowWaterSPH, WaterSedimentSPH3D
from landlab_sph.components import _checks as checks

COMPONENTS = [ShallowWaterSPH, WaterSedimentSPH3D]
SPACING = {ShallowWaterSPH: 0.5, WaterSedimentSPH3D: 0.1}  # particle spacing on 1 m / 0.2 m cells
DX = {ShallowWaterSPH: 1.0, WaterSedimentSPH3D: 0.2}


def box(cls, n=6, depth=0.0):
    """A closed flat box of n x n nodes, with ``depth`` [m] of water on its core."""
    grid = RasterModelGrid((n, n), xy_spacing=DX[cls])
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.add_zeros("topographic__elevation", at="node")
    if depth:
        grid.add_zeros("surface_water__depth", at="node")[grid.core_nodes] = depth
    return grid


def field_names(grid):
    return {at: sorted(grid[at].keys()) for at in grid.groups}


def keywords(cls):
    return {p.name: p.default for p in list(inspect.signature(cls.__init__).parameters.values())[2:]}


def numeric_keywords(cls):
    """Keywords whose default is a number (None is then not allowed), but the seed."""
    return [name for name, d in keywords(cls).items()
            if isinstance(d, (int, float)) and not isinstance(d, bool) and name != "seed"]


# ------------------------------------------------------------ one vocabulary
def test_the_components_share_the_agreed_names():
    """Issue 15: same meaning, same name; no old name is left."""
    shared = {"particle_spacing", "smoothing_factor", "artificial_viscosity", "gravity", "cfl", "grain_size",
              "sediment_density", "settling_velocity", "sediment_diffusivity", "erosion_coefficient",
              "critical_shear_stress", "erosion_exponent", "porosity", "neighbour_skin", "seed"}
    for cls in COMPONENTS:
        names = set(keywords(cls))
        assert shared <= names, (cls.__name__, shared - names)
        assert not names & {"smoothing_ratio", "erodibility", "grain_diameter", "viscosity", "runoff_seed"}


@pytest.mark.parametrize("cls", COMPONENTS)
def test_budget_keys_and_their_identities(cls):
    grid = box(cls, depth=0.3)
    comp = cls(grid, particle_spacing=SPACING[cls])
    w, s = comp.water_budget, comp.sediment_budget
    assert list(w) == ["added", "removed", "stored", "residual", "runoff", "at_outlets", "infiltrated", "evaporated",
                       "in_particles", "in_node_stores", "given_by_grid", "taken_by_grid"]
    assert w["removed"] == w["at_outlets"] + w["infiltrated"] + w["evaporated"] + w["taken_by_grid"]
    assert list(s)[:7] == ["added", "removed", "stored", "residual", "eroded", "deposited", "suspended"]
    assert w["residual"] == w["added"] - w["removed"] - w["stored"]
    assert w["stored"] == w["in_particles"] + w["in_node_stores"]
    assert s["residual"] == s["added"] - s["removed"] - s["stored"] and s["stored"] == s["suspended"]
    assert w["added"] == pytest.approx(16 * DX[cls] ** 2 * 0.3, rel=1e-12)


# --------------------------------------------------------------- bad values
@pytest.mark.parametrize("cls", COMPONENTS)
@pytest.mark.parametrize("bad", ["abc", None, True, [1.0], 1j])
def test_non_numbers_name_the_parameter(cls, bad):
    """'abc', None, booleans, lists and complex numbers for every numeric
    keyword are a ValueError that names it."""
    for name in numeric_keywords(cls):
        with pytest.raises(ValueError, match=f"^{name}: expected"):
            cls(box(cls), **{name: bad})


@pytest.mark.parametrize("cls", COMPONENTS)
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, -1.0])
def test_shared_parameters_refuse_the_same_values(cls, bad):
    """The keywords both components take refuse non-finite and negative values alike."""
    for name in ("particle_spacing", "smoothing_factor", "artificial_viscosity", "cfl", "grain_size",
                 "sediment_density", "settling_velocity", "sediment_diffusivity", "erosion_coefficient",
                 "critical_shear_stress", "erosion_exponent", "porosity", "neighbour_skin"):
        with pytest.raises(ValueError, match=f"^{name}: expected"):
            cls(box(cls), **{name: bad})


@pytest.mark.parametrize("cls", COMPONENTS)
def test_seed_is_an_integer_or_none(cls):
    for bad in (1.5, -1, "1", True):
        with pytest.raises(ValueError, match="^seed: expected an integer >= 0"):
            cls(box(cls), seed=bad)
    cls(box(cls), seed=None)
    cls(box(cls), seed=np.int64(3))


@pytest.mark.parametrize("cls", COMPONENTS)
def test_non_raster_grid_is_a_type_error(cls):
    grid = HexModelGrid((5, 5))
    grid.add_zeros("topographic__elevation", at="node")
    with pytest.raises(TypeError, match="^grid: .* needs a RasterModelGrid"):
        cls(grid)


@pytest.mark.parametrize("cls", COMPONENTS)
@pytest.mark.parametrize("dt", ["x", None, True, 0.0, -1.0, np.nan, np.inf])
def test_bad_dt_names_dt(cls, dt):
    comp = cls(box(cls))
    with pytest.raises(ValueError, match="^dt: expected a finite number > 0"):
        comp.run_one_step(dt)


# ---------------------------------------------------------- silent acceptance
@pytest.mark.parametrize("cls", COMPONENTS)
def test_looped_and_all_closed_grids_are_refused_before_any_field(cls):
    grid = box(cls)
    grid.status_at_node[:] = grid.BC_NODE_IS_CLOSED
    before = field_names(grid)
    with pytest.raises(ValueError, match="status_at_node: every node is CLOSED"):
        cls(grid)
    assert field_names(grid) == before
    grid = box(cls)
    grid.status_at_node[grid.nodes[0, 2]] = grid.BC_NODE_IS_LOOPED
    with pytest.raises(ValueError, match="status_at_node: LOOPED"):
        cls(grid)
    assert field_names(grid) == before


@pytest.mark.parametrize("cls", COMPONENTS)
def test_status_change_after_construction_is_an_error_that_changes_nothing(cls):
    grid = box(cls, depth=0.2)
    comp = cls(grid, particle_spacing=SPACING[cls])
    comp.run_one_step(0.01)
    before = comp.particles.copy(deep=True)
    fields = {k: grid.at_node[k].copy() for k in grid.at_node}
    grid.status_at_node[grid.nodes[2, 2]] = grid.BC_NODE_IS_CLOSED  # a node under the water
    with pytest.raises(ValueError, match=f"status_at_node: changed at 1 node.*creating {cls.__name__}"):
        comp.run_one_step(0.01)
    assert comp.particles.identical(before)
    for k, v in fields.items():
        np.testing.assert_array_equal(grid.at_node[k], v)


@pytest.mark.parametrize("bad", [np.nan, -0.1])
def test_3d_soil_depth_is_checked(bad):
    grid = box(WaterSedimentSPH3D)
    soil = grid.add_ones("soil__depth", at="node")
    soil[8] = bad
    with pytest.raises(ValueError, match="^soil__depth: expected finite values >= 0.*at node 8"):
        WaterSedimentSPH3D(grid)
    soil[8] = 1.0
    sph = WaterSedimentSPH3D(grid)
    soil[9] = bad  # another component broke the field between steps
    with pytest.raises(ValueError, match="^soil__depth:.*at node 9"):
        sph.run_one_step(0.01)


@pytest.mark.parametrize("cls", COMPONENTS)
def test_concentration_bound_is_one_minus_porosity(cls):
    grid = box(cls)
    comp = cls(grid, porosity=0.4)
    x = y = 2.5 * DX[cls]
    pos = (x, y, 0.1 * DX[cls]) if cls is WaterSedimentSPH3D else (x, y, 0.01)
    with pytest.raises(ValueError, match=r"^concentration: expected values in \[0, 0.6\]"):
        comp.add_particles(*pos, concentration=0.61)
    assert comp.number_of_particles == 0
    comp.add_particles(*pos, concentration=0.6)
    assert comp.number_of_particles == 1


def test_3d_warns_for_an_initial_depth_too_thin_to_seed():
    """0.2 m of water at 0.25 m spacing holds no particle layer: a warning names
    the field and the spacing it would need; a thick enough depth is silent."""
    grid = RasterModelGrid((5, 5), xy_spacing=1.0)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.add_zeros("topographic__elevation", at="node")
    depth = grid.add_zeros("surface_water__depth", at="node")
    depth[grid.core_nodes] = 0.2
    depth[grid.nodes[2, 2]] = 0.5  # one node deep enough for two layers
    with pytest.warns(UserWarning, match=r"surface_water__depth: 8 wet node\(s\).*particle_spacing = 0.25 m"
                                         r".*1.6 m\^3 of water dropped.*at most about 0.2 m"):
        sph = WaterSedimentSPH3D(grid, particle_spacing=0.25)
    assert sph.water_budget["added"] == pytest.approx(2 * 16 * 0.25**3, rel=1e-12)
    grid.at_node["surface_water__depth"][:] = 0.0
    grid.at_node["surface_water__depth"][grid.core_nodes] = 0.25
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sph = WaterSedimentSPH3D(grid, particle_spacing=0.25)
    assert not [w for w in caught if "surface_water__depth" in str(w.message)]
    assert sph.water_budget["added"] == pytest.approx(9 * 1.0 * 0.25, rel=1e-12)


# ------------------------------------------------------- nothing half-written
def test_2d_failed_constructor_adds_no_field():
    """Issue 14: a bad runoff_particle_volume with erosion on used to leave the
    sediment flux fields; a failure after the routing (channel mode) leaves
    none of the routing fields either."""
    grid = box(ShallowWaterSPH, depth=0.2)
    grid.status_at_node[grid.nodes[2, 0]] = grid.BC_NODE_IS_FIXED_VALUE
    before = field_names(grid)
    with pytest.raises(ValueError, match="^runoff_particle_volume"):
        ShallowWaterSPH(grid, erosion_coefficient=1e-5, runoff_particle_volume=-1.0)
    assert field_names(grid) == before


@pytest.mark.parametrize("cls", COMPONENTS)
def test_failure_late_in_the_constructor_removes_the_fields_it_added(cls, monkeypatch):
    """Whatever fails after the checks (here: seeding, made to fail), the
    fields created so far (outputs, routing) are removed; the user's stay."""
    grid = box(cls, depth=0.2)
    grid.status_at_node[grid.nodes[2, 0]] = grid.BC_NODE_IS_FIXED_VALUE
    before = field_names(grid)
    depth = grid.at_node["surface_water__depth"].copy()

    def fail(self, depth):
        raise RuntimeError("seeding failed")

    monkeypatch.setattr(cls, "_seed_from_depth", fail)
    kw = {"channel_area_threshold": 2.0} if cls is ShallowWaterSPH else {}
    with pytest.raises(RuntimeError, match="seeding failed"):
        cls(grid, erosion_coefficient=1e-5, **kw)
    assert field_names(grid) == before
    np.testing.assert_array_equal(grid.at_node["surface_water__depth"], depth)


@pytest.mark.parametrize("cls", [WaterSedimentSPH3D])
def test_3d_bad_initial_depth_adds_no_field(cls):
    grid = box(cls, depth=0.2)
    grid.at_node["surface_water__depth"][8] = np.nan
    before = field_names(grid)
    with pytest.raises(ValueError, match="^surface_water__depth:.*at node 8"):
        cls(grid)
    assert field_names(grid) == before


def _particle_state(comp):
    """The particles' own state, by id (2D: the derived depth and h are
    recomputed after a restore, over fresh pair lists, equal to round-off)."""
    ds = comp.particles
    order = np.argsort(ds["id"].values)
    names = ["x", "y", "u", "v", "volume", "concentration"] if isinstance(comp, ShallowWaterSPH) else list(ds)
    return {name: ds[name].values[order] for name in ["id", *names]}


def _state(comp, grid):
    return (_particle_state(comp), dict(comp.water_budget), dict(comp.sediment_budget),
            {k: grid.at_node[k].copy() for k in grid.at_node})


def _assert_state(comp, grid, state):
    particles, water, sediment, fields = state
    now = _particle_state(comp)
    assert list(now) == list(particles)
    for name, values in particles.items():
        np.testing.assert_array_equal(now[name], values, err_msg=name)
    assert comp.water_budget == water and comp.sediment_budget == sediment
    assert sorted(grid.at_node) == sorted(fields)
    for k, v in fields.items():
        np.testing.assert_array_equal(grid.at_node[k], v, err_msg=k)


SUBSTEP = {ShallowWaterSPH: "_step", WaterSedimentSPH3D: "_substep"}


@pytest.mark.parametrize("cls", COMPONENTS)
@pytest.mark.parametrize("error", [RuntimeError("engine broke"), IndexError("index 7 is out of bounds")])
def test_an_engine_error_inside_a_step_restores_the_state(cls, error, monkeypatch):
    """Two sub-steps run (particles moved, sediment exchanged, runoff born),
    then the third raises: SPHStepError with the error as its cause, and
    particles, budgets, clock, hydrograph and grid fields as before."""
    grid = box(cls, depth=0.2)
    grid.status_at_node[grid.nodes[2, 0]] = grid.BC_NODE_IS_FIXED_VALUE
    grid.add_ones("soil__depth", at="node")
    grid.add_full("water__unit_flux_in", 1e-3, at="node")
    comp = cls(grid, particle_spacing=SPACING[cls], erosion_coefficient=1e-4, critical_shear_stress=0.0)
    comp.add_particles(*((0.41, 0.43, 0.3) if cls is WaterSedimentSPH3D else (2.1, 2.1, 0.05)),
                       u=0.3, concentration=0.01)
    comp.run_one_step(0.02)
    state = _state(comp, grid)
    hydrograph = comp.outlet_hydrograph["time"].size if cls is ShallowWaterSPH else None
    calls = []
    original = getattr(comp, SUBSTEP[cls])

    def failing(dt):
        calls.append(dt)
        if len(calls) == 3:
            raise error
        original(dt)

    monkeypatch.setattr(comp, SUBSTEP[cls], failing)
    with pytest.raises(SPHStepError, match=f"{cls.__name__}: step failed \\({type(error).__name__}: ") as info:
        comp.run_one_step(10.0)
    assert info.value.__cause__ is error and len(calls) == 3
    _assert_state(comp, grid, state)
    if cls is ShallowWaterSPH:
        assert comp.time == 0.02 and comp.outlet_hydrograph["time"].size == hydrograph
    monkeypatch.undo()
    comp.run_one_step(0.02)  # and it goes on
    assert abs(comp.water_budget["residual"]) < 1e-12 * comp.water_budget["added"]


@pytest.mark.parametrize("cls", COMPONENTS)
def test_keyboard_interrupt_inside_a_step_restores_and_passes_on(cls, monkeypatch):
    grid = box(cls, depth=0.2)
    comp = cls(grid, particle_spacing=SPACING[cls])
    comp.run_one_step(0.01)
    state = _state(comp, grid)
    original = getattr(comp, SUBSTEP[cls])
    calls = []

    def interrupted(dt):
        calls.append(dt)
        if len(calls) == 2:
            raise KeyboardInterrupt
        original(dt)

    monkeypatch.setattr(comp, SUBSTEP[cls], interrupted)
    with pytest.raises(KeyboardInterrupt):
        comp.run_one_step(10.0)
    _assert_state(comp, grid, state)


@pytest.mark.parametrize("cls", COMPONENTS)
def test_bad_runoff_rate_is_a_value_error_before_the_step(cls):
    grid = box(cls, depth=0.2)
    rate = grid.add_zeros("water__unit_flux_in", at="node")
    comp = cls(grid, particle_spacing=SPACING[cls])
    state = _state(comp, grid)
    rate[9] = -1e-3
    with pytest.raises(ValueError, match="^water__unit_flux_in: expected finite values >= 0.*at node 9"):
        comp.run_one_step(0.01)
    rate[9] = 0.0
    _assert_state(comp, grid, state)


# ------------------------------------------------------------ add_particles
def _adder(cls):
    grid = box(cls)
    comp = cls(grid, particle_spacing=SPACING[cls])
    x = np.array([1.1, 2.1, 3.1]) * DX[cls]
    y = np.array([2.1, 2.1, 2.1]) * DX[cls]
    third = np.full(3, 0.1 * DX[cls]) if cls is WaterSedimentSPH3D else np.full(3, 0.01)
    return comp, x, y, third


@pytest.mark.parametrize("cls", COMPONENTS)
def test_add_particles_refuses_2d_arrays_and_names_mismatched_lengths(cls):
    comp, x, y, third = _adder(cls)
    with pytest.raises(ValueError, match=r"^x: expected a 1-D array .*shape \(1, 3\)"):
        comp.add_particles(x[None, :], y, third)
    with pytest.raises(ValueError, match=r"^y: expected 3 values"):
        comp.add_particles(x, y[:2], third)
    third_name = "z" if cls is WaterSedimentSPH3D else "volume"
    with pytest.raises(ValueError, match=f"^{third_name}: expected 3 values"):
        comp.add_particles(x, y, third[:2])
    with pytest.raises(ValueError, match=r"^u: expected 3 values .* got 2"):
        comp.add_particles(x, y, third, u=[1.0, 2.0])
    with pytest.raises(ValueError, match=r"^concentration: expected 3 values"):
        comp.add_particles(x, y, third, concentration=[0.1, 0.1])
    with pytest.raises(ValueError, match="^x: expected real numbers"):
        comp.add_particles(["a", "b", "c"], y, third)
    with pytest.raises(ValueError, match="^v: expected finite values"):
        comp.add_particles(x, y, third, v=np.nan)
    assert comp.number_of_particles == 0
    comp.add_particles(x, y, third, u=0.1)  # scalars broadcast in both
    assert comp.number_of_particles == 3


@pytest.mark.parametrize("cls", COMPONENTS)
def test_add_particles_refuses_positions_off_the_open_cells(cls):
    comp, x, y, third = _adder(cls)
    for xs, what in ((-5.0, "outside the grid"), (0.0, "a wall"), (np.nan, "finite")):
        with pytest.raises(ValueError, match=f"^x.*{what}"):
            comp.add_particles(np.array([x[0], xs * DX[cls]]), y[:2], third[:2])
    assert comp.number_of_particles == 0


# -------------------------------------------------------------- the helpers
def test_check_particles_is_the_restore_check():
    """What a checkpoint restore calls: positions inside open cells and finite,
    volumes > 0 (a 4 x 4 raster of 1 m with one outlet)."""
    kind = np.ones((4, 4), dtype=np.int8)
    kind[1:3, 1:3] = 0
    kind[1, 0] = 2
    geometry = (0.0, 0.0, 1.0, 1.0)
    ok = checks.check_particles(kind, geometry, x=[1.2, 2.4], y=[1.0, 2.1], volume=0.5, u=None, v=[1.0, 2.0])
    assert ok["volume"].tolist() == [0.5, 0.5] and ok["u"].tolist() == [0.0, 0.0]
    assert ok["concentration"].tolist() == [0.0, 0.0]
    for kw, match in (
        (dict(x=[1.0, 9.0]), r"^x, y: particle 1 at \(9.0, 1.0\) is not inside an open cell.*outside the grid"),
        (dict(x=[1.0, 0.0]), r"^x, y: particle 1 .*an outlet node"),
        (dict(x=[1.0, 3.0]), r"^x, y: particle 1 .*a wall"),
        (dict(y=[1.0, np.nan]), r"^y: expected finite values, got nan for particle 1"),
        (dict(volume=[0.5, -0.1]), r"^volume: expected values > 0 \[m\^3\], got -0.1 for particle 1"),
    ):
        args = dict(x=[1.0, 2.0], y=[1.0, 1.0], volume=0.5) | kw
        with pytest.raises(ValueError, match=match):
            checks.check_particles(kind, geometry, **args)


def test_node_values_check_stores():
    assert checks.node_values("runoff store", [0.0, 1.0], 2, lo=0.0, units="m**3").tolist() == [0.0, 1.0]
    with pytest.raises(ValueError, match=r"^runoff store: expected finite values >= 0 \[m\*\*3\].*first nan at node 1"):
        checks.node_values("runoff store", [0.0, np.nan], 2, lo=0.0, units="m**3")
    with pytest.raises(ValueError, match="^runoff store: expected 2 real numbers"):
        checks.node_values("runoff store", [0.0], 2)


@pytest.mark.parametrize("value, ok", [(0.5, True), (1, True), (np.float32(0.5), True), (0.0, False),
                                       (1.5, False), ("0.5", False), (None, False), (False, False),
                                       (np.array([0.5]), False)])
def test_number(value, ok):
    if ok:
        assert checks.number("cfl", value, lo=0.0, hi=1.0, lo_open=True) == float(value)
    else:
        with pytest.raises(ValueError, match=r"^cfl: expected a finite number in \(0, 1\], got "):
            checks.number("cfl", value, lo=0.0, hi=1.0, lo_open=True)
