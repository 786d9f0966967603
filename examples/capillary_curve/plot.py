"""Force-gap curves of every capillary formula, each computed by the capillary_curve example.

    /usr/bin/python3 examples/capillary_curve/plot.py --exe build/examples/capillary_curve \
        --config examples/capillary_curve/capillary_curve.toml \
        --out docs/figures/capillary_force_gap.png

Runs the example once per formula (the config's other keys kept, rupture = Lian) and once with
Willett's rupture distance, then plots force against gap.
"""
import argparse
import csv
import pathlib
import re
import subprocess
import tempfile
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

FORMULAS = ["willett", "willett_numeric", "rabinovich", "lambert", "weigert", "soulie"]


def run(exe, base_text, formula, rupture, work):
    text = re.sub(r"(?m)^\s*(formula|rupture)\s*=.*$", "", base_text)
    text += f'\nformula = "{formula}"\nrupture = "{rupture}"\n'
    out = work / f"{formula}_{rupture}"
    cfg = work / f"{formula}_{rupture}.toml"
    cfg.write_text(text)
    subprocess.run([exe, "--config", str(cfg), "--out", str(out)], check=True)
    with open(out / "capillary.csv") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    gap = [float(r[0]) for r in rows[1:]]
    force = [float(r[1]) for r in rows[1:]]
    summary = tomllib.loads((out / "summary.toml").read_text())
    return gap, force, summary


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--config", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    base = pathlib.Path(a.config).read_text()
    cfg = tomllib.loads(base)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    with tempfile.TemporaryDirectory() as tmp:
        work = pathlib.Path(tmp)
        for name in FORMULAS:
            gap, force, s = run(a.exe, base, name, "lian", work)
            ax.plot([g * 1e6 for g in gap], [f * 1e6 for f in force], label=name)
            print(f"{name}: F(0) = {s['contact_force_N']:.4e} N, "
                  f"rupture {s['rupture_gap_m']:.5e} m (law {s['rupture_gap_law_m']:.5e} m)")
        lian = s["rupture_gap_law_m"]
        _, _, sw = run(a.exe, base, "willett", "willett", work)
    ax.axvline(lian * 1e6, color="0.4", ls="--", lw=0.8, label="rupture, Lian")
    ax.axvline(sw["rupture_gap_law_m"] * 1e6, color="0.4", ls=":", lw=0.8,
               label="rupture, Willett")
    ax.set_xlabel("surface gap s [µm]")
    ax.set_ylabel("bridge force, attraction positive [µN]")
    ax.set_title(f"R1 = {cfg['radius1_m'] * 1e3:g} mm, R2 = {cfg['radius2_m'] * 1e3:g} mm, "
                 f"V = {cfg['volume_m3']:g} m³, γ = {cfg['surface_tension_N_per_m']:g} N/m, "
                 f"θ = {cfg['contact_angle_deg']:g}°", fontsize=9)
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=8)
    fig.tight_layout()
    pathlib.Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.out, dpi=150)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
