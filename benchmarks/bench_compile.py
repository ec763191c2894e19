"""First-run compile time of the default scene (issue 18): what ``landlab-sph run`` compiles on a cold cache.

Each repeat runs, in a fresh interpreter with an empty ``NUMBA_CACHE_DIR`` (a
fresh install as far as numba's cache goes) and one thread
(``NUMBA_NUM_THREADS=1``; ``--threads``), the built-in scene of ``landlab-sph run`` for
``--duration`` s of flow (``--set run.duration_s``; 60 s: six coupling steps,
the first particles born, moving and leaving), no output files, once with
``LANDLAB_SPH_PARALLEL_FROM=0`` (the parallel build of every ``pjit``
function, as before the size dispatch) and once with the default (serial
builds below 20000 particles), alternated. It records numba's ``numba:compile`` events (one per function
and signature compiled; a callee's compile nests inside its caller's, and its
time is counted once, in the callee's "own" time) and reports:

* ``compile_s``: the time spent compiling, summed over the outermost events;
* ``functions`` / ``signatures``: how many functions compiled and with how
  many signatures in all (more signatures than functions: specialisations);
* ``first_run_s``: the wall time from before ``import landlab_sph`` to the end
  of the run; ``warm_run_s``: the same again with the cache just written
  (a second fresh interpreter), so ``first_run_s - warm_run_s`` is what a
  cold cache costs the user;
* the functions with the largest own compile time (``--top``).

The load average (``uptime``) is printed beside each repeat: the machine is
shared, compile time scales with it. Medians over ``--repeats`` (3) are in the
table; ``benchmarks/results/bench_compile.json`` has every repeat and the
per-function times.

One command: ``python benchmarks/bench_compile.py [--repeats 3] [--duration 60] [--threads 1]``.
"""

import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import format_table, machine_info, run_worker, write_json  # noqa: E402


def worker(duration):
    """Run the default scene for ``duration`` s; print one JSON line of compile events."""
    t0 = time.perf_counter()
    import numba.core.event as ev

    stack = []  # [name, start, cpu start, children's inclusive time, children's cpu]
    own = {}  # qualified name -> [own seconds, signatures, own cpu seconds]
    top = [0.0, 0.0]
    sigs = {}  # qualified name -> the argument types of each signature compiled

    class Recorder(ev.Listener):
        def on_start(self, event):
            disp = event.data["dispatcher"]
            name = f"{disp.py_func.__module__}.{disp.py_func.__qualname__}"
            stack.append([name, time.perf_counter(), time.thread_time(), 0.0, 0.0])

        def on_end(self, event):
            name, start, cpu_start, children, children_cpu = stack.pop()
            took, cpu = time.perf_counter() - start, time.thread_time() - cpu_start
            entry = own.setdefault(name, [0.0, 0, 0.0])
            entry[0] += took - children
            entry[1] += 1
            entry[2] += cpu - children_cpu
            sigs.setdefault(name, []).append(str(tuple(event.data["args"])))
            if stack:
                stack[-1][3] += took
                stack[-1][4] += cpu
            else:
                top[0] += took
                top[1] += cpu

    ev.register("numba:compile", Recorder())
    from landlab_sph.job.cli import build_scene, run_scene

    run = build_scene(None, [f"run.duration_s={duration}"])
    run_scene(out_dir=None, quiet=True, run=run)
    wall, cpu = time.perf_counter() - t0, time.process_time()
    print(
        json.dumps(
            {
                "wall_s": wall,
                "cpu_s": cpu,
                "compile_s": top[0],
                "compile_cpu_s": top[1],
                "functions": len(own),
                "signatures": sum(v[1] for v in own.values()),
                "own_s": {k: v[0] for k, v in own.items()},
                "own_cpu_s": {k: v[2] for k, v in own.items()},
                "own_signatures": {k: v[1] for k, v in own.items()},
                "argument_types": sigs,
                "particles_at_end": int(run.sph.number_of_particles),
            }
        )
    )


def _load():
    return os.getloadavg()[0]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--duration", type=float, default=60.0, help="flow time of the scene [s]")
    parser.add_argument("--top", type=int, default=12, help="functions listed by own compile time")
    parser.add_argument("--name", default="bench_compile", help="results/NAME.json")
    parser.add_argument("--parallel-from", type=int, default=20000, help="LANDLAB_SPH_PARALLEL_FROM of the new builds")
    parser.add_argument("--threads", type=int, default=1, help="NUMBA_NUM_THREADS of the runs")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        worker(args.duration)
        return None

    base = {"NUMBA_NUM_THREADS": str(args.threads), "OMP_NUM_THREADS": "1", "OMP_WAIT_POLICY": "PASSIVE"}
    configs = {  # alternated within each repeat: the machine's load drifts
        "parallel builds only (as before)": {"LANDLAB_SPH_PARALLEL_FROM": "0"},
        f"serial below {args.parallel_from} (default)": {"LANDLAB_SPH_PARALLEL_FROM": str(args.parallel_from)},
    }
    repeats = {name: [] for name in configs}
    for k in range(args.repeats):
        for name, extra in configs.items():
            cache = tempfile.mkdtemp(prefix="lsph_numba_cache_")
            env = {**base, **extra, "NUMBA_CACHE_DIR": cache}
            try:
                load = _load()
                cold = run_worker([__file__, "--worker", "--duration", args.duration], env)
                warm = run_worker([__file__, "--worker", "--duration", args.duration], env)
            finally:
                shutil.rmtree(cache, ignore_errors=True)
            rep = {
                "load_1min": load,
                "compile_s": cold["compile_s"],
                "compile_cpu_s": cold["compile_cpu_s"],
                "functions": cold["functions"],
                "signatures": cold["signatures"],
                "first_run_s": cold["wall_s"],
                "first_run_cpu_s": cold["cpu_s"],
                "warm_run_s": warm["wall_s"],
                "warm_run_cpu_s": warm["cpu_s"],
                "warm_compile_s": warm["compile_s"],
                "particles_at_end": cold["particles_at_end"],
                "own_s": cold["own_s"],
                "own_cpu_s": cold["own_cpu_s"],
                "own_signatures": cold["own_signatures"],
            }
            repeats[name].append(rep)
            print(
                f"repeat {k + 1}, {name}: load {load:.2f}  compile {rep['compile_s']:.1f} s"
                f" (CPU {rep['compile_cpu_s']:.1f} s)  first run {rep['first_run_s']:.1f} s  warm run"
                f" {rep['warm_run_s']:.1f} s  ({rep['functions']} functions, {rep['signatures']} signatures,"
                f" {rep['particles_at_end']} particles)",
                flush=True,
            )

    def med(name, key):
        return statistics.median(r[key] for r in repeats[name])

    print()
    print(
        format_table(
            ["builds", "load (1 min)", "compile [s]", "compile CPU [s]", "first run [s]", "warm run [s]",
             "cold cost [s]", "functions", "signatures"],
            [
                [
                    name,
                    f"{med(name, 'load_1min'):.2f}",
                    f"{med(name, 'compile_s'):.1f}",
                    f"{med(name, 'compile_cpu_s'):.1f}",
                    f"{med(name, 'first_run_s'):.1f}",
                    f"{med(name, 'warm_run_s'):.1f}",
                    f"{med(name, 'first_run_s') - med(name, 'warm_run_s'):.1f}",
                    repeats[name][0]["functions"],
                    repeats[name][0]["signatures"],
                ]
                for name in configs
            ],
        )
    )
    last = repeats[list(configs)[-1]]
    names = sorted(last[0]["own_cpu_s"], key=lambda n: -statistics.median(r["own_cpu_s"].get(n, 0.0) for r in last))
    rows = [
        [
            n.replace("landlab_sph.", ""),
            f"{statistics.median(r['own_cpu_s'].get(n, 0.0) for r in last):.2f}",
            last[0]["own_signatures"][n],
        ]
        for n in names[: args.top]
    ]
    print()
    print(f"{list(configs)[-1]}: the largest own compile times")
    print(format_table(["function", "own compile CPU [s] (median)", "signatures"], rows))
    path = write_json(args.name, {"machine": machine_info(), "duration_s": args.duration, "threads": args.threads,
                                  "configs": configs,
                                  "repeats": repeats})
    print(f"\nwritten {path}")
    return repeats


if __name__ == "__main__":
    main()
