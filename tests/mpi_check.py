#!/usr/bin/python3
"""oil_sand_cyclic on MPI ranks (tests/oil_sand_cyclic.cmake, docs/oil-sand.md "On MPI ranks").

same: runs `mpirun -n N oil_sand_cyclic --config C --out WORK/ranks` and compares its outputs
      with a one-process run's (--serial): every CSV, sample and history file byte for byte,
      checks.csv without its wall_s and mpi_rank columns, prepared_*.toml without wall_seconds,
      report.md without its wall times, and plot.py's figures drawn from both; the cases must
      have run on more than one rank (checks.csv mpi_rank).
kill: starts the run, kills rank 1 with SIGKILL while it runs a case (while it holds the case's
      history file open), and checks that the run ends (no hang), fails, writes no summary.csv
      and names that case as missing: from rank 0 when mpirun ends the job (default), or, with
      --recovery (mpirun --enable-recovery), once rank 0 gives rank 1 up (--rank-timeout-seconds);
      then runs it again with --resume and compares its outputs with an uninterrupted
      one-process run's, as `same` does.
Run as root, Open MPI needs OMPI_ALLOW_RUN_AS_ROOT=1 and OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1: this
script sets them for the runs it starts.
"""
import argparse
import csv
import filecmp
import glob
import os
import shutil
import signal
import subprocess
import sys
import time


def fail(message):
    print("mpi_check: FAIL: " + message)
    sys.exit(1)


def environment():
    env = dict(os.environ)
    env["OMPI_ALLOW_RUN_AS_ROOT"] = "1"
    env["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] = "1"
    return env


def mpirun_command(args, ranks, out, extra):
    command = [args.mpirun, "-n", str(ranks)]
    if ranks > (os.cpu_count() or 1) or args.oversubscribe:
        command.append("--oversubscribe")
    # The ranks' OpenMP thread count per case as the one-process run's (its default: one per
    # core), whatever core each rank is bound to.
    threads = os.environ.get("OMP_NUM_THREADS", str(os.cpu_count() or 1))
    command += ["-x", "OMP_NUM_THREADS=" + threads] + extra
    return command + [args.program, "--config", args.config, "--out", out]


def rows_without(path, columns):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    keep = [k for k, c in enumerate(rows[0]) if c not in columns]
    return [[r[k] for k in keep] for r in rows]


def report_without_wall_times(path):
    """report.md without the run's wall time and the cases table's wall [s] column."""
    out, wall = [], None
    with open(path) as f:
        for line in f:
            if line.startswith("Wall time of this run"):
                continue
            cells = line.rstrip("\n").split(" | ")
            if "wall [s]" in cells:
                wall = cells.index("wall [s]")
            elif wall is not None and not line.startswith("|"):
                wall = None
            elif wall is not None and not line.startswith("|---"):
                del cells[wall]
                line = " | ".join(cells) + "\n"
            out.append(line)
    return out


def compare(serial, ranks):
    compared = 0
    for pattern in ("summary.csv", "cycles.csv", "moduli_by_contact.csv", "history_*.csv",
                    "consolidation_*.csv", "sample_*.vds", "measured.csv", "vtk/*"):
        names = sorted(os.path.relpath(p, serial) for p in glob.glob(os.path.join(serial, pattern)))
        for name in names:
            other = os.path.join(ranks, name)
            if not os.path.exists(other):
                fail(f"{name} is missing from the MPI run's output")
            if not filecmp.cmp(os.path.join(serial, name), other, shallow=False):
                fail(f"{name} differs from the one-process run's")
            compared += 1
    for pattern in ("history_*.csv", "sample_*.vds", "vtk/*"):
        if len(glob.glob(os.path.join(ranks, pattern))) != len(glob.glob(os.path.join(serial, pattern))):
            fail(f"the runs wrote different numbers of {pattern}")
    drop = {"wall_s", "mpi_rank"}
    if rows_without(os.path.join(serial, "checks.csv"), drop) != rows_without(
            os.path.join(ranks, "checks.csv"), drop):
        fail("checks.csv differs (wall_s and mpi_rank left out)")
    for path in sorted(glob.glob(os.path.join(serial, "prepared_*.toml"))):
        name = os.path.basename(path)
        lines = [[l for l in open(p) if not l.startswith("wall_seconds")]
                 for p in (path, os.path.join(ranks, name))]
        if lines[0] != lines[1]:
            fail(f"{name} differs (wall_seconds left out)")
        compared += 1
    if report_without_wall_times(os.path.join(serial, "report.md")) != report_without_wall_times(
            os.path.join(ranks, "report.md")):
        fail("report.md differs (its wall times left out)")
    return compared + 2


def same(args):
    out = os.path.join(args.work, "ranks")
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(args.work, exist_ok=True)
    start = time.monotonic()
    run = subprocess.run(mpirun_command(args, args.ranks, out, []), env=environment(),
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         timeout=args.timeout)
    seconds = time.monotonic() - start
    print(run.stdout[-6000:])
    if run.returncode != 0:
        fail(f"mpirun exited with {run.returncode}")
    n = compare(args.serial, out)
    with open(os.path.join(out, "checks.csv"), newline="") as f:
        ranks = sorted({r["mpi_rank"] for r in csv.DictReader(f)})
    if len(ranks) < 2:
        fail(f"every case ran on rank {ranks}: the cases were not spread")
    if args.plot:
        # The figures of both runs, drawn here from copies of their CSVs (plot.py writes beside).
        figures = {}
        for which, source in (("serial", args.serial), ("ranks", out)):
            copy = os.path.join(args.work, "plot_" + which)
            shutil.rmtree(copy, ignore_errors=True)
            os.makedirs(copy)
            for p in glob.glob(os.path.join(source, "*.csv")) + [os.path.join(source, "report.md")]:
                shutil.copy(p, copy)
            subprocess.run(["/usr/bin/python3", args.plot, copy], check=True)
            figures[which] = sorted(os.path.basename(p) for p in glob.glob(copy + "/*.png"))
        if not figures["serial"] or figures["serial"] != figures["ranks"]:
            fail(f"the figures differ in number: {figures}")
        for name in figures["serial"]:
            if not filecmp.cmp(os.path.join(args.work, "plot_serial", name),
                               os.path.join(args.work, "plot_ranks", name), shallow=False):
                fail(f"figure {name} differs")
        n += len(figures["serial"])
    print(f"mpi_check: {args.ranks} ranks: {n} files equal to the one-process run's, cases on "
          f"ranks {', '.join(ranks)}, {seconds:.1f} s")


def rank_pid(marker, rank):
    """The pid of the process of rank `rank` whose environment holds the marker."""
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/environ", "rb") as f:
                env = f.read().split(b"\0")
        except OSError:
            continue
        if marker.encode() in env and f"OMPI_COMM_WORLD_RANK={rank}".encode() in env:
            return int(entry)
    return None


def open_case(pid, out):
    """The history_*.csv in `out` that process pid has open: the case it is running."""
    try:
        for fd in os.listdir(f"/proc/{pid}/fd"):
            try:
                target = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            name = os.path.basename(target)
            if os.path.dirname(target) == os.path.abspath(out) and name.startswith("history_"):
                return name
    except OSError:
        pass
    return None


def case_label(history):
    """history_-20C_10Hz.csv -> 'test -20 degC 10 Hz' (the run's name of the case)."""
    temperature, frequency = history[len("history_"):-len("Hz.csv")].split("C_")
    return f"test {temperature} degC {frequency} Hz"


def kill(args):
    out = os.path.join(args.work, "recovery" if args.recovery else "killed")
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    marker = f"VISCODEM_MPI_CHECK={os.getpid()}"
    extra = ["-x", marker]
    if args.recovery:
        extra = ["--enable-recovery"] + extra
    # Checkpoints every 300 steps, so that the resumed run takes the killed case up mid-way.
    command = mpirun_command(args, args.ranks, out, extra) + ["--checkpoint-every-steps", "300"]
    if args.recovery:
        command += ["--rank-timeout-seconds", "3"]
    env = environment()
    env["VISCODEM_MPI_CHECK"] = str(os.getpid())
    log = open(os.path.join(args.work, os.path.basename(out) + ".log"), "w+")
    run = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + args.timeout
    victim, case = None, None
    # Rank 1 is killed while it runs a case (it holds the case's history file open) that has
    # written a checkpoint.
    while time.monotonic() < deadline and run.poll() is None and case is None:
        victim = victim or rank_pid(marker, 1)
        if victim:
            case = open_case(victim, out)
            checkpoint = case and os.path.join(out, "checkpoints",
                                               "case_" + case[len("history_"):-4] + ".vds")
            if case and not os.path.exists(checkpoint):
                case = None
        time.sleep(0.01)
    if case is None:
        run.kill()
        fail("rank 1 was not seen running a case before the run ended")
    os.kill(victim, signal.SIGKILL)
    label = case_label(case)
    print(f"mpi_check: killed rank 1 (pid {victim}) in {label}")
    try:
        rc = run.wait(timeout=max(1.0, deadline - time.monotonic()))
    except subprocess.TimeoutExpired:
        run.kill()
        fail("the run hung after rank 1 was killed")
    log.seek(0)
    text = log.read()
    print(text[-6000:])
    # Under --enable-recovery, Open MPI 4.1's mpirun exits with 0 whatever its ranks return (seen
    # with a bare program too): there only the messages and the missing summary tell.
    if rc == 0 and not args.recovery:
        fail("the run exited with 0 after rank 1 was killed")
    if os.path.exists(os.path.join(out, "summary.csv")):
        fail("a summary.csv was written with a case missing")
    if args.recovery:
        expect = f"rank 1, {label}: rank 1 stopped answering"
    else:
        expect = f"  {label} (running on rank 1)"
    if expect not in text:
        fail(f"rank 0 did not name the case rank 1 held ('{expect}' not in the output)")
    print(f"mpi_check: killed rank 1: exit {rc}, rank 0 named {label} as missing")
    # Started again with --resume (on as many ranks), the study completes and writes what an
    # uninterrupted one-process run writes.
    resumed = subprocess.run(
        mpirun_command(args, args.ranks, out, []) + ["--checkpoint-every-steps", "300", "--resume"],
        env=environment(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        timeout=args.timeout)
    if resumed.returncode != 0:
        print(resumed.stdout[-4000:])
        fail(f"the run resumed after the kill exited with {resumed.returncode}")
    if f"{label}: resuming from" not in resumed.stdout:
        print(resumed.stdout[-4000:])
        fail(f"the resumed run did not take {label} up from its checkpoint")
    reference = os.path.join(args.work, "reference")
    shutil.rmtree(reference, ignore_errors=True)
    subprocess.run([args.program, "--config", args.config, "--out", reference], check=True,
                   env=environment(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   timeout=args.timeout)
    n = compare(reference, out)
    print(f"mpi_check: resumed on {args.ranks} ranks: {n} files equal to an uninterrupted "
          f"one-process run's")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("mode", choices=["same", "kill"])
    p.add_argument("--mpirun", required=True)
    p.add_argument("--program", required=True)
    p.add_argument("--config", required=True)
    p.add_argument("--work", required=True)
    p.add_argument("--ranks", type=int, default=2)
    p.add_argument("--oversubscribe", action="store_true")
    p.add_argument("--serial", help="the one-process run's output folder (same)")
    p.add_argument("--plot", help="plot.py, to compare the figures too (same)")
    p.add_argument("--recovery", action="store_true", help="kill under --enable-recovery")
    p.add_argument("--timeout", type=float, default=900)
    args = p.parse_args()
    if args.mode == "same":
        if not args.serial:
            p.error("same needs --serial")
        same(args)
    else:
        kill(args)


if __name__ == "__main__":
    main()
