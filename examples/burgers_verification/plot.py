"""Figures of the Burgers verification: numerical (engine) against closed form.

usage: /usr/bin/python3 plot.py DIR [FIGDIR]   (reads DIR/*.csv, writes FIGDIR/burgers_*.png,
FIGDIR defaults to DIR)
"""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    return rows[0], rows[1:]


def columns(path):
    head, rows = read(path)
    return {h: [float(r[i]) for r in rows] for i, h in enumerate(head)}


def main():
    src = Path(sys.argv[1])
    dst = Path(sys.argv[2]) if len(sys.argv) > 2 else src
    dst.mkdir(parents=True, exist_ok=True)

    r = columns(src / "relaxation.csv")
    fig, ax = plt.subplots(figsize=(6, 4))
    for d, c in (("normal", "C0"), ("shear", "C1")):
        ax.plot(r["time_s"], r[f"{d}_force_N"], c, lw=2, label=f"{d}, engine")
        ax.plot(r["time_s"], r[f"analytic_{d}_force_N"], "k--", lw=1,
                label="closed form" if d == "normal" else None)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("contact force [N]")
    ax.set_yscale("log")
    ax.set_title("Relaxation after a step of overlap / shear")
    ax.legend()
    fig.tight_layout()
    fig.savefig(dst / "burgers_relaxation.png", dpi=120)

    c = columns(src / "creep.csv")
    fig, ax = plt.subplots(figsize=(6, 4))
    for d, col in (("normal", "C0"), ("shear", "C1")):
        ax.plot(c["time_s"], [1e6 * v for v in c[f"{d}_displacement_m"]], col, lw=2,
                label=f"{d}, engine")
        ax.plot(c["time_s"], [1e6 * v for v in c[f"analytic_{d}_displacement_m"]], "k--", lw=1,
                label="closed form" if d == "normal" else None)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("displacement [µm]")
    ax.set_title("Creep under a held force, then recovery")
    ax.legend()
    fig.tight_layout()
    fig.savefig(dst / "burgers_creep.png", dpi=120)

    head, rows = read(src / "frequency.csv")
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 4))
    for d, col, m in (("normal", "C0", "o"), ("shear", "C1", "s")):
        sel = [x for x in rows if x[1] == d]
        f = [float(x[0]) for x in sel]
        a1.plot(f, [float(x[2]) for x in sel], col + m, label=f"{d}, engine")
        a1.plot(f, [float(x[3]) for x in sel], "k--", lw=1)
        a2.plot(f, [float(x[4]) for x in sel], col + m, label=f"{d}, engine")
        a2.plot(f, [float(x[5]) for x in sel], "k--", lw=1)
    a1.set_xlabel("frequency [Hz]")
    a1.set_ylabel("|K*| [N/m]")
    a2.set_xlabel("frequency [Hz]")
    a2.set_ylabel("phase angle [deg]")
    a1.legend(title="dashed: closed form")
    fig.suptitle("Steady sinusoidal displacement")
    fig.tight_layout()
    fig.savefig(dst / "burgers_frequency.png", dpi=120)


if __name__ == "__main__":
    main()
