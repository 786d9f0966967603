"""Physics of cookbook_pour's output (run by ctest: cookbook_pour_physics).

    /usr/bin/python3 examples/cookbook_pour/check.py DIR

DIR holds what `cookbook_pour --out DIR [--time-step-fraction F]` wrote (run by ctest with
a fixed dt and with F = 0.3: cookbook_pour_auto_physics). Fails (exit status 1) naming the first check
that does not hold.
"""
import csv
import os
import sys


def rows(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def main():
    out = sys.argv[1]
    s = rows(os.path.join(out, "summary.csv"))[0]
    history = rows(os.path.join(out, "history.csv"))
    checks = [
        # At rest: what is left moving is a vanishing part of what the fall released.
        ("kinetic energy / potential-energy drop < 1e-6",
         s["kinetic_energy_J"] / s["potential_energy_drop_J"] < 1e-6),
        # Frictionless walls take no vertical load, so at rest the floor carries the whole
        # weight; averaged over 0.1 s the residual vibration leaves the pile's change of
        # momentum over that time, far below 1e-3 of the weight.
        ("mean floor force = weight within 1e-3",
         abs(s["mean_floor_force_N"] / s["weight_N"] - 1.0) < 1e-3),
        # Random close packing of polydisperse frictionless discs is 0.84 (Meer, Galoustian,
        # de Falco Manuel & Weeks 2024, arXiv:2404.02316; O'Hern et al., Phys. Rev. E 68,
        # 011306, 2003); friction (mu = 0.5 here) lets a poured pile lock in looser, towards
        # random loose packing (Silbert 2010, arXiv:1108.0012, for spheres).
        ("packing fraction in [0.78, 0.85] (2D random packing of discs)",
         0.78 <= s["packing_fraction"] <= 0.85),
        # The window must lie inside the pile: at least two of the largest diameters below
        # the top, or the free surface would thin the measurement.
        ("window top <= pile top - 5.2 mm", s["window_top_m"] <= s["pile_top_m"] - 5.2e-3),
        ("history starts loose (< 0.5) and ends at the summary's packing fraction",
         history[0]["packing_fraction"] < 0.5
         and history[-1]["packing_fraction"] == s["packing_fraction"]),
        ("history time is increasing",
         all(b["time_s"] > a["time_s"] for a, b in zip(history, history[1:]))),
    ]
    fraction = s["time_step_fraction"]
    ratios = [r["dt_over_dt_crit"] for r in history]
    steps = [r["time_step_s"] for r in history]
    if fraction > 0.0:
        # Automatic: dt follows dt_crit as the pile packs (at least 2x smaller at rest than in
        # the free fall), and every row shows dt / dt_crit at the fraction (12 printed digits).
        checks += [
            (f"dt / dt_crit = {fraction} in every row (1e-9)",
             all(abs(x / fraction - 1.0) < 1e-9 for x in ratios)),
            ("dt at rest <= half the first dt", steps[-1] <= 0.5 * steps[0]),
        ]
    else:
        # Fixed: dt stays, and dt / dt_crit drifts up as the discs gather neighbours, below 1
        # (the engine refuses a supercritical step at every rebuild).
        checks += [
            ("dt fixed at 1e-5 s", all(x == 1e-5 for x in steps)),
            ("dt / dt_crit rises by more than 2x and stays below 1",
             ratios[-1] > 2.0 * ratios[0] and max(ratios) < 1.0),
        ]
    failed = [name for name, ok in checks if not ok]
    for name, ok in checks:
        print(("ok    " if ok else "FAIL  ") + name)
    print(f"packing fraction {s['packing_fraction']:.4f}, KE/drop "
          f"{s['kinetic_energy_J'] / s['potential_energy_drop_J']:.2e}, floor/weight "
          f"{s['mean_floor_force_N'] / s['weight_N']:.6f}, {int(s['steps'])} steps, "
          f"dt/dt_crit {min(ratios):.4g} to {max(ratios):.4g}")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
