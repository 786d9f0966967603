#!/usr/bin/python3
"""Wall and CPU time of one oil-sand study on 1, 2 and 4 MPI ranks, measured in one run.

    benchmarks/mpi_quick.py --program build/examples/oil_sand_cyclic \\
        --config examples/oil_sand_cyclic/quick.toml --work out/mpi_quick [--ranks 1 2 4]

Runs the study as one process (no mpirun), then under `mpirun -n N` for each N (oversubscribed
where N exceeds the cores), one after the other; prints each run's wall time, the CPU time of
all its processes, the ratios to the one-process run, the machine's load average around each
run, and what handing out a task cost each worker rank (its own line, "ms each from asking rank
0 to getting one it had ready"); checks that every run wrote the one-process run's outputs
(tests/mpi_check.py's comparison). Docs: docs/oil-sand.md, "On MPI ranks"; docs/performance.md.
"""
import argparse
import os
import re
import resource
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import mpi_check  # noqa: E402


def timed(command, env):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    load = os.getloadavg()[0]
    start = time.monotonic()
    run = subprocess.run(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True)
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if run.returncode != 0:
        print(run.stdout[-4000:])
        sys.exit(f"mpi_quick: {' '.join(command)} exited with {run.returncode}")
    return wall, cpu, load, os.getloadavg()[0], run.stdout


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--program", required=True)
    p.add_argument("--config", required=True)
    p.add_argument("--work", required=True)
    p.add_argument("--mpirun", default="mpirun")
    p.add_argument("--ranks", type=int, nargs="+", default=[1, 2, 4])
    args = p.parse_args()
    env = mpi_check.environment()
    cores = os.cpu_count() or 1
    threads = os.environ.get("OMP_NUM_THREADS", str(cores))
    env["OMP_NUM_THREADS"] = threads
    os.makedirs(args.work, exist_ok=True)
    serial = os.path.join(args.work, "one_process")
    shutil.rmtree(serial, ignore_errors=True)
    print(f"mpi_quick: {args.config} on {cores} cores, OMP_NUM_THREADS={threads}; "
          f"{time.strftime('%Y-%m-%d %H:%M:%S %Z')}")
    results = [("one process",) + timed([args.program, "--config", args.config, "--out", serial],
                                        env)]
    for n in args.ranks:
        out = os.path.join(args.work, f"ranks{n}")
        shutil.rmtree(out, ignore_errors=True)
        command = [args.mpirun, "-n", str(n)] + (["--oversubscribe"] if n > cores else [])
        command += ["-x", "OMP_NUM_THREADS", args.program, "--config", args.config, "--out", out]
        results.append((f"{n} rank{'s' if n > 1 else ''}",) + timed(command, env))
        equal = mpi_check.compare(serial, out)
        handout = re.findall(r"^rank (\d+): (\d+) tasks; ([\d.e+-]+) ms each", results[-1][5],
                             re.M)
        costs = ", ".join(f"rank {r}: {t} tasks, {float(ms):.1f} ms" for r, t, ms in handout)
        print(f"mpi_quick: {n} ranks: {equal} files equal to the one-process run's"
              + (f"; handing out a task: {costs}" if costs else ""))
    base_wall, base_cpu = results[0][1], results[0][2]
    print(f"{'run':>12} {'wall [s]':>9} {'/ one':>6} {'CPU [s]':>8} {'/ one':>6} "
          f"{'load before, after':>19}")
    for name, wall, cpu, load0, load1, _ in results:
        print(f"{name:>12} {wall:9.1f} {wall / base_wall:6.2f} {cpu:8.1f} {cpu / base_cpu:6.2f} "
              f"{load0:9.1f}, {load1:.1f}")


if __name__ == "__main__":
    main()
