"""An example whose run blows up stops with a diagnostic and keeps what it wrote.

    /usr/bin/python3 tests/run_guard_example_check.py PROGRAM CONFIG WORK CSV...

Runs PROGRAM --config CONFIG --out WORK (WORK emptied first) and fails (exit status 1) naming the
first check that does not hold: the exit status is 2 (a run stopped by a check), stderr holds the
run guard's sentence ("run stopped at step S (t = T s): SUBJECT: QUANTITY = VALUE; ..."), and
each CSV named (relative to WORK) exists, has one header line and at least one data row, and
every cell of every row is a number, the rows up to the step the run stopped at.
"""
import csv
import math
import os
import re
import shutil
import subprocess
import sys

SENTENCE = re.compile(r"run stopped at step (\d+) \(t = [^)]+ s\): [^:]+: [^=]+ = \S+")


def main():
    program, config, work = sys.argv[1:4]
    files = sys.argv[4:]
    shutil.rmtree(work, ignore_errors=True)
    run = subprocess.run([program, "--config", config, "--out", work], capture_output=True,
                         text=True, timeout=280)
    print(run.stderr.strip())
    failures = []
    if run.returncode != 2:
        failures.append(f"exit status {run.returncode}, expected 2 (a run stopped by a check)")
    m = SENTENCE.search(run.stderr)
    if not m:
        failures.append("stderr holds no 'run stopped at step S (t = T s): ...' sentence")
    for name in files:
        path = os.path.join(work, name)
        if not os.path.exists(path):
            failures.append(f"{name} is missing")
            continue
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        if len(rows) < 2:
            failures.append(f"{name} has {len(rows)} lines, expected a header and data rows")
            continue
        header = rows[0]
        for k, row in enumerate(rows[1:], start=2):
            if len(row) != len(header):
                failures.append(f"{name}: line {k} has {len(row)} fields, the header {len(header)}")
                break
            try:
                [float(c) for c in row]
            except ValueError:
                failures.append(f"{name}: line {k} holds a cell that is not a number: {row}")
                break
        if m and "step" in header:
            steps = [float(r[header.index("step")]) for r in rows[1:]]
            if max(steps) >= int(m.group(1)) or any(math.isnan(s) for s in steps):
                failures.append(f"{name}: rows past the step the run stopped at ({m.group(1)})")
        print(f"{name}: {len(rows) - 1} rows")
    for f in failures:
        print("FAIL  " + f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
