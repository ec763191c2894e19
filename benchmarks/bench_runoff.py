"""Only where the water is: storm runoff through ShallowWaterSPH (channel mode) and OverlandFlow.

The catchment is the tilted V-catchment of the overland-flow literature
(Di Giammarco et al. 1996; Kollet & Maxwell 2006, their test 3; Sulis et al.
2010): two planes 800 m wide and 1000 m long slope at ``--hillslope`` (0.05)
towards a channel 20 m wide that slopes at ``--channel-slope`` (0.02) to the
outlet, 1620 m x 1000 m in all. On nodes of ``--dx`` m (2: 811 x 501 nodes)
its edges are closed but for the channel's end (the outlet, FIXED_VALUE
nodes across the channel's width). Its rain has a closed-form steady outflow,
``rain rate x area`` (4.86 m^3/s for 10.8 mm/h), that both models must approach
while the storm lasts.

Why not a landscape grown by an erosion model (an earlier version of this
benchmark did): the 2D model moves water on a smooth (bicubic) surface through
the nodes, and the channels such models cut are one node wide. D8 channels
that step diagonally pass through cell corners where the surface is a saddle
between two hillslope nodes: chains of pits (79 % of the channel nodes of a
bilinearly refined D8 landscape were flat once filled). D4 channels follow grid
lines, but a one-node channel between hillslopes rising 5-20 m per node turns
every few nodes, and the surface dips by up to 1 m inside each bend: on a 500 x
500 D4 landscape of 10 m nodes the surface's pits held 6e4 m^3, half of a
5 mm storm. Water stays in those pits in any model that moves on the surface.

The storm: ``--intensity`` mm/h (10.8, i.e. 3e-6 m/s) for ``--storm`` s
(5400) on every node, then dry weather to ``--duration`` s (9000); coupling
step 60 s. Manning n = 0.015 everywhere (both models take one n).

* ShallowWaterSPH, channel mode (``channel_area_threshold`` = ``--threshold``
  m^2, 1e4): runoff is routed at once down the D8 receivers to the channel
  and born there as particles of ``--particle-volume`` m^3 (0.8, a 5 cm
  column on the particle spacing) on a particle spacing of
  ``--particle-spacing`` node spacings (2: 4 m, five particles across the
  channel). The hillslope routing takes no time: the planes' sheet flow (about
  half an hour to cross 800 m) is skipped, so SPH's hydrograph rises earlier.
* Landlab's OverlandFlow (de Almeida et al. 2012) on the whole grid with the
  same rain as ``rainfall_intensity``, ``steep_slopes=True``,
  its own ``calc_time_step``; its outflow is the rain added minus the water
  stored on the core nodes (the mass balance: its only sink is the outlet).

The particle volume sets the depth SPH resolves, about ``V / spacing^2``.
With volumes much larger than the flow's depth times the spacing squared the
particles are isolated, their smoothing lengths go to the cap and their depths
(and speeds, by Manning) collapse; and a channel narrower than about four
particle spacings is seen by the kernel as a wider, shallower one.

Reported: wall time of each whole run and their ratio (one run each: they take
minutes; the machine is shared, so the per-step costs are medians), the wet
fraction (nodes deeper than 1 mm and than 1 cm, mean over the coupling steps), and the outlet
hydrographs against the steady outflow (mean and spread over the storm's
last third, rise to 0.9 Q_ss, fall below Q_ss / 2 after the storm), their
peak, time to peak and total outflow volume. SPH's hydrograph is its outlet
gauge (``outlet_hydrograph["discharge"]``, the flow through the gauge lines
inside the outlet, :func:`landlab_sph.surface.gauge.outlet_gauge_cells`);
beside it, the same statistics of the outflow counted particle by particle
(``outlet_hydrograph["removal"]``), and for both the step-to-step jitter
(:func:`landlab_sph.surface.gauge.hydrograph_jitter`: std of the first
difference about an 11-step Savitzky-Golay trend, over the peak) and the
gauge's time integral against the volume counted out. Also (a): the cost of
a dry ``run_one_step`` (no particles, no runoff) on the same grid, median of
``--repeat`` calls, against the median wet step of the storm. Threads: set by
``--threads`` (``NUMBA_NUM_THREADS`` and ``OMP_NUM_THREADS``, default 2).
Prints a table and writes ``benchmarks/results/bench_runoff.json`` and
``bench_runoff.png`` (the hydrographs)::

    python benchmarks/bench_runoff.py [--dx 2] [--threads 2]
"""

import argparse
import os
import sys

_parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
_parser.add_argument("--dx", type=float, default=2.0, help="node spacing [m] (2: 811 x 501 nodes)")
_parser.add_argument("--hillslope", type=float, default=0.05, help="slope of the planes towards the channel")
_parser.add_argument("--channel-slope", type=float, default=0.02, help="slope of the channel to the outlet")
_parser.add_argument("--threads", type=int, default=2)
_parser.add_argument("--intensity", type=float, default=10.8, help="rain [mm/h]")
_parser.add_argument("--storm", type=float, default=5400.0, help="storm duration [s]")
_parser.add_argument("--duration", type=float, default=9000.0, help="run duration [s]")
_parser.add_argument("--threshold", type=float, default=1e4, help="channel drainage area [m^2]")
_parser.add_argument("--particle-spacing", type=float, default=2.0, help="particle spacing [node spacings]")
_parser.add_argument("--particle-volume", type=float, default=0.8,
                     help="runoff particle volume [m^3] (0.8: 5 cm on the 4 m spacing)")
_parser.add_argument("--repeat", type=int, default=20, help="dry steps timed")
_parser.add_argument("--sph-only", action="store_true", help="skip the OverlandFlow run (SPH's hydrographs only)")
ARGS = _parser.parse_args() if __name__ == "__main__" else _parser.parse_args([])
os.environ["NUMBA_NUM_THREADS"] = str(ARGS.threads)
os.environ["OMP_NUM_THREADS"] = str(ARGS.threads)

import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import RESULTS_DIR, format_table, machine_info, write_json  # noqa: E402

NAME = "bench_runoff"
MANNING = 0.015
COUPLING = 60.0
WET_DEPTHS = (1e-3, 1e-2)  # m


def catchment():
    """The V-catchment raster (:func:`landlab_sph.problems.setups.v_catchment_grid`)."""
    from landlab_sph.problems.setups import v_catchment_grid

    return v_catchment_grid(ARGS.dx, ARGS.hillslope, ARGS.channel_slope)


def steady_discharge(grid):
    """Rain rate x the area that drains to the outlet (the core cells) [m^3/s]."""
    from landlab_sph.problems.v_catchment import steady_discharge as closed_form

    return closed_form(ARGS.intensity * 1e-3 / 3600.0, grid.core_nodes.size * grid.dx * grid.dy)


def wet_fractions(depth):
    """Fractions of the nodes deeper than each of ``WET_DEPTHS``."""
    return [np.count_nonzero(depth > d) / depth.size for d in WET_DEPTHS]


def progress(model, t, start, what):
    """A line on stderr every 10 simulated minutes (the runs take minutes)."""
    if round(t) % 600 == 0:
        print(f"  {model}: t = {t / 60:.0f} min, {what}, wall {time.perf_counter() - start:.0f} s",
              file=sys.stderr, flush=True)


def rain_at(t):
    return ARGS.intensity * 1e-3 / 3600.0 if t < ARGS.storm - 1e-9 else 0.0


def peak_stats(times, q):
    k = int(np.argmax(q))
    return float(q[k]), float(times[k])


def run_sph():
    from landlab_sph.components import ShallowWaterSPH

    grid = catchment()
    rate = grid.add_zeros("water__unit_flux_in", at="node")
    t0 = time.perf_counter()
    sph = ShallowWaterSPH(grid, channel_area_threshold=ARGS.threshold, particle_spacing=ARGS.particle_spacing * grid.dx,
                          runoff_particle_volume=ARGS.particle_volume, mannings_n=MANNING)
    setup = time.perf_counter() - t0
    wet, rain_cost, particles = [], [], 0
    t = 0.0
    start = time.perf_counter()
    while t < ARGS.duration - 1e-9:
        rate[:] = rain_at(t)  # (closed nodes take no runoff)
        s0 = time.perf_counter()
        sph.run_one_step(COUPLING)
        if rain_at(t) > 0.0:  # the wet steps of (a)
            rain_cost.append(time.perf_counter() - s0)
        t += COUPLING
        wet.append(wet_fractions(grid.at_node["surface_water__depth"]))
        progress("ShallowWaterSPH", t, start, f"{sph.number_of_particles} particles")
        particles = max(particles, sph.number_of_particles)
    wall = time.perf_counter() - start
    q = sph.outlet_hydrograph
    b = sph.water_budget
    # (a) a dry step on the same grid: a fresh component, no particles, no runoff
    dry_grid = catchment()
    dry_grid.add_zeros("water__unit_flux_in", at="node")
    dry = ShallowWaterSPH(dry_grid, channel_area_threshold=ARGS.threshold, particle_spacing=ARGS.particle_spacing * dry_grid.dx)
    dry.run_one_step(COUPLING)
    dry_cost = []
    for _ in range(ARGS.repeat):
        s0 = time.perf_counter()
        dry.run_one_step(COUPLING)
        dry_cost.append(time.perf_counter() - s0)
    peak, t_peak = peak_stats(q["time"], q["discharge"])
    return {
        "wall_s": wall, "setup_s": setup, "wet_fraction": np.mean(wet, axis=0).tolist(), "peak_m3_s": peak,
        "time_to_peak_s": t_peak, "outflow_m3": b["removed"], "rain_m3": b["runoff"],
        "budget_residual_rel": b["residual"] / b["added"], "max_particles": particles,
        "wet_step_median_s": float(np.median(rain_cost)), "dry_step_median_s": float(np.median(dry_cost)),
        "hydrograph": {"time": q["time"].tolist(), "discharge": q["discharge"].tolist()},
        "counted": {"time": q["time"].tolist(), "discharge": q["removal"].tolist()},
        "gauge_integral_m3": float(np.sum(q["discharge"]) * COUPLING),
    }


def run_overland_flow():
    from landlab.components import OverlandFlow

    grid = catchment()
    h = grid.add_zeros("surface_water__depth", at="node")
    h[:] = 1e-5
    of = OverlandFlow(grid, mannings_n=MANNING, steep_slopes=True)
    core = grid.core_nodes
    area = grid.dx * grid.dy
    stored0 = float(np.sum(h[core])) * area
    rain_in, out_prev = 0.0, 0.0
    times, q, wet, steps = [], [], [], 0
    t = 0.0
    start = time.perf_counter()
    while t < ARGS.duration - 1e-9:
        end = t + COUPLING
        r = rain_at(t)
        of.rainfall_intensity = r
        while t < end - 1e-9:
            dt = min(of.calc_time_step(), end - t)
            of.run_one_step(dt=dt)
            rain_in += r * dt * core.size * area
            t += dt
            steps += 1
        out = rain_in - (float(np.sum(h[core])) * area - stored0)
        times.append(t)
        q.append((out - out_prev) / COUPLING)
        out_prev = out
        wet.append(wet_fractions(h))
        progress("OverlandFlow", t, start, f"{steps} steps")
    wall = time.perf_counter() - start
    peak, t_peak = peak_stats(np.array(times), np.array(q))
    return {
        "wall_s": wall, "wet_fraction": np.mean(wet, axis=0).tolist(), "peak_m3_s": peak, "time_to_peak_s": t_peak,
        "outflow_m3": out_prev, "rain_m3": rain_in, "steps": steps,
        "hydrograph": {"time": times, "discharge": q},
    }


def hydrograph_stats(hyd, q_ss):
    """Against the steady outflow ``q_ss``: mean and std of the discharge over the
    storm's last third, the time its 5-step running mean first reaches 0.9 q_ss
    and, after the storm, the time it falls below q_ss / 2 [s]."""
    from landlab_sph.surface.gauge import hydrograph_jitter

    t, q = np.asarray(hyd["time"]), np.asarray(hyd["discharge"])
    late = (t > 2.0 * ARGS.storm / 3.0) & (t <= ARGS.storm + 1e-9)
    smooth = np.convolve(q, np.ones(5) / 5.0, mode="same")
    after = t > ARGS.storm + 1e-9
    low = after & (q < 0.5 * q_ss)
    return {
        "jitter_over_peak": hydrograph_jitter(q),
        "late_storm_mean_over_steady": float(q[late].mean() / q_ss),
        "late_storm_std_over_steady": float(q[late].std() / q_ss),
        "rise_s": float(t[np.argmax(smooth >= 0.9 * q_ss)]) if np.any(smooth >= 0.9 * q_ss) else float("nan"),
        "fall_s": float(t[np.argmax(low)]) if low.any() else float("nan"),
    }


def plot_hydrographs(sph, of):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for name, r in (("ShallowWaterSPH (channel mode)", sph), ("OverlandFlow (whole grid)", of)):
        hyd = r["hydrograph"]
        ax.plot(np.array(hyd["time"]) / 60.0, hyd["discharge"], label=name)
    ax.axvspan(0.0, ARGS.storm / 60.0, color="0.9", label=f"storm, {ARGS.intensity:g} mm/h")
    ax.set_xlabel("time [min]")
    ax.set_ylabel("outlet discharge [m$^3$/s]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(RESULTS_DIR / f"{NAME}.png", dpi=120)


def main():
    grid = catchment()
    q_ss = steady_discharge(grid)
    print(f"V-catchment {grid.shape[0]} x {grid.shape[1]} nodes of {ARGS.dx:g} m; steady outflow "
          f"{q_ss:.2f} m3/s; threads {ARGS.threads}")
    sph = run_sph()
    counted = {**sph, **hydrograph_stats(sph["counted"], q_ss)}
    peak, t_peak = peak_stats(np.asarray(sph["counted"]["time"]), np.asarray(sph["counted"]["discharge"]))
    counted.update(peak_m3_s=peak, time_to_peak_s=t_peak)
    sph["counted_stats"] = {k: counted[k] for k in ("jitter_over_peak", "late_storm_mean_over_steady",
                                                   "late_storm_std_over_steady", "rise_s", "fall_s", "peak_m3_s")}
    runs = [("ShallowWaterSPH (channels)", sph), ("  counted outflow", counted)]
    of = None
    if not ARGS.sph_only:
        of = run_overland_flow()
        runs.append(("OverlandFlow (whole grid)", of))
    for _, r in runs:
        if r is not counted:
            r.update(hydrograph_stats(r["hydrograph"], q_ss))
    rows = []
    for name, r in runs:
        rows.append([name, f"{r['wall_s']:.1f}", *(f"{100 * w:.2f}" for w in r["wet_fraction"]),
                     f"{r['peak_m3_s']:.2f}", f"{r['time_to_peak_s']:.0f}", f"{r['outflow_m3']:.0f}",
                     f"{r['rain_m3']:.0f}", f"{r['late_storm_mean_over_steady']:.3f}",
                     f"{r['late_storm_std_over_steady']:.3f}", f"{100 * r['jitter_over_peak']:.2f}",
                     f"{r['rise_s'] / 60:.0f}", f"{r['fall_s'] / 60:.0f}"])
    wet_heads = [f"wet > {1e3 * d:g} mm [%]" for d in WET_DEPTHS]
    print(format_table(["model", "wall [s]", *wet_heads, "peak [m3/s]", "t_peak [s]", "outflow [m3]", "rain [m3]",
                        "mean Q / Q_ss", "std / Q_ss", "jitter [% peak]", "rise [min]", "fall [min]"],
                       rows))
    print(f"SPH gauge integral {sph['gauge_integral_m3']:.0f} m3 against {sph['outflow_m3']:.0f} m3 counted out "
          f"({sph['gauge_integral_m3'] / sph['outflow_m3'] - 1:+.2%})")
    if of is None:
        path = write_json(NAME + "_sph", {"machine": machine_info(), "args": vars(ARGS), "nodes": list(grid.shape),
                                          "steady_discharge_m3_s": q_ss, "sph": sph})
        print(f"wrote {path}")
        return
    plot_hydrographs(sph, of)
    ratio = of["wall_s"] / sph["wall_s"]
    dry_ratio = sph["wet_step_median_s"] / sph["dry_step_median_s"]
    print(f"OverlandFlow / SPH wall time: {ratio:.1f}; peak SPH/OF {sph['peak_m3_s'] / of['peak_m3_s']:.2f}, "
          f"time to peak SPH - OF {sph['time_to_peak_s'] - of['time_to_peak_s']:+.0f} s, "
          f"outflow SPH/OF {sph['outflow_m3'] / of['outflow_m3']:.2f}")
    print(f"(a) dry step {1e3 * sph['dry_step_median_s']:.2f} ms, wet step {1e3 * sph['wet_step_median_s']:.0f} ms "
          f"(medians): ratio {dry_ratio:.0f}; SPH budget residual {sph['budget_residual_rel']:.1e} (relative); "
          f"at most {sph['max_particles']} particles; OverlandFlow {of['steps']} steps")
    path = write_json(NAME, {
        "machine": machine_info(), "args": vars(ARGS), "nodes": list(grid.shape),
        "steady_discharge_m3_s": q_ss, "sph": sph, "overland_flow": of,
        "wall_ratio_of_over_sph": ratio, "wet_over_dry_step": dry_ratio,
    })
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
