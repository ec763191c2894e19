r"""Convergence in the morphological acceleration: the landscape scene of
``bench_landscape.py`` with the adaptive factor's guard halved, and halved again.

The SPH runs each storm's hydrodynamics with an adaptive morphological factor
(``bed_change_fraction`` f: each CFL step's bed change stays within f times the
water depth at every node). Halving f halves the bed change a hydrodynamic step
may make, so the run is a time-step refinement of the bed's evolution; if the
acceleration is honest the landscape converges as f -> 0. For each f the
benchmark reports the hydrodynamic time, how often the guard limits the factor
(``morphology["limited_steps"] / ["steps"]``), the wall time, and the
difference of the final surface from that of the smallest f:

.. math:: e(f) = \frac{\lVert z_f - z_{f_{min}} \rVert_2}{\lVert z_{f_{min}} - z_0 - U t \rVert_2}

over core nodes (the RMS difference relative to the RMS fluvial-plus-creep
change), and the observed order :math:`\log_2 (e(4 f_{min}) / e(2 f_{min}))`.
The same storms (same seed) drive every run. The floor of e: a second run at
the smallest f whose particles are born with another jitter seed (the same
storms, the same physics; only where in its cell each particle is born), so that
the difference a perturbation of round-off size grows into is measured beside
the difference the guard makes.

    NUMBA_NUM_THREADS=1 python benchmarks/bench_morfac.py [--shape 30 30] [--years 2000]
        [--fractions 0.2 0.1 0.05]

Prints a table and writes ``benchmarks/results/bench_morfac.json``.
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import format_table, machine_info, write_json  # noqa: E402
from bench_landscape import SCENE, landscape_metrics, make_grid, mean_lowering, run_sph  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shape", type=int, nargs=2, default=(30, 30))
    parser.add_argument("--years", type=float, default=2000.0)
    parser.add_argument("--years-per-storm", type=float, default=100.0)
    parser.add_argument("--fractions", type=float, nargs="+", default=(0.2, 0.1, 0.05))
    args = parser.parse_args()
    shape = tuple(args.shape)
    info = machine_info()
    run_sph((12, 12), 1.0, args.years_per_storm)  # compile (or load) every kernel before timing
    z0 = make_grid(shape, 1).at_node["topographic__elevation"].copy()
    runs = {}
    for f in sorted(args.fractions, reverse=True):
        grid, sph, wall, years, record = run_sph(shape, args.years, args.years_per_storm,
                                                 numerics={"bed_change_fraction": f})
        m = sph.morphology
        runs[f] = {"z": grid.at_node["topographic__elevation"].copy(), "core": grid.core_nodes, "wall_s": wall,
                   "years": years, "hydro_s": record["hydro_s"], "steps": m["steps"],
                   "limited_fraction": m["limited_steps"] / max(m["steps"], 1),
                   "steps_over_guard": m["steps_over_guard"],
                   "metrics": {k: v for k, v in landscape_metrics(grid).items() if k != "slope_area"},
                   "lowering_m": mean_lowering(grid, years)}
        print(f"  f = {f}: {years:.0f} yr in {wall:.0f} s, {m['steps']} steps", flush=True)
    finest = min(runs)
    grid, sph, wall, years, record = run_sph(shape, args.years, args.years_per_storm,
                                             numerics={"bed_change_fraction": finest, "birth_seed": 2})
    floor_z = grid.at_node["topographic__elevation"].copy()
    ref, core = runs[finest]["z"], runs[finest]["core"]
    change = ref[core] - z0[core] - SCENE["uplift"] * runs[finest]["years"]
    scale = float(np.sqrt(np.mean(change**2)))
    rows = []
    for f, r in sorted(runs.items(), reverse=True):
        r["error"] = float(np.sqrt(np.mean((r["z"][core] - ref[core]) ** 2)) / scale) if f != finest else 0.0
        rows.append([f, f"{r['years']:.0f}", f"{r['hydro_s']:.0f}", r["steps"], f"{100 * r['limited_fraction']:.1f}",
                     r["steps_over_guard"], f"{r['wall_s']:.0f}", f"{r['metrics']['relief_m']:.3f}",
                     f"{r['metrics']['concavity_theta']:.3f}", f"{r['lowering_m']:.4f}", f"{100 * r['error']:.2f}"])
    floor = float(np.sqrt(np.mean((floor_z[core] - ref[core]) ** 2)) / scale)
    rows.append([f"{finest} (seed 2)", f"{years:.0f}", f"{record['hydro_s']:.0f}", sph.morphology["steps"],
                 f"{100 * sph.morphology['limited_steps'] / max(sph.morphology['steps'], 1):.1f}",
                 sph.morphology["steps_over_guard"], f"{wall:.0f}", f"{landscape_metrics(grid)['relief_m']:.3f}",
                 f"{landscape_metrics(grid)['concavity_theta']:.3f}", f"{mean_lowering(grid, years):.4f}",
                 f"{100 * floor:.2f}"])
    fs = sorted(runs)
    order = None
    if len(fs) >= 3 and runs[fs[1]]["error"] > 0:
        order = float(np.log2(runs[fs[2]]["error"] / runs[fs[1]]["error"]))
    print(f"landscape {shape[0]} x {shape[1]}, dx = {SCENE['dx']} m, {args.years:.0f} yr, "
          f"{args.years_per_storm:.0f} yr per storm; load {info['load_average_1min_at_start']}")
    print(format_table(["f", "years", "hydro s", "steps", "limited %", "over guard", "wall s", "relief m", "theta",
                        "lowering m", "e(f) %"], rows))
    print(f"RMS change of the finest run {scale:.4f} m; observed order {order}")
    write_json("bench_morfac", {"machine": info, "shape": shape, "years": args.years, "rms_change_m": scale,
                                "order": order, "floor": floor,
                                "runs": {str(f): {k: v for k, v in r.items() if k not in ("z", "core")}
                                         for f, r in runs.items()}})


if __name__ == "__main__":
    main()
