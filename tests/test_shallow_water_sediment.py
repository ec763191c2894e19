"""Sediment in ShallowWaterSPH: diffusion, settling, erosion threshold and rate,
equilibrium concentration, bed exchange and budgets, bad input.

Every test also checks that the sediment budget closes to round-off and that
the bed moved by exactly the grain volume the water took or gave.
"""

import warnings

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_sph.components import ShallowWaterSPH
from landlab_sph import SPHStepError
from landlab_sph.problems import sediment as ref
from landlab_sph.problems.setups import lattice
from landlab_sph.surface.swe_sediment import WATER_DENSITY, exchange

G = 9.81


def assert_sediment_closes(sph, z0, porosity=0.4):
    """Water and sediment budget residuals, and the bed's grain volume against
    the particles', to round-off."""
    w = sph.water_budget
    assert abs(w["residual"]) <= 1e-12 * w["added"]
    b = sph.sediment_budget
    scale = max(b["added"] - b["eroded"], b["eroded"], b["deposited"], 1e-300)
    assert abs(b["residual"]) <= 1e-12 * scale
    grid = sph._grid
    z = grid.at_node["topographic__elevation"]
    dz = z - z0
    grains_per_m = grid.dx * grid.dy * (1.0 - porosity)
    bed_grains = np.sum(dz) * grains_per_m
    params = sph._sediment.params
    factor = params.morphological_factor
    # the field holds z + dz in floating point: each bed update of a node rounds
    # it by up to eps |z| / 2 (at most one update per sub-step and one per call)
    updates = 2 * (sph.morphology["steps"] + 1)
    field = updates * np.finfo(float).eps * np.sum(np.abs(z[dz != 0.0])) * grains_per_m
    # the bed gained the morphologically scaled exchange
    assert abs(bed_grains - b["bed"]) <= 1e-12 * factor * scale + field
    if params.bed_change_fraction is None:
        assert abs(b["bed"] - factor * (b["deposited"] - b["eroded"])) <= 1e-12 * factor * scale
        # bed change + suspended + removed at outlets = what was added with particles
        closure = b["bed"] / factor + b["suspended"] + (b["removed"] - b["deposited"]) - (b["added"] - b["eroded"])
        assert abs(closure) <= 1e-12 * scale


def closed_flat_box(half_width, spacing, depth, **kwds):
    """A closed flat box [-L, L]^2 of still water on a lattice; one cell = 1 m."""
    n = int(round(2 * half_width)) + 2
    grid = RasterModelGrid((n, n), xy_spacing=1.0, xy_of_lower_left=(-half_width - 0.5, -half_width - 0.5))
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.add_zeros("topographic__elevation", at="node")
    sph = ShallowWaterSPH(grid, mannings_n=0.0, particle_spacing=spacing, **kwds)
    x, y = lattice(-half_width, half_width, -half_width, half_width, spacing)
    return grid, sph, x, y


def test_gaussian_pulse_variance_grows_as_2dt():
    """A Gaussian pulse of C (sigma0 = 1.5 m) in still water with D = 0.05 m^2/s:
    after 10 s the variance per dimension is sigma0^2 + 2 D t within 2%
    (measured: 0.8% low), the total suspended volume constant to 1e-12."""
    s, sigma0, D, H = 0.5, 1.5, 0.05, 0.1
    grid, sph, x, y = closed_flat_box(10.0, s, H, sediment_diffusivity=D)
    z0 = grid.at_node["topographic__elevation"].copy()
    sph.add_particles(x, y, H * s * s, concentration=0.01 * np.exp(-(x * x + y * y) / (2 * sigma0**2)))
    total0 = sph.sediment_budget["suspended"]

    def variances():
        p = sph.particles
        grains = (p.concentration * p.volume).values
        w = grains / np.sum(grains)
        return [np.sum(w * (q - np.sum(w * q)) ** 2) for q in (p.x.values, p.y.values)]

    v0 = variances()
    t = 10.0
    sph.run_one_step(t)
    growth = (np.array(variances()) - v0) / (2.0 * D * t)
    assert growth == pytest.approx([1.0, 1.0], rel=0.02)
    # the lattice pulse starts at the analytic variance
    assert np.array(v0) == pytest.approx(ref.gaussian_variance(0.0, sigma0, D), rel=1e-6)
    assert abs(sph.sediment_budget["suspended"] - total0) <= 1e-12 * total0
    c = sph.particles["concentration"].values
    assert c.min() >= 0.0
    assert_sediment_closes(sph, z0)


def test_settling_column_deposit_matches_closed_form():
    """A uniform suspension C0 = 0.01 in 0.5 m of still water settling at
    1 cm/s: the deposit after 20, 40 and 60 s matches H C0 (1 - exp(-v_s t/H))
    over the box within 1%, and the bed rises by deposit / (1 - porosity)."""
    s, H, c0, vs, porosity = 0.5, 0.5, 0.01, 0.01, 0.3
    grid, sph, x, y = closed_flat_box(3.0, s, H, settling_velocity=vs, porosity=porosity)
    z0 = grid.at_node["topographic__elevation"].copy()
    sph.add_particles(x, y, H * s * s, concentration=c0)
    area = 36.0
    for t in (20.0, 40.0, 60.0):
        sph.run_one_step(20.0)
        expected = area * ref.settling_column_deposit(t, c0, H, vs)
        assert sph.sediment_budget["deposited"] == pytest.approx(expected, rel=0.01)
        assert_sediment_closes(sph, z0, porosity=porosity)
    core = grid.core_nodes
    flux = grid.at_node["sediment__deposition_flux"][core]
    # last step's deposit rate per unit bed area, averaged over [40, 60] s
    expected_rate = (ref.settling_column_deposit(60.0, c0, H, vs) - ref.settling_column_deposit(40.0, c0, H, vs)) / 20.0
    assert np.mean(flux) * (1.0 - porosity) == pytest.approx(expected_rate, rel=0.01)
    assert np.all(grid.at_node["sediment__erosion_flux"] == 0.0)


@pytest.mark.parametrize("bed_exchange", ["node", "footprint"])
def test_deposits_land_on_the_node_under_the_particle_or_its_footprint(bed_exchange):
    """Settling in still water from a patch of particles: with "node" each
    node's bed gains exactly the grains its particles lost (those whose
    nearest node it is), to round-off, and no other node changes; with
    "footprint" the same grains are shared over the nodes around."""
    s, H, vs, porosity = 0.5, 0.5, 0.01, 0.3
    grid, sph, x, y = closed_flat_box(3.0, s, H, settling_velocity=vs, porosity=porosity, bed_exchange=bed_exchange)
    z0 = grid.at_node["topographic__elevation"].copy()
    patch = (np.abs(x - 0.5) < 0.3) & (np.abs(y + 0.5) < 0.3)  # the 4 particles around node (0.5, -0.5)
    sph.add_particles(x, y, H * s * s, concentration=np.where(patch, 0.01, 0.0))
    grains0 = sph._store["sediment"][np.argsort(sph._store.ids)]
    sph.run_one_step(20.0)
    lost = grains0[sph._store.ids] - sph._store["sediment"]
    patch = patch[sph._store.ids]
    assert lost[patch].min() > 0.0 and np.all(lost[~patch] == 0.0)
    ix = np.round((sph._store["x"] - grid.x_of_node[0]) / grid.dx).astype(int)
    iy = np.round((sph._store["y"] - grid.y_of_node[0]) / grid.dy).astype(int)
    expected = np.bincount(iy * grid.number_of_node_columns + ix, lost, grid.number_of_nodes)
    gained = (grid.at_node["topographic__elevation"] - z0) * grid.dx * grid.dy * (1.0 - porosity)
    assert np.sum(expected > 0.0) == 1
    if bed_exchange == "node":
        np.testing.assert_allclose(gained, expected, rtol=1e-12, atol=1e-15 * expected.max())
    else:
        assert np.sum(gained > 0.0) >= 9 and gained.max() < 0.8 * expected.max()  # measured 0.66
    assert gained.sum() == pytest.approx(lost.sum(), rel=1e-12)
    assert_sediment_closes(sph, z0, porosity=porosity)


def test_exchange_is_the_exact_solution_of_erosion_and_settling():
    """dS/dt = E - k S integrated exactly (k = v_s / d): against the closed form,
    and erosion limited (not clipped) at C_max."""
    s0, vol, d, e, vs, dt = 0.002, 1.0, 0.5, 1e-4, 0.01, 7.0
    s, ero, dep = exchange(np.array([s0]), np.array([vol]), np.array([d]), np.array([e]), vs, 0.6, dt)
    k = vs / d
    exact = s0 * np.exp(-k * dt) + e / k * (1.0 - np.exp(-k * dt))
    assert s[0] == pytest.approx(exact, rel=1e-13)
    assert ero[0] == pytest.approx(e * dt, rel=1e-15)
    assert s0 + ero[0] - dep[0] == s[0]
    # a demand that would pass C_max = 0.01 erodes only what fills the particle to it
    s, ero, dep = exchange(np.array([s0]), np.array([vol]), np.array([d]), np.array([1.0]), vs, 0.01, dt)
    assert s[0] == pytest.approx(0.01 * vol, rel=1e-12)
    assert s0 + ero[0] - dep[0] == s[0]


def uniform_flow(start=0.0, length=40.0, concentration=None, **kwds):
    """Water 0.2 m deep (vertical) on a rough plane S = 0.1 (n = 0.05) in a
    channel one cell wide, started at Manning's normal velocity: the middle of
    the block is steady uniform flow for ~10 s."""
    S, n_manning, s = 0.1, 0.05, 0.2
    dx = 4 * s
    nx = int(round(90.0 / dx)) + 1
    grid = RasterModelGrid((3, nx), xy_spacing=dx, xy_of_lower_left=(-10.0, -dx))
    grid.set_closed_boundaries_at_grid_edges(False, True, True, True)
    grid.add_field("topographic__elevation", -S * grid.x_of_node, at="node")
    sph = ShallowWaterSPH(grid, mannings_n=n_manning, particle_spacing=s, **kwds)
    j = np.sqrt(1.0 + S * S)
    d_n = 0.2 / j
    speed = d_n ** (2.0 / 3.0) * np.sqrt(S / j) / n_manning
    x, y = lattice(start, start + length, -0.5 * dx, 0.5 * dx, s)
    sph.add_particles(x, y, 0.2 * s * s, u=speed / j, concentration=concentration)
    return grid, sph


def middle(sph):
    """Particles and core nodes within 4 m of the block's centre; the flow's
    Manning bed shear there [Pa] (mean speed and bed-normal depth)."""
    st = sph._store
    grid = sph._grid
    centre = np.sum(st["volume"] * st["x"]) / np.sum(st["volume"])
    mid = np.abs(st["x"] - centre) < 4.0
    j = np.sqrt(1.0 + st["bx"] ** 2 + st["by"] ** 2)
    d_n = np.mean((st["depth"] / j)[mid])
    speed = np.mean((np.abs(st["vx"]) * j)[mid])
    tau = WATER_DENSITY * G * sph._n_manning**2 * speed**2 / d_n ** (1.0 / 3.0)
    nodes = np.flatnonzero((np.abs(grid.x_of_node - centre) < 3.0) & (grid.status_at_node == grid.BC_NODE_IS_CORE))
    return mid, nodes, tau, d_n


def test_no_erosion_below_critical_shear():
    """Uniform flow with tau ~ 194 Pa under tau_c = 1000 Pa: nothing erodes,
    the bed is bit-for-bit unchanged."""
    grid, sph = uniform_flow(erosion_coefficient=1e-5, critical_shear_stress=1000.0, settling_velocity=0.1)
    z0 = grid.at_node["topographic__elevation"].copy()
    sph.run_one_step(2.0)
    _, _, tau, _ = middle(sph)
    assert tau < 1000.0
    assert sph.sediment_budget["eroded"] == 0.0
    assert np.array_equal(grid.at_node["topographic__elevation"], z0)
    assert np.all(grid.at_node["sediment__erosion_flux"] == 0.0)
    assert_sediment_closes(sph, z0)


def test_erosion_rate_and_equilibrium_concentration_in_uniform_flow():
    """Uniform flow (tau ~ 194 Pa) over an erodible bed, tau_c = 100 Pa,
    K_e = 1e-6 m/s/Pa, a = 1, v_s = 0.15 m/s, near-bed factor 1.5.

    * the erosion flux at the nodes under the middle of the flow is
      K_e (tau - tau_c)^a / (1 - porosity) within 1% (measured: 0.5% low,
      the footprints V/d of SPH sum to 0.5% less than the bed area);
    * C there approaches J_e / (beta v_s) within 2% after 8 relaxation times.
    """
    ke, tau_c, vs, beta, porosity = 1e-6, 100.0, 0.15, 1.5, 0.4
    grid, sph = uniform_flow(
        erosion_coefficient=ke, critical_shear_stress=tau_c, settling_velocity=vs, near_bed_factor=beta,
        porosity=porosity,
    )
    z0 = grid.at_node["topographic__elevation"].copy()
    sph.run_one_step(6.0)
    sph.run_one_step(2.0)
    mid, nodes, tau, d_n = middle(sph)
    assert tau > tau_c
    j_e = ke * (tau - tau_c)
    flux = np.mean(grid.at_node["sediment__erosion_flux"][nodes])
    assert flux * (1.0 - porosity) == pytest.approx(j_e, rel=0.01)
    c = sph.particles["concentration"].values[mid]
    assert np.mean(c) == pytest.approx(j_e / (beta * vs), rel=0.02)
    assert_sediment_closes(sph, z0, porosity=porosity)


def test_only_soil_is_eroded_and_soil_depth_follows_the_bed():
    """With 1 mm of soil under strong uniform flow, the bed never drops by more
    than the soil it had, soil__depth stays >= 0 and changes exactly with the
    bed; the budget closes."""
    grid, sph = uniform_flow(erosion_coefficient=1e-4, critical_shear_stress=0.0, settling_velocity=0.01)
    soil = grid.add_full("soil__depth", 1e-3, at="node")
    z0 = grid.at_node["topographic__elevation"].copy()
    soil0 = soil.copy()
    sph.run_one_step(3.0)
    z = grid.at_node["topographic__elevation"]
    assert np.all(z - z0 >= -soil0 * (1.0 + 1e-12))
    assert np.any(z - z0 < -0.99 * soil0)  # the soil was used up somewhere
    assert np.all(soil >= 0.0)
    np.testing.assert_allclose(soil - soil0, z - z0, rtol=0.0, atol=1e-15)
    assert_sediment_closes(sph, z0)


def test_morphological_factor_scales_the_bed_change_and_warns():
    """The settling column with morphological factor 50: the bed gets 50 times
    the deposit; a factor that moves the bed by more than 10% of the depth in
    one hydrodynamic step gives a warning naming the keyword."""
    s, H, c0, vs = 0.5, 0.5, 0.01, 0.01
    grid, sph, x, y = closed_flat_box(2.0, s, H, settling_velocity=vs, morphological_factor=50.0)
    z0 = grid.at_node["topographic__elevation"].copy()
    sph.add_particles(x, y, H * s * s, concentration=c0)
    sph.run_one_step(5.0)
    assert_sediment_closes(sph, z0)
    grid, sph, x, y = closed_flat_box(2.0, s, H, settling_velocity=vs, morphological_factor=1e4)
    sph.add_particles(x, y, H * s * s, concentration=c0)
    z0 = grid.at_node["topographic__elevation"].copy()
    with pytest.warns(RuntimeWarning, match="morphological_factor"):
        sph.run_one_step(1.0)
    assert_sediment_closes(sph, z0)


def settling_box(duration, **kwds):
    """The settling column of 0.5 m (C0 = 0.01, v_s = 0.1 mm/s, porosity 0.4)
    in a closed 4 m box after ``duration`` [s]: (component, bed rise of the
    core nodes [m], warnings)."""
    s, H = 0.5, 0.5
    grid, sph, x, y = closed_flat_box(2.0, s, H, settling_velocity=1e-4, porosity=0.4, **kwds)
    sph.add_particles(x, y, H * s * s, concentration=0.01)
    z0 = grid.at_node["topographic__elevation"].copy()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RuntimeWarning)
        sph.run_one_step(duration)
    assert_sediment_closes(sph, z0)
    return sph, (grid.at_node["topographic__elevation"] - z0)[grid.core_nodes], caught


def test_adaptive_morphological_factor_keeps_steps_within_the_fraction_and_the_bed_rate():
    """The settling column at M = 1e6 for 2 s (30 CFL steps). With the fixed
    factor every step raises the bed by 0.22 of the depth (the guard's 0.1 is
    passed 30 times of 30: a warning). With ``bed_change_fraction`` 0.1 the
    steps are shortened (0.1 / 0.22 x 0.9 of the CFL step) so that every step
    but the first (no rate known yet: its factor drops to ~4.5e5) keeps the
    full factor: the bed time is M x 2 s but for that first step (-1.8 %), no
    step passes 0.1 and nothing warns; the bed rises by the closed form v_s C0 / (1 - porosity) per
    second of bed time represented (``morphology["time"]``) within 1%
    (measured 0.5% low: the SPH depth bias), and by the same as a fixed
    factor 10x smaller run 10x longer (same bed time) within 0.2% (the
    suspension's depletion over 9 s, 0.09%, is the physical difference)."""
    vs, c0, porosity, H = 1e-4, 0.01, 0.4, 0.5
    fixed, dz_fixed, warned = settling_box(2.0, morphological_factor=1e6)
    rec = fixed.morphology
    assert rec["steps_over_guard"] == rec["steps"] >= 20 and rec["largest_ratio"] > 0.2
    assert rec["time"] == pytest.approx(2e6, rel=1e-12)
    assert any("morphological_factor" in str(w.message) for w in warned)

    adaptive, dz, warned = settling_box(2.0, morphological_factor=1e6, bed_change_fraction=0.1)
    rec = adaptive.morphology
    assert not warned
    assert rec["steps_over_guard"] == 0 and rec["largest_ratio"] <= 0.1
    assert rec["limited_steps"] == 1 and rec["short_steps"] >= rec["steps"] - 2 >= 2 * 20
    bed_time = rec["time"]
    assert 0.97 * 2e6 < bed_time < 2e6
    assert np.ptp(dz) <= 2e-3 * dz.mean()  # uniform, but for footprints cut by the walls (0.13%)
    assert dz.mean() / bed_time == pytest.approx(vs * c0 / (1.0 - porosity), rel=0.01)
    # the bed time at a 10x smaller fixed factor: 10x the hydrodynamic time
    longer, dz_longer, warned = settling_box(bed_time / 1e5, morphological_factor=1e5)
    assert not warned and longer.morphology["time"] == pytest.approx(bed_time, rel=1e-12)
    assert dz_longer.mean() == pytest.approx(dz.mean(), rel=0.002)
    closed = 1e5 * ref.settling_column_deposit(bed_time / 1e5, c0, H, vs) / (1.0 - porosity)
    assert dz_longer.mean() == pytest.approx(closed, rel=0.01)


def test_adaptive_factor_bounds_every_step_of_an_eroding_flow():
    """Uniform flow (tau ~ 194 Pa) eroding at K_e = 1e-6 m/s/Pa, M up to 1e5,
    ``bed_change_fraction`` 0.1: measured from the bed exchange itself, no
    sub-step moves any node's bed by more than 0.1 of its depth (with the
    fixed factor every step passes it), nearly every step is shortened to the
    floor of a quarter of its CFL step and its factor reduced, the budgets close.
    With 5 mm of soil the adaptive run erodes only the soil."""
    kwds = dict(erosion_coefficient=1e-6, critical_shear_stress=100.0, settling_velocity=0.05,
                morphological_factor=1e5, bed_change_fraction=0.1)
    grid, sph = uniform_flow(**kwds)
    z0 = grid.at_node["topographic__elevation"].copy()
    sed = sph._sediment.model
    ratios = []
    substep = sed.substep

    def measured(*args, **kw):
        before = sed.node_deposited - sed.node_eroded
        node = substep(*args, **kw)
        change = np.abs(sed.node_deposited - sed.node_eroded - before) * sed.bed_scale()
        wet = sed._depth_at_node > 0.0
        ratios.append(float(np.max(change[wet] / sed._depth_at_node[wet])))
        return node

    sed.substep = measured
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        for _ in range(4):
            sph.run_one_step(0.5)
    rec = sph.morphology
    assert len(ratios) == rec["steps"] >= 50
    assert max(ratios) <= 0.1 * (1.0 + 1e-12) and max(ratios) > 0.099
    # the flow erodes too fast for a step of a quarter of the CFL step at M: nearly every step is
    # shortened to that floor and its factor still reduced
    assert rec["short_steps"] >= 0.85 * rec["steps"] and rec["limited_steps"] >= 0.85 * rec["steps"]
    assert rec["steps_over_guard"] == 0
    assert rec["time"] < 1e5 * 2.0
    assert_sediment_closes(sph, z0)

    grid, sph = uniform_flow(**kwds)
    soil = grid.add_full("soil__depth", 5e-3, at="node")
    z0, soil0 = grid.at_node["topographic__elevation"].copy(), soil.copy()
    for _ in range(4):
        sph.run_one_step(0.5)
    z = grid.at_node["topographic__elevation"]
    assert np.all(z - z0 >= -soil0 * (1.0 + 1e-12)) and np.all(soil >= 0.0)
    assert sph.morphology["steps_over_guard"] == 0
    assert_sediment_closes(sph, z0)


def test_outlets_carry_sediment_into_removed():
    """Turbid water (C = 0.01, no settling) running off the end of the slope:
    the sediment of the particles that leave is counted as removed."""
    grid, sph = uniform_flow(start=50.0, length=20.0, concentration=0.01, settling_velocity=0.0)
    z0 = grid.at_node["topographic__elevation"].copy()
    sph.run_one_step(6.0)
    b = sph.sediment_budget
    assert b["eroded"] == b["deposited"] == 0.0  # so added and removed are with and in particles
    assert b["removed"] > 0.1 * b["added"]
    assert b["removed"] == pytest.approx(0.01 * sph.water_budget["removed"], rel=1e-12)
    assert_sediment_closes(sph, z0)


def test_failed_step_leaves_bed_soil_and_budget_as_they_were(monkeypatch):
    """A step that fails after the bed was already moved within it (fast
    erosion) raises SPHStepError and restores elevation, soil, fluxes,
    particles and the sediment budget."""
    grid, sph = uniform_flow(erosion_coefficient=5e-5, critical_shear_stress=0.0, settling_velocity=0.1)
    soil = grid.add_full("soil__depth", 1.0, at="node")
    sph.run_one_step(0.2)
    names = ("topographic__elevation", "soil__depth", "sediment__erosion_flux")
    before = {name: grid.at_node[name].copy() for name in names}
    budget, sediment = sph.sediment_budget, sph._store["sediment"].copy()
    moved = []
    move_bed, compute_forces = sph._move_bed, sph._compute_forces

    def recording_move():  # a bed change within the step
        moved.append(True)
        move_bed()

    def failing_forces(sample=True):  # the forces after the bed moved: a non-finite velocity follows
        compute_forces(sample)
        if any(moved):
            sph._store["vx"][0] = np.nan

    monkeypatch.setattr(sph, "_move_bed", recording_move)
    monkeypatch.setattr(sph, "_compute_forces", failing_forces)
    with pytest.raises(SPHStepError):
        sph.run_one_step(5.0)
    assert any(moved)  # the bed had moved inside the failed step
    for name, values in before.items():
        assert np.array_equal(grid.at_node[name], values), name
    assert sph.sediment_budget == budget
    assert np.array_equal(np.sort(sph._store["sediment"]), np.sort(sediment))
    assert soil is grid.at_node["soil__depth"]


@pytest.mark.parametrize(
    "keyword, value, message",
    [
        ("erosion_coefficient", -1e-5, "erosion_coefficient"),
        ("porosity", 1.0, "porosity"),
        ("porosity", -0.1, "porosity"),
        ("grain_size", 0.0, "grain_size"),
        ("grain_size", -1e-3, "grain_size"),
        ("morphological_factor", 0.5, "morphological_factor"),
        ("bed_change_fraction", 0.0, "bed_change_fraction"),
        ("bed_change_fraction", 1.0, "bed_change_fraction"),
        ("sediment_density", 900.0, "sediment_density"),
        ("settling_velocity", -0.1, "settling_velocity"),
        ("sediment_diffusivity", np.nan, "sediment_diffusivity"),
        ("bed_exchange", "nodes", "bed_exchange"),
    ],
)
def test_bad_sediment_parameters_are_refused(keyword, value, message):
    grid = RasterModelGrid((5, 5))
    grid.add_zeros("topographic__elevation", at="node")
    with pytest.raises(ValueError, match=message):
        ShallowWaterSPH(grid, **{keyword: value})


def test_bad_soil_depth_and_concentration_are_refused():
    grid = RasterModelGrid((5, 5))
    grid.add_zeros("topographic__elevation", at="node")
    soil = grid.add_ones("soil__depth", at="node")
    soil[7] = np.nan
    with pytest.raises(ValueError, match="soil__depth"):
        ShallowWaterSPH(grid, erosion_coefficient=1e-5)
    soil[7] = 1.0
    sph = ShallowWaterSPH(grid, erosion_coefficient=1e-5, porosity=0.4)
    with pytest.raises(ValueError, match="concentration"):
        sph.add_particles([2.0], [2.0], 0.1, concentration=0.7)  # above 1 - porosity
    sph.add_particles([2.0], [2.0], 0.1, concentration=0.1)
    soil[8] = -1.0  # another component broke the field between steps
    with pytest.raises(ValueError, match="soil__depth"):
        sph.run_one_step(0.1)


def test_sediment_off_by_default():
    """No erosion coefficient and no concentration: no sediment fields, nothing moves."""
    grid, sph, x, y = closed_flat_box(2.0, 0.5, 0.5)
    sph.add_particles(x, y, 0.5 * 0.25)
    sph.run_one_step(1.0)
    assert "sediment__erosion_flux" not in grid.at_node
    assert sph.sediment_budget == {
        "added": 0.0, "removed": 0.0, "stored": 0.0, "residual": 0.0, "eroded": 0.0, "deposited": 0.0,
        "suspended": 0.0, "bed": 0.0,
    }


def test_real_dem_storm_budgets_close(gully_with_nodata):
    """Landlab's west_bijou_gully DEM (3 m) with 10 cm of water everywhere,
    0.5 m of soil, fine sand (D = 0.2 mm: v_s and tau_c from the grain-size
    laws), erosion and diffusion on, outlets at the DEM's edge: water and
    sediment budgets close to round-off and the bed moved by exactly the
    grain volume exchanged."""
    grid = gully_with_nodata
    z = grid.at_node["topographic__elevation"]
    depth = grid.add_zeros("surface_water__depth", at="node")
    depth[grid.status_at_node != grid.BC_NODE_IS_CLOSED] = 0.1
    soil = grid.add_full("soil__depth", 0.5, at="node")
    sph = ShallowWaterSPH(
        grid, mannings_n=0.05, particle_spacing=1.5, erosion_coefficient=1e-6, grain_size=2e-4,
        sediment_diffusivity=0.01,
    )
    z0 = z.copy()
    soil0 = soil.copy()
    for _ in range(2):
        sph.run_one_step(3.0)
    b = sph.sediment_budget
    assert b["eroded"] > 0.0 and b["deposited"] > 0.0
    assert_sediment_closes(sph, z0)
    w = sph.water_budget
    assert abs(w["residual"]) <= 1e-12 * w["added"]
    np.testing.assert_allclose(soil - soil0, z - z0, rtol=0.0, atol=1e-12)


def test_long_term_landscape_assembly_keeps_its_budgets_and_the_guard():
    """The long-term example (benchmarks/bench_landscape.py) at 20 x 20 cells
    over 200 years (4 storms of 50 years): uplift, LinearDiffuser,
    PrecipitationDistribution storms and ShallowWaterSPH in channel mode with
    the adaptive morphological factor (at most ~2.6e4). The bed time the SPH
    represents is the storms' flow time (each storm within 2% of its 50
    years, the years it gets uplift and diffusion for), no hydrodynamic step
    moves the bed by more than 10% of the depth, the SPH's sediment and water
    budgets close to round-off over the whole run, and sediment leaves at
    the outlet edge."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_landscape.py"
    spec = importlib.util.spec_from_file_location("bench_landscape", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    grid, sph, _, years, record = bench.run_sph((20, 20), 200.0, 50.0)
    # each storm runs until its bed time is within 1% below or 2% above its 50 years
    assert record["storms"] == 4 and np.all(np.abs(np.array(record["storm_years"]) - 50.0) <= 1.0)
    assert years == pytest.approx(sum(record["storm_years"]), rel=1e-12)
    assert sph.morphology["time"] == pytest.approx(
        sum(y / 50.0 * bench.storms_per_year() * 50.0 * 3600.0 * h
            for y, h in zip(record["storm_years"], record["storm_hours"])), rel=1e-9)
    morph = sph.morphology
    assert morph["steps_over_guard"] == 0 and morph["largest_ratio"] <= 0.1
    assert morph["steps"] > 0
    b = sph.sediment_budget
    assert b["eroded"] > 0.0 and b["removed"] > b["deposited"]  # some left at the outlets
    assert abs(b["residual"]) <= 1e-12 * b["eroded"]
    w = sph.water_budget
    assert abs(w["residual"]) <= 1e-12 * w["added"]
    assert np.all(np.isfinite(grid.at_node["topographic__elevation"]))


THREADS_SCRIPT = r"""
import sys, numpy as np, numba
sys.path.insert(0, sys.argv[2])
from test_shallow_water_sediment import uniform_flow
grid, sph = uniform_flow(length=10.0, erosion_coefficient=1e-6, critical_shear_stress=50.0,
                         settling_velocity=0.05, sediment_diffusivity=0.01)
sph.run_one_step(1.0)
st = sph._store
np.save(sys.argv[1], np.concatenate([st["sediment"], grid.at_node["topographic__elevation"],
                                     grid.at_node["sediment__erosion_flux"]]))
print(numba.get_num_threads())
"""


@pytest.mark.slow
def test_sediment_results_do_not_depend_on_the_thread_count(tmp_path):
    """Bitwise the same sediment, bed and fluxes with 1 and 2 threads."""
    import os
    import subprocess
    import sys

    here = os.path.dirname(os.path.abspath(__file__))
    out = []
    for n in (1, 2):
        path = tmp_path / f"sed{n}.npy"
        env = {**os.environ, "NUMBA_NUM_THREADS": str(n)}
        res = subprocess.run([sys.executable, "-c", THREADS_SCRIPT, str(path), here], env=env,
                             capture_output=True, text=True)
        assert res.returncode == 0, res.stderr
        assert res.stdout.strip() == str(n)
        out.append(np.load(path))
    assert out[0].size > 0 and np.any(out[0] != 0.0)
    assert np.array_equal(out[0], out[1])
