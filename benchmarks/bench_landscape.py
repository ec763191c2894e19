r"""Long-term landscape evolution with ShallowWaterSPH sediment, against ErosionDeposition and SPACE.

A model assembly and its benchmark. A tilted, rough plane (outlets along its
lower edge, the other edges closed) is uplifted at ``U`` and smoothed by
hillslope diffusion (LinearDiffuser); storms drawn from
PrecipitationDistribution fall on it and run off (runoff coefficient 1) into
ShallowWaterSPH in channel mode: hillslope runoff is routed to the first
channel node (drainage area :math:`A \ge A_c`) and born there as particles, so
that water -- and fluvial erosion -- exists only in channels.

Time. Each modelled storm k (duration :math:`T_k`, intensity :math:`i_k`)
stands for :math:`N = Y \cdot 8760\,\mathrm{h} / (\bar T_{storm} + \bar
T_{inter})` real storms like it (``Y`` = ``years_per_storm`` years of
climate), i.e. :math:`N T_k` seconds of flow ("fewer but longer-represented
storms": 20 storms of 100 years by default). The SPH runs the storm's
hydrodynamics with an *adaptive* morphological factor (``bed_change_fraction``
= 0.1): every CFL step multiplies its bed exchange by the largest factor, up to
:math:`M_{max} = N \bar T_{storm} / T_{min}` (a mean storm gets at least
:math:`T_{min}` = ``min_window`` = 300 s of hydrodynamics, a few flow-adjustment
times of a reach), that keeps the bed change within 10% of the water depth at
every node; the storm is run until the bed time it represents
(``sph.morphology["time"]``) reaches :math:`N T_k` (to -1%/+2%; the storm's
uplift and diffusion get the years it did represent). So every step is inside
the model's validity (the MORFAC guard of Roelvink 2006 never fires) and the
cost follows the physics: a fast-changing bed gets more hydrodynamic time.
Between storms the water is kept (the channels carry the storm flow of the
previous storms: the network's travel time, hours, exceeds a storm's
hydrodynamic window); it never drains from pits, so ponds grow. The run
starts from the mean storm's flow: particles of ``particle_volume`` in each
channel cell at the steady Manning depth :math:`d = (n \bar i A / (\Delta x
\sqrt{S}))^{3/5}` and speed, then 600 s of water-only SPH
(:func:`spun_up_storm_flow`), rather than from dry channels (hours of
hydrodynamic spin-up) or from the seed's transient (at rest, it erodes little).

Comparators. The same scene (grid, initial surface, uplift, diffusion, mean
runoff, channel mask) runs with Landlab's ErosionDeposition (Davy & Lague
2009) and SPACE (Shobe et al. 2017, with ``soil__depth``), whose parameters
are *derived from the SPH's laws* (:func:`stream_power_parameters`): for
steady uniform Manning flow one cell wide, the SPH's bed shear is
:math:`\tau = \rho g d S = \rho g n^{3/5} q^{3/5} S^{7/10}`, so its erosion
:math:`K_e(\tau - \tau_c)/(1-\phi)` during storms (time fraction :math:`f`)
is, averaged over time, the stream-power law :math:`K Q^m S^n - \omega_c` with
:math:`m = 0.6`, :math:`n = 0.7`,

.. math:: K = \frac{f^{2/5} K_e \rho g\, n_M^{3/5} s_y^{2/5}}{(1-\phi)\,\Delta x^{3/5}},\qquad
          \omega_c = \frac{f K_e \tau_c s_y}{1-\phi},\qquad v_s^{SP} = f \beta v_s s_y

(:math:`Q = \bar r A` in m^3/yr, :math:`\bar r = f \bar i s_y` the mean
runoff, :math:`s_y` seconds per year, :math:`n_M` Manning's n), and the
SPH's deposition :math:`\beta v_s C` is ErosionDeposition's :math:`v_s Q_s/Q`.
The storm flow the SPH carries between storms averages the storm intensities
(water input per unit hydrodynamic time is :math:`\sum i_k T_k / \sum T_k =
\bar i`), hence the mean intensity -- that of the storms the SPH run drew
(:func:`realized_climate`; 20 draws scatter around the expected 20 mm/h).
Fluvial erosion acts only on channel nodes in the comparators too (their K is
zero where :math:`A < A_c`). A second calibration scales ErosionDeposition's
K until its mean lowering (sediment yield) is the SPH's
(:func:`yield_matched_scale`), so that the forms are compared at equal work. SPACE gets
:math:`K_{sed} = (1-\phi)K`, :math:`K_{br} = K`, ``F_f`` = :math:`\phi`
(a metre of rock gives as much grain volume as a metre of the SPH's porous
bed) and ``phi`` = :math:`\phi`, so its total erosion does not depend on the
soil cover, as in the SPH: it is ErosionDeposition written with a soil layer,
a check of the comparison rather than a third physics. What differs between
the SPH and the stream-power models is then what the SPH resolves and the
others assume: non-uniform, unsteady flow whose width is set by the water,
sediment carried by particles, ponding, and flow leaving the D8 paths.

Measures, for each final surface the same way (D8 FlowAccumulator on a
copy): relief, the concavity index :math:`\theta` and steepness :math:`k_s` of
the slope-area fit :math:`S = k_s A^{-\theta}` over channel nodes, and the
drainage density (DrainageDensity with the channel mask :math:`A \ge A_c`).
It prints a table, writes ``benchmarks/results/bench_landscape.json``, the
figure ``bench_landscape.png`` and the final surfaces (``_surfaces.npz``;
``bench_landscape_<ny>x<nx>.*`` for other shapes), and reports years
simulated per wall-clock minute of each model.

    NUMBA_NUM_THREADS=1 python benchmarks/bench_landscape.py [--shape 100 100] [--years 2000]
        [--years-per-storm 100] [--quick]

The stream-power models run explicit ("basic") solvers at 2-year steps: the
adaptive ones recompute slopes that turn negative in depressions, whose power
n = 0.7 is NaN.

References: Davy, P. and Lague, D. (2009), JGR 114, F03007; Roelvink, J. A.
(2006), Coastal Engineering 53, 277-287 (morphological factor); Shobe, C. M.,
Tucker, G. E. and Barnhart, K. R. (2017), GMD 10, 4577-4604.
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import RESULTS_DIR, format_table, machine_info, write_json  # noqa: E402

SECONDS_PER_YEAR = 365.25 * 24 * 3600.0
RHO_G = 1000.0 * 9.81  # water density x gravity [Pa/m]

SCENE = {
    "dx": 10.0,  # m
    "initial_slope": 0.02,  # towards the outlet edge (south)
    "roughness": 0.2,  # m, amplitude of the initial noise
    "uplift": 1e-3,  # m/yr
    "hillslope_diffusivity": 0.01,  # m^2/yr
    "mean_storm_duration": 1.0,  # h: short convective storms, 20 mm/h on average
    "mean_interstorm_duration": 199.0,  # h: 44 storms a year, 0.88 m of runoff
    "mean_storm_depth": 20.0,  # mm
    "channel_area_cells": 50,  # A_c = 0.5 ha: channel nodes for births, erosion and metrics
    "mannings_n": 0.03,  # s/m^(1/3)
    "erosion_coefficient": 2e-8,  # K_e [m/s/Pa]
    "critical_shear_stress": 0.1,  # tau_c [Pa]
    "settling_velocity": 1e-4,  # v_s [m/s] (silt)
    "porosity": 0.4,
}

SPH_NUMERICS = {
    "particle_volume": 2.0,  # m^3: a particle per two cells at channel heads (~1 cm deep)
    "min_window": 300.0,  # s: hydrodynamic time per mean storm at the largest factor
    "bed_change_fraction": 0.1,  # of the water depth per CFL step
    "piece": 120.0,  # s, hydrodynamic time per run_one_step
    "spin_up": 600.0,  # s, water-only SPH from the Manning state before the run
    "bed_exchange": "footprint",  # particles are wider than a cell: share over the kernel footprint
}


def largest_factor(years_per_storm, min_window):
    """The largest morphological factor: a mean storm's flow time (``years_per_storm``
    years of them) over the shortest hydrodynamic window it may have [-]."""
    return years_per_storm * storms_per_year() * SCENE["mean_storm_duration"] * 3600.0 / min_window


def storms_per_year():
    return 8760.0 / (SCENE["mean_storm_duration"] + SCENE["mean_interstorm_duration"])


def storm_fraction():
    """Fraction of the time it rains [-]."""
    return SCENE["mean_storm_duration"] / (SCENE["mean_storm_duration"] + SCENE["mean_interstorm_duration"])


def mean_intensity():
    """Mean storm intensity [m/s] (mean depth over mean duration)."""
    return SCENE["mean_storm_depth"] * 1e-3 / (SCENE["mean_storm_duration"] * 3600.0)


def channel_area():
    return SCENE["channel_area_cells"] * SCENE["dx"] ** 2


def make_grid(shape, seed):
    """The scene's raster: a plane tilted to the south edge (outlets) plus noise."""
    from landlab import RasterModelGrid

    dx = SCENE["dx"]
    grid = RasterModelGrid(shape, xy_spacing=dx)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, False)  # right, top, left, bottom
    rng = np.random.default_rng(seed)
    z = SCENE["initial_slope"] * grid.y_of_node + SCENE["roughness"] * rng.random(grid.number_of_nodes)
    z[grid.nodes_at_bottom_edge] = 0.0
    grid.add_field("topographic__elevation", z, at="node")
    return grid


def d8_copy(grid, depressions=False):
    """Drainage area [m^2] and steepest slope [-] of a copy of ``grid`` (D8)."""
    from landlab import RasterModelGrid
    from landlab.components import FlowAccumulator

    copy = RasterModelGrid(grid.shape, xy_spacing=grid.dx)
    copy.status_at_node[:] = grid.status_at_node
    copy.add_field("topographic__elevation", grid.at_node["topographic__elevation"].copy(), at="node")
    kwds = {"depression_finder": "DepressionFinderAndRouter"} if depressions else {}
    FlowAccumulator(copy, flow_director="D8", **kwds).run_one_step()
    return copy, copy.at_node["drainage_area"], copy.at_node["topographic__steepest_slope"]


def storm_flow(grid, intensity, particle_volume, rng):
    r"""Particles on the channel nodes in the steady uniform (Manning) flow of
    runoff ``intensity`` [m/s]: depth :math:`d = (n i A / (\Delta x \sqrt S))^{3/5}`,
    speed :math:`d^{2/3} \sqrt S / n` towards the D8 receiver;
    ``round(d dx^2 / V_p)`` (at least 1) particles of equal volume, uniformly at
    random in each channel cell. Returns (x, y, volume, u, v) [m, m^3, m/s]."""
    copy, area, slope = d8_copy(grid)
    dx = grid.dx
    core = grid.status_at_node == grid.BC_NODE_IS_CORE
    chan = np.flatnonzero(core & (area >= channel_area()))
    s = np.maximum(slope[chan], 1e-3)
    depth = (SCENE["mannings_n"] * intensity * area[chan] / (dx * np.sqrt(s))) ** 0.6
    speed = depth ** (2.0 / 3.0) * np.sqrt(s) / SCENE["mannings_n"]
    to = copy.at_node["flow__receiver_node"][chan]
    ex, ey = grid.x_of_node[to] - grid.x_of_node[chan], grid.y_of_node[to] - grid.y_of_node[chan]
    norm = np.maximum(np.hypot(ex, ey), 1e-300)
    water = depth * dx * dx
    count = np.maximum(np.round(water / particle_volume), 1).astype(np.int64)
    node = np.repeat(chan, count)
    x = grid.x_of_node[node] + (rng.random(node.size) - 0.5) * dx
    y = grid.y_of_node[node] + (rng.random(node.size) - 0.5) * dx
    rep = np.repeat
    return x, y, rep(water / count, count), rep(speed * ex / norm, count), rep(speed * ey / norm, count)


def spun_up_storm_flow(grid, particle_volume, duration, seed):
    """The mean storm's flow after ``duration`` [s] of water-only SPH from the
    Manning state of :func:`storm_flow` (rain at the mean intensity, channel
    mode): (x, y, volume, u, v) of its particles. The landscape run starts from
    it, so its first steps erode with a flow that has adjusted to the SPH's own
    depth and friction rather than with the seed's transient."""
    from landlab import RasterModelGrid

    from landlab_sph.components import ShallowWaterSPH

    water = RasterModelGrid(grid.shape, xy_spacing=grid.dx)
    water.status_at_node[:] = grid.status_at_node
    water.add_field("topographic__elevation", grid.at_node["topographic__elevation"].copy(), at="node")
    water.add_full("water__unit_flux_in", mean_intensity(), at="node")
    sph = ShallowWaterSPH(water, mannings_n=SCENE["mannings_n"], particle_spacing=0.5 * grid.dx,
                          channel_area_threshold=channel_area(), runoff_particle_volume=particle_volume,
                          seed=seed)
    x, y, vol, u, v = storm_flow(grid, mean_intensity(), particle_volume, np.random.default_rng(seed))
    sph.add_particles(x, y, vol, u=u, v=v)
    sph.run_one_step(duration)
    p = sph.particles
    return tuple(p[k].values for k in ("x", "y", "volume", "u", "v"))


def uplift_and_diffuse(grid, diffuser, years):
    grid.at_node["topographic__elevation"][grid.core_nodes] += SCENE["uplift"] * years
    diffuser.run_one_step(years)


def run_sph(shape, years, years_per_storm, seed=1, numerics=None, progress=None):
    """The SPH landscape model over ``years`` [yr]; returns (grid, sph, wall s,
    years simulated, run record)."""
    from landlab.components import LinearDiffuser, PrecipitationDistribution

    from landlab_sph.components import ShallowWaterSPH

    num = {**SPH_NUMERICS, **(numerics or {})}
    largest = largest_factor(years_per_storm, num["min_window"])
    grid = make_grid(shape, seed)
    rain = grid.add_zeros("water__unit_flux_in", at="node")
    sph = ShallowWaterSPH(
        grid, mannings_n=SCENE["mannings_n"], particle_spacing=0.5 * grid.dx,
        erosion_coefficient=SCENE["erosion_coefficient"], settling_velocity=SCENE["settling_velocity"],
        critical_shear_stress=SCENE["critical_shear_stress"], porosity=SCENE["porosity"],
        morphological_factor=largest,
        bed_change_fraction=num["bed_change_fraction"], bed_exchange=num["bed_exchange"],
        channel_area_threshold=channel_area(), runoff_particle_volume=num["particle_volume"],
        seed=num.get("birth_seed", seed),
    )
    diffuser = LinearDiffuser(grid, linear_diffusivity=SCENE["hillslope_diffusivity"])
    precip = PrecipitationDistribution(
        mean_storm_duration=SCENE["mean_storm_duration"], mean_interstorm_duration=SCENE["mean_interstorm_duration"],
        mean_storm_depth=SCENE["mean_storm_depth"], total_t=1e12, random_seed=seed,
    )
    t0 = time.perf_counter()
    x, y, volume, u, v = spun_up_storm_flow(grid, num["particle_volume"], num["spin_up"], seed)
    sph.add_particles(x, y, volume, u=u, v=v)
    n_rep = years_per_storm * storms_per_year()
    record = {"storms": 0, "hydro_s": 0.0, "pieces": 0, "initial_water_m3": float(volume.sum()), "particles": [],
              "storm_hours": [], "storm_intensity": [], "storm_years": []}
    done_years = 0.0
    while done_years < years - 0.02 * years_per_storm:  # no sliver of a storm at the end
        precip.update()
        duration = float(precip.storm_duration) * 3600.0  # s
        intensity = float(precip.intensity) * 1e-3 / 3600.0  # mm/h -> m/s
        rain[grid.core_nodes] = intensity
        y_storm = min(years_per_storm, years - done_years)
        target = (y_storm / years_per_storm) * n_rep * duration  # bed time the storm stands for [s]
        start = sph.morphology["time"]
        done = 0.0
        while done < 0.99 * target:  # the storm's years are scaled by done / target below
            remaining = target - done
            # a piece represents at most largest x piece: overshoot at most 2%
            piece = min(num["piece"], 1.02 * remaining / largest)
            sph.run_one_step(piece)
            done = sph.morphology["time"] - start
            record["hydro_s"] += piece
            record["pieces"] += 1
        rain[:] = 0.0
        represented = y_storm * done / target
        uplift_and_diffuse(grid, diffuser, represented)
        done_years += represented
        record["storms"] += 1
        record["particles"].append(sph.number_of_particles)
        record["storm_hours"].append(duration / 3600.0)
        record["storm_intensity"].append(intensity)
        record["storm_years"].append(represented)
        if progress is not None:
            progress(record, done_years, sph)
    return grid, sph, time.perf_counter() - t0, done_years, record


def realized_climate(record):
    """The storm climate an SPH run drew: (mean intensity [m/s] weighted by
    storm time, fraction of the time it rained [-])."""
    hours = np.array(record["storm_hours"]) * np.array(record["storm_years"])  # ~ storm time represented
    intensity = np.sum(np.array(record["storm_intensity"]) * hours) / np.sum(hours)
    fraction = np.sum(hours) * storms_per_year() / (np.sum(record["storm_years"]) * 8760.0)
    return float(intensity), float(fraction)


def stream_power_parameters(climate=None):
    """ErosionDeposition / SPACE parameters derived from the SPH's laws (see the
    module docstring): K [m^(1-3m) yr^(m-1)] and m, n of E = K Q^m S^n (Q in m^3/yr),
    the threshold omega_c [m/yr], the settling velocity v_s [m/yr] and the
    mean runoff [m/yr], for ``climate`` = (mean intensity [m/s], storm time
    fraction) (default: the scene's expected one)."""
    intensity, f = (mean_intensity(), storm_fraction()) if climate is None else climate
    phi = SCENE["porosity"]
    k_e = SCENE["erosion_coefficient"]
    m, n = 0.6, 0.7
    K = f ** (1.0 - m) * k_e * RHO_G * SCENE["mannings_n"] ** 0.6 * SECONDS_PER_YEAR ** (1.0 - m) / (
        (1.0 - phi) * SCENE["dx"] ** 0.6
    )
    return {
        "K": K, "m_sp": m, "n_sp": n,
        "sp_crit": f * k_e * SCENE["critical_shear_stress"] * SECONDS_PER_YEAR / (1.0 - phi),
        "v_s": f * SCENE["settling_velocity"] * SECONDS_PER_YEAR,  # near-bed factor 1
        "runoff_m_per_yr": f * intensity * SECONDS_PER_YEAR,
    }


def run_stream_power(shape, years, model, dt_years=2.0, seed=1, k_scale=1.0, climate=None):
    """The same scene with FlowAccumulator + ErosionDeposition or SPACE
    (``model`` "ErosionDeposition" or "SPACE"), K of
    :func:`stream_power_parameters` (for ``climate``) times ``k_scale``;
    returns (grid, wall s).
    Explicit ("basic") solvers at ``dt_years``: the adaptive ones recompute
    slopes that turn negative in depressions, whose power n = 0.7 is NaN."""
    from landlab.components import ErosionDeposition, FlowAccumulator, LinearDiffuser, Space

    p = stream_power_parameters(climate)
    phi = SCENE["porosity"]
    grid = make_grid(shape, seed)
    grid.add_full("water__unit_flux_in", p["runoff_m_per_yr"], at="node")
    fa = FlowAccumulator(grid, flow_director="D8", depression_finder="DepressionFinderAndRouter")
    fa.run_one_step()
    area = grid.at_node["drainage_area"]
    K = np.zeros(grid.number_of_nodes)
    z = grid.at_node["topographic__elevation"]
    if model == "ErosionDeposition":
        eroder = ErosionDeposition(grid, K=K, v_s=p["v_s"], m_sp=p["m_sp"], n_sp=p["n_sp"], sp_crit=p["sp_crit"])
    else:
        soil = grid.add_zeros("soil__depth", at="node")
        rock = grid.add_field("bedrock__elevation", z - soil, at="node")
        eroder = Space(grid, K_sed=K, K_br=K, F_f=phi, phi=phi, H_star=0.1, v_s=p["v_s"], m_sp=p["m_sp"],
                       n_sp=p["n_sp"], sp_crit_sed=(1.0 - phi) * p["sp_crit"], sp_crit_br=p["sp_crit"])
    diffuser = LinearDiffuser(grid, linear_diffusivity=SCENE["hillslope_diffusivity"])
    t0 = time.perf_counter()
    core = grid.core_nodes
    steps = max(int(np.ceil(years / dt_years - 1e-9)), 1)
    dt_years = years / steps
    for _ in range(steps):
        fa.run_one_step()
        channel = area >= channel_area()
        K[:] = np.where(channel, k_scale * p["K"], 0.0)  # fluvial erosion on channel nodes only, as in the SPH
        if model == "SPACE":
            eroder.K_br = K
            eroder.K_sed = (1.0 - phi) * K
        eroder.run_one_step(dt_years)
        if model == "SPACE":
            before = z.copy()
            uplift_and_diffuse(grid, diffuser, dt_years)
            rock[core] += SCENE["uplift"] * dt_years
            # diffusion moves soil: it fills first, and digs into rock only under no soil
            change = z - before - np.where(grid.status_at_node == grid.BC_NODE_IS_CORE, SCENE["uplift"] * dt_years, 0)
            soil[:] = np.maximum(soil + change, 0.0)
            rock[:] = z - soil
        else:
            uplift_and_diffuse(grid, diffuser, dt_years)
    return grid, time.perf_counter() - t0


def mean_lowering(grid, years, seed=1):
    """Mean lowering of the core nodes against the uplifted initial surface [m]
    (the sediment yield per unit area, in bed thickness)."""
    z0 = make_grid(grid.shape, seed).at_node["topographic__elevation"]
    core = grid.core_nodes
    return float(np.mean(z0[core] + SCENE["uplift"] * years - grid.at_node["topographic__elevation"][core]))


def yield_matched_scale(shape, years, target, climate=None, tolerance=0.02, iterations=8):
    """The factor on ErosionDeposition's K that gives the mean lowering ``target``
    [m] over ``years``: secant iterations on log(lowering) against log(factor)."""
    logs = []
    scale = 1.0
    for _ in range(iterations):
        grid, _ = run_stream_power(shape, years, "ErosionDeposition", k_scale=scale, climate=climate)
        got = mean_lowering(grid, years)
        logs.append((np.log(scale), np.log(max(got, 1e-12))))
        if abs(got / target - 1.0) < tolerance:
            break
        if len(logs) == 1:
            slope = 1.0
        else:
            (a0, b0), (a1, b1) = logs[-2], logs[-1]
            slope = (b1 - b0) / (a1 - a0) if a1 != a0 else 1.0
            slope = slope if slope > 0.05 else 1.0
        scale = float(np.exp(logs[-1][0] + (np.log(target) - logs[-1][1]) / slope))
    return scale


def landscape_metrics(grid):
    """Relief [m], concavity theta [-], steepness k_s [m^(2 theta)] and the fit's r^2,
    drainage density [1/m]."""
    from landlab.components import DrainageDensity

    copy, area, slope = d8_copy(grid, depressions=True)
    z = copy.at_node["topographic__elevation"]
    core = copy.core_nodes
    chan = np.zeros(copy.number_of_nodes, dtype=bool)
    chan[core] = area[core] >= channel_area()
    fit = chan & (slope > 0.0)
    if fit.sum() >= 3:
        p = np.polyfit(np.log(area[fit]), np.log(slope[fit]), 1)
        theta, ks = float(-p[0]), float(np.exp(p[1]))
        r2 = float(np.corrcoef(np.log(area[fit]), np.log(slope[fit]))[0, 1] ** 2)
    else:
        theta = ks = r2 = float("nan")
    dd = DrainageDensity(copy, channel__mask=chan.astype(np.uint8)).calculate_drainage_density()
    return {
        "relief_m": float(z[core].max() - z[core].min()),
        "mean_elevation_m": float(z[core].mean()),
        "concavity_theta": theta,
        "steepness_ks": ks,
        "fit_r2": r2,
        "drainage_density_per_m": float(dd),
        "channel_nodes": int(chan.sum()),
        "slope_area": (area[fit].tolist(), slope[fit].tolist()),
    }


def figure(path, results, z_start, years):
    """Maps of each model's change of elevation against the uplifted initial
    surface (negative: incision) and the slope-area plots."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(results)
    fig, axes = plt.subplots(1, n + 1, figsize=(3.9 * (n + 1), 4))
    change = {name: res["z"] - z_start - SCENE["uplift"] * years for name, res in results.items()}
    for c in change.values():  # only core nodes are uplifted
        c[0] = c[-1] = c[:, 0] = c[:, -1] = np.nan
    span = max(float(np.nanmax(np.abs(c))) for c in change.values())
    for ax, (name, c) in zip(axes[:n], change.items()):
        im = ax.imshow(c, origin="lower", cmap="RdBu", vmin=-span, vmax=span)
        ax.set_title(f"{name}:\nz - (z0 + U t) [m]", fontsize=9)
        fig.colorbar(im, ax=ax, shrink=0.8)
    for name, res in results.items():
        a, s = res["metrics"]["slope_area"]
        axes[n].loglog(a, s, ".", ms=2, alpha=0.4, label=f"{name} (theta = {res['metrics']['concavity_theta']:.2f})")
    axes[n].set_xlabel("drainage area [m^2]")
    axes[n].set_ylabel("slope [-]")
    axes[n].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shape", type=int, nargs=2, default=(100, 100))
    parser.add_argument("--years", type=float, default=2000.0)
    parser.add_argument("--years-per-storm", type=float, default=100.0)
    parser.add_argument("--particle-volume", type=float, default=SPH_NUMERICS["particle_volume"], help="m^3")
    parser.add_argument("--bed-exchange", choices=("node", "footprint"), default=SPH_NUMERICS["bed_exchange"])
    parser.add_argument("--quick", action="store_true", help="20 x 20 grid, 200 years")
    args = parser.parse_args()
    shape, years = (tuple(args.shape), args.years) if not args.quick else ((20, 20), 200.0)
    info = machine_info()
    run_sph((12, 12), 1.0, args.years_per_storm)  # compile (or load) every kernel before timing
    t_start = time.perf_counter()

    def progress(rec, done_years, sph):
        m = sph.morphology
        print(f"  storm {rec['storms']:4d}: {done_years:8.1f} yr, {sph.number_of_particles} particles, "
              f"hydro {rec['hydro_s']:.0f} s, {m['steps']} steps ({m['limited_steps']} limited), "
              f"mean factor {m['time'] / max(rec['hydro_s'], 1e-300):.3g}, wall {time.perf_counter() - t_start:.0f} s",
              flush=True)

    grid_sph, sph, wall_sph, years, record = run_sph(
        shape, years, args.years_per_storm,
        numerics={"particle_volume": args.particle_volume, "bed_exchange": args.bed_exchange}, progress=progress,
    )
    results = {"ShallowWaterSPH": (grid_sph, wall_sph)}
    climate = realized_climate(record)  # the comparators get the storms the SPH drew
    for model in ("ErosionDeposition", "SPACE"):
        results[model] = run_stream_power(shape, years, model, climate=climate)
    # a second calibration: ErosionDeposition's K scaled to the SPH's sediment yield
    scale = yield_matched_scale(shape, years, mean_lowering(grid_sph, years), climate=climate)
    matched = f"ErosionDeposition (K x {scale:.3g})"
    results[matched] = run_stream_power(shape, years, "ErosionDeposition", k_scale=scale, climate=climate)
    out = {}
    for name, (grid, wall) in results.items():
        out[name] = {"z": grid.at_node["topographic__elevation"].reshape(shape), "wall": wall,
                     "metrics": {**landscape_metrics(grid), "mean_lowering_m": mean_lowering(grid, years)}}
    rows = []
    for name, res in out.items():
        m = res["metrics"]
        rows.append([
            name, f"{years:.0f}", f"{60.0 * years / res['wall']:.3g}", f"{m['relief_m']:.3g}",
            f"{m['mean_lowering_m']:.3g}", f"{m['concavity_theta']:.3f}", f"{m['steepness_ks']:.3g}",
            f"{m['fit_r2']:.2f}",
            f"{m['drainage_density_per_m']:.4f}", m["channel_nodes"],
        ])
    header = ["model", "years", "years/min", "relief m", "lowering m", "theta", "k_s", "r^2", "Dd 1/m",
              "channel nodes"]
    morph = sph.morphology
    print(f"landscape {shape[0]} x {shape[1]}, dx = {SCENE['dx']} m, {record['storms']} storms x "
          f"{args.years_per_storm} yr")
    print(format_table(header, rows))
    b = sph.sediment_budget
    print(f"SPH sediment budget [m^3]: {b}; water residual {sph.water_budget['residual']:.3g} m^3")
    print(f"SPH morphology: {morph}; hydrodynamic time {record['hydro_s']:.0f} s, mean factor "
          f"{morph['time'] / record['hydro_s']:.3g}")
    print(f"climate drawn: mean intensity {climate[0] * 3.6e6:.3g} mm/h, storm time fraction {climate[1]:.4g} "
          f"(expected {mean_intensity() * 3.6e6:.3g} mm/h, {storm_fraction():.4g})")
    print(f"stream-power parameters derived from the SPH laws: {stream_power_parameters(climate)}")
    RESULTS_DIR.mkdir(parents=True, exist_ok=True)
    name = "bench_landscape" if shape == (100, 100) else f"bench_landscape_{shape[0]}x{shape[1]}"
    z_start = make_grid(shape, 1).at_node["topographic__elevation"].reshape(shape)
    figure(RESULTS_DIR / f"{name}.png", out, z_start, years)
    np.savez(RESULTS_DIR / f"{name}_surfaces.npz", start=z_start,
             **{name.split(" ")[0] if name != matched else "ErosionDeposition_matched": res["z"]
                for name, res in out.items()})
    payload = {
        "machine": info,
        "scene": SCENE,
        "sph_numerics": {**SPH_NUMERICS, "particle_volume": args.particle_volume},
        "shape": list(shape),
        "years_per_storm": args.years_per_storm,
        "years": years,
        "models": {
            name: {"wall_s": res["wall"], "years_per_minute": 60.0 * years / res["wall"],
                   **{k: v for k, v in res["metrics"].items() if k != "slope_area"}}
            for name, res in out.items()
        },
        "sph_sediment_budget": b,
        "sph_morphology": morph,
        "sph_run": record,
        "sph_water_budget": sph.water_budget,
        "climate_drawn": {"mean_intensity_mm_per_h": climate[0] * 3.6e6, "storm_fraction": climate[1]},
        "stream_power_parameters": stream_power_parameters(climate),
        "yield_matched_k_scale": scale,
    }
    print(write_json(name, payload))


if __name__ == "__main__":
    main()
