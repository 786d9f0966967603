#!/usr/bin/python3
"""The sweep over samples (tests/sweep_cyclic.toml, tests/oil_sand_cyclic.cmake): every output
table leads with a sample column holding the [[samples]] names in the config's order, each case
has its history and each sample its prepared files under names tagged with the sample, report.md's
tables lead with the sample, plot.py draws the spread and each sample's figures, and the rows of
the first sample equal, byte for byte, a run of that sample alone (its [[samples]] entry written
into [sample])."""
import argparse
import csv
import os
import re
import shutil
import subprocess
import sys


def fail(message):
    print("sweep_check: FAIL: " + message)
    sys.exit(1)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--program", required=True)
    p.add_argument("--config", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--plot", required=True)
    p.add_argument("--work", required=True)
    args = p.parse_args()
    text = open(args.config).read()
    entries = re.findall(r'^\[\[samples\]\]\nname = "([^"]+)"\n((?:(?!\[\[).*\n)*)', text, re.M)
    names = [n for n, _ in entries]
    if len(names) < 2:
        fail(f"the config lists {names}: a sweep needs two samples")
    with open(os.path.join(args.out, "summary.csv"), newline="") as f:
        summary = list(csv.reader(f))
    temps = sorted({r[1] for r in summary[1:]})
    freqs = sorted({r[2] for r in summary[1:]})
    for name in ("summary.csv", "checks.csv", "cycles.csv", "moduli_by_contact.csv"):
        with open(os.path.join(args.out, name), newline="") as f:
            rows = list(csv.reader(f))
        if rows[0][0] != "sample":
            fail(f"{name} does not lead with a sample column: {rows[0][:3]}")
        seen = list(dict.fromkeys(r[0] for r in rows[1:]))
        if seen != names:
            fail(f"{name} holds samples {seen}, the config {names}")
    if len(summary) - 1 != len(names) * len(temps) * len(freqs):
        fail(f"summary.csv has {len(summary) - 1} rows for {len(names)} samples x "
             f"{len(temps)} temperatures x {len(freqs)} frequencies")
    for s in names:
        for t in temps:
            for f in ("sample_{}_{}C.vds", "prepared_{}_{}C.toml", "consolidation_{}_{}C.csv"):
                if not os.path.exists(os.path.join(args.out, f.format(s, t))):
                    fail(f"{f.format(s, t)} is missing")
            for fr in freqs:
                if not os.path.exists(os.path.join(args.out, f"history_{s}_{t}C_{fr}Hz.csv")):
                    fail(f"history_{s}_{t}C_{fr}Hz.csv is missing")
    report = open(os.path.join(args.out, "report.md")).read()
    if report.count("| sample | T [degC] |") != 5:
        fail("report.md's five tables of samples and cases do not lead with the sample")
    for s in names:
        if f"\n| {s} | " not in report:
            fail(f"report.md has no row of sample {s}")
    if f"| sample | {names[0]}: " not in report:
        fail("report.md's parameter table does not list the samples by name")
    # plot.py: the spread across samples, and each sample's own figures.
    os.makedirs(args.work, exist_ok=True)
    figures = os.path.join(args.work, "figures")
    shutil.rmtree(figures, ignore_errors=True)
    shutil.copytree(args.out, figures)
    subprocess.run(["/usr/bin/python3", args.plot, figures], check=True)
    expected = ["modulus_phase.png"] + [f"{k}_{s}.png" for s in names for k in
                                        ("strain_response", "hysteresis", "hysteresis_detrended")]
    for png in expected:
        if not os.path.getsize(os.path.join(figures, png)):
            fail(f"plot.py drew no {png}")
    # The first sample alone: its entry's keys written into [sample.*] tables.
    name, body = entries[0]
    alone = text[:re.search(r"^\[\[samples\]\]", text, re.M).start()]
    # Written beside the outputs: its paths made absolute.
    folder = os.path.dirname(os.path.abspath(args.config))
    alone = re.sub(r'"(\.\.?/)', lambda m: '"' + folder + "/" + m.group(1), alone)
    for table, keys in re.findall(r"^(\w+) = \{ (.*) \}$", body, re.M):
        header = f"[sample.{table}]\n"
        addition = "".join(k.strip() + "\n" for k in keys.split(","))
        alone = alone.replace(header, header + addition) if header in alone else \
            alone + header + addition
    config = os.path.join(args.work, f"{name}_alone.toml")
    with open(config, "w") as f:
        f.write(alone)
    single = os.path.join(args.work, "alone")
    subprocess.run([args.program, "--config", config, "--out", single], check=True,
                   stdout=subprocess.DEVNULL)
    for name_ in ("summary.csv", "cycles.csv", "moduli_by_contact.csv"):
        with open(os.path.join(args.out, name_), newline="") as f:
            swept = [",".join(r[1:]) for r in csv.reader(f) if r[0] == name]
        with open(os.path.join(single, name_), newline="") as f:
            one = [",".join(r) for r in list(csv.reader(f))[1:]]
        if swept != one:
            fail(f"{name_}: sample {name}'s rows differ from the run of {name} alone")
    print(f"sweep_check: samples {', '.join(names)}: tables, files, report and figures per sample; "
          f"{name}'s rows equal its run alone")


if __name__ == "__main__":
    main()
