"""Thin water at full speed: the cost per particle-step of thin-water scenes against a dam break of as many particles.

Issues 16 and 17 ask that a particle-step of the V-catchment (channel and local
mode) and of the long-term landscape cost at most twice one of a dam break with
the same number of particles, and that the fixed cost of a sub-step be small.
Each scene is run to a state with water in it, then a window of
``run_one_step`` calls is timed; right after it, in the same process, a dam
break (:func:`bench_swe.dam_break`) with the window's mean particle count is
timed over as many sub-steps (medians of ``--repeats``), so that the ratio is
taken at one load. Particle-steps are counted by the force passes
(``SurfaceForces.counts``: passes, particles summed over them, pair searches,
passes in which some h stopped at its lists' limit).

Scenes (1 thread):

* ``vc-channel``: the V-catchment of ``bench_runoff.py`` at ``--vc-dx`` (5 m)
  nodes, channel mode, rain 10.8 mm/h, particles of 0.05 m x spacing^2 on a
  spacing of two nodes; minutes ``--vc-window`` (20-30) of the storm timed.
* ``vc-local``: the same catchment at 10 m nodes in local mode (runoff born
  where it falls) with 0.1 m^3 particles (a 1 mm sheet on 100 m^2 cells):
  minutes 6-8 timed (16,000 particles are born at 5.6 min, one per cell).
* ``landscape``: the scene of ``bench_landscape.py`` (``--shape``, 50 x 50),
  storms 2 to the last of ``--years`` (300) timed.

    NUMBA_NUM_THREADS=1 python benchmarks/bench_thin.py [--scenes vc-channel vc-local landscape]
"""

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import format_table, machine_info, write_json  # noqa: E402

RAIN = 10.8e-3 / 3600.0  # m/s
COUPLING = 60.0  # s


def _counts(sph):
    return dict(sph._forces.counts)


def _window(sph, calls, dt):
    """Time ``calls`` run_one_step(dt): wall [s] and the force-pass counts of the window."""
    before = _counts(sph)
    t0 = time.perf_counter()
    for _ in range(calls):
        sph.run_one_step(dt)
    wall = time.perf_counter() - t0
    after = _counts(sph)
    return wall, {k: after[k] - before[k] for k in after}


def v_catchment(dx, local):
    from landlab_sph.components import ShallowWaterSPH
    from landlab_sph.problems.setups import v_catchment_grid

    grid = v_catchment_grid(dx, 0.05, 0.02)
    grid.add_full("water__unit_flux_in", RAIN, at="node")
    spacing = 2.0 * dx
    if local:
        return ShallowWaterSPH(grid, particle_spacing=spacing, runoff_particle_volume=0.1, mannings_n=0.015, seed=1)
    return ShallowWaterSPH(grid, channel_area_threshold=1e4, particle_spacing=spacing,
                           runoff_particle_volume=0.05 * spacing**2, mannings_n=0.015, seed=1)


def scene_vc(local, args):
    sph = v_catchment(10.0 if local else args.vc_dx, local)
    start, end = (6.0, 8.0) if local else args.vc_window
    for _ in range(int(round(start * 60 / COUPLING))):
        sph.run_one_step(COUPLING)
    return sph, *_window(sph, int(round((end - start) * 60 / COUPLING)), COUPLING)


def scene_landscape(args):
    """bench_landscape's SPH run over ``args.years``, timed from the end of its first storm (100 yr)."""
    import bench_landscape as bl

    marks = []

    def progress(record, done_years, sph):
        marks.append((time.perf_counter(), _counts(sph), done_years, sph))

    bl.run_sph(tuple(args.shape), args.years, 100.0, progress=progress)
    (t0, c0, y0, _), (t1, c1, y1, sph) = marks[0], marks[-1]
    return sph, t1 - t0, {**{k: c1[k] - c0[k] for k in c1}, "years": y1 - y0}


def dam_break_rate(n, passes, repeats):
    """Wall seconds per particle-step of the dam break of ``n`` particles over ``passes`` sub-steps."""
    from bench_swe import dam_break

    sph = dam_break(n)
    sph.run_one_step(sph.calc_time_step())
    per = []
    for _ in range(repeats):
        dt = sph.calc_time_step()
        before = _counts(sph)
        t0 = time.perf_counter()
        sph.run_one_step(passes * dt * 0.999)
        wall = time.perf_counter() - t0
        after = _counts(sph)
        per.append(wall / (after["particle_passes"] - before["particle_passes"]))
    return float(np.median(per)), sph.number_of_particles


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", nargs="+", default=["vc-channel", "vc-local", "landscape"])
    parser.add_argument("--vc-dx", type=float, default=5.0)
    parser.add_argument("--vc-window", type=float, nargs=2, default=[20.0, 30.0], help="minutes of the storm timed")
    parser.add_argument("--shape", type=int, nargs=2, default=[50, 50])
    parser.add_argument("--years", type=float, default=300.0)
    parser.add_argument("--dam-passes", type=int, default=20)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    rows, results = [], []
    for name in args.scenes:
        if name == "landscape":
            sph, wall, counts = scene_landscape(args)
        else:
            sph, wall, counts = scene_vc(name == "vc-local", args)
        ps = counts["particle_passes"]
        n_mean = ps / max(counts["passes"], 1)
        dam, n_dam = dam_break_rate(max(int(round(n_mean)), 16), args.dam_passes, args.repeats)
        res = {"scene": name, "wall_s": wall, **counts, "mean_particles": n_mean,
               "us_per_particle_step": 1e6 * wall / ps, "particle_steps_per_s": ps / wall,
               "ms_per_pass": 1e3 * wall / counts["passes"], "dam_break_particles": n_dam,
               "dam_break_us_per_particle_step": 1e6 * dam, "ratio_to_dam_break": wall / ps / dam,
               "load": os.getloadavg()[0]}
        results.append(res)
        rows.append([name, f"{n_mean:.0f}", counts["passes"], f"{counts['searches'] / counts['passes']:.2f}",
                     f"{counts['capped'] / counts['passes']:.2f}", f"{res['particle_steps_per_s']:.3g}",
                     f"{res['us_per_particle_step']:.2f}", f"{res['ms_per_pass']:.2f}",
                     f"{res['dam_break_us_per_particle_step']:.2f}", f"{res['ratio_to_dam_break']:.2f}",
                     f"{res['load']:.1f}"])
        print(rows[-1], flush=True)
    print(format_table(["scene", "particles", "passes", "searches/pass", "capped/pass", "particle-steps/s",
                        "us/particle-step", "ms/pass", "dam break us/p-s", "ratio", "load"], rows))
    path = write_json("bench_thin", {"machine": machine_info(), "args": vars(args), "results": results})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
