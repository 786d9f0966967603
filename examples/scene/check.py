"""Physics of the shipped scenes (run by ctest: scene_<name>_physics).

    /usr/bin/python3 examples/scene/check.py SCENE.toml DIR

DIR holds what `scene --config SCENE.toml --out DIR` wrote. The checks are chosen by the scene's
file name; every number they compare with comes from the TOML file itself or from the discs
as written (masses from radius and density here, not from the program). Fails (exit status 1)
naming each check that does not hold.
"""
import csv
import math
import os
import sys
import tomllib

import numpy


def table(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    out = {}
    for k in rows[0]:
        try:
            out[k] = numpy.array([float(r[k]) for r in rows])
        except ValueError:
            out[k] = [r[k] for r in rows]
    return out


def weight_per_width(scene, discs):
    """Weight of the discs [N] over the box width and thickness: the floor's share at rest."""
    density = {g["phase"]: g["density_kg_per_m3"] for g in scene["discs"]}
    t = scene.get("thickness_m", 1.0)
    m = sum(density[p] * math.pi * r * r * t for p, r in zip(discs["phase"], discs["radius_m"]))
    return m * -scene["gravity_m_per_s2"][1] / (scene["box"]["width_m"] * t)


def pour_servo(scene, out):
    s = table(os.path.join(out, "summary.csv"))
    pour, servo = scene["stages"]
    w = weight_per_width(scene, table(os.path.join(out, "discs_initial.csv")))
    final = table(os.path.join(out, "discs_final.csv"))
    largest = max(scene["discs"][0]["sieve_opening_mm"]) * 1e-3
    pile_top = max(final["y_m"] + final["radius_m"])
    window_top = scene["output"]["packing_window"][3] * scene["box"]["height_m"]
    target, tol = servo["stress_Pa"], servo.get("tolerance", 0.005)
    rows = table(os.path.join(out, "2_servo.csv"))
    return [
        ("the pour settled (kinetic energy below its ratio of the energy released)",
         s["reached"][0] == 1),
        # Frictionless walls take no vertical load: at rest the floor alone carries the weight;
        # what moves still (kinetic energy 1e-7 of the fall's) changes momentum by far less.
        ("after the pour the floor stress = weight / width within 1 %",
         abs(s["sigma_bottom_Pa"][0] / w - 1.0) < 0.01),
        ("after the pour the top wall carries nothing", s["sigma_top_Pa"][0] == 0.0),
        # Random packings of polydisperse discs: from loose packings of frictional discs
        # (about 0.75-0.8, here mu = 0.5) to random close packing of frictionless ones, 0.84
        # (O'Hern et al., Phys. Rev. E 68, 011306, 2003).
        ("packing fraction after the pour in [0.74, 0.85]",
         0.74 <= s["packing_fraction"][0] <= 0.85),
        ("the packing window lies inside the pile, two largest diameters below its top",
         window_top <= pile_top - 2 * largest),
        ("the servo reached its stress", s["reached"][1] == 1),
        (f"top wall within {tol:g} of {target:g} Pa at the end",
         abs(s["sigma_top_Pa"][1] / target - 1.0) <= tol),
        # Vertical balance of the pile at rest between frictionless side walls.
        ("after the servo floor - top = weight / width within 1 %",
         abs((s["sigma_bottom_Pa"][1] - s["sigma_top_Pa"][1]) / w - 1.0) < 0.01),
        ("the servo compacted the pile", s["packing_fraction"][1] > s["packing_fraction"][0]),
        ("the servo rows carry the target", numpy.all(rows["target_stress_Pa"] == target)),
    ], f"floor/weight after pour {s['sigma_bottom_Pa'][0] / w:.5f}, (floor - top)/weight " \
       f"after servo {(s['sigma_bottom_Pa'][1] - s['sigma_top_Pa'][1]) / w:.5f}, packing " \
       f"{s['packing_fraction'][0]:.4f} -> {s['packing_fraction'][1]:.4f}"


def pour_servo_auto(scene, out):
    """pour_servo's physics with dt kept at time_step_fraction x dt_crit: every row of both
    stages shows that ratio (12 printed digits), and dt followed dt_crit down as the pile
    packed (at least 2 x smaller at rest than in the free fall)."""
    checks, figures = pour_servo(scene, out)
    f = scene["time_step_fraction"]
    pour = table(os.path.join(out, "1_pour.csv"))
    servo = table(os.path.join(out, "2_servo.csv"))
    ratio = numpy.concatenate([pour["dt_over_dt_crit"], servo["dt_over_dt_crit"]])
    dt = pour["time_step_s"]
    checks += [
        (f"dt / dt_crit = {f:g} in every row (1e-9)", numpy.all(abs(ratio / f - 1.0) < 1e-9)),
        ("dt at the end of the pour <= half its first dt", dt[-1] <= 0.5 * dt[0]),
    ]
    return checks, figures + f", dt {dt.min():.4g} to {dt.max():.4g} s in the pour"


def burgers_haversine(scene, out):
    s = table(os.path.join(out, "summary.csv"))
    servo, load = scene["stages"]
    tol = servo.get("tolerance", 0.005)
    walls = [s[f"sigma_{w}_Pa"][0] for w in ("bottom", "right", "top", "left")]
    rows = table(os.path.join(out, "2_haversine.csv"))
    t, sigma, strain = rows["time_s"], rows["sigma_top_Pa"], rows["strain_vertical"]
    t0, f = t[0], load["frequency_Hz"]
    seat, amp = load["seating_stress_Pa"], load["amplitude_Pa"]
    applied = seat + 0.5 * amp * (1.0 - numpy.cos(2 * math.pi * f * (t - t0)))
    last = t >= t[-1] - 1.0 / f - 1e-12
    # Least squares over the last cycle: mean, cos, sin at f, and a drift (the strain creeps).
    w = 2 * math.pi * f
    basis = numpy.column_stack([numpy.ones(last.sum()), numpy.cos(w * (t[last] - t0)),
                                numpy.sin(w * (t[last] - t0)), t[last] - t0])
    cs = numpy.linalg.lstsq(basis, sigma[last], rcond=None)[0]
    ce = numpy.linalg.lstsq(basis, strain[last], rcond=None)[0]
    amp_fit = 2 * math.hypot(cs[1], cs[2])  # peak to peak of the sinusoid
    mean_fit = cs[0] + cs[3] * 0.5 * (t[last][0] + t[last][-1] - 2 * t0)
    lag = math.degrees(math.atan2(ce[2], ce[1]) - math.atan2(cs[2], cs[1])) % 360.0
    return [
        ("the consolidation reached its stress", s["reached"][0] == 1),
        (f"every wall within {tol:g} of {servo['stress_Pa']:g} Pa after it",
         all(abs(x / servo["stress_Pa"] - 1.0) <= tol for x in walls)),
        ("the target column is the haversine of the config",
         numpy.allclose(rows["target_stress_Pa"], applied, rtol=1e-9, atol=1e-9 * seat)),
        # The platen is light against the sample: the contacts take the applied load.
        (f"top stress amplitude over the last cycle = {amp:g} Pa within 2 %",
         abs(amp_fit / amp - 1.0) < 0.02),
        (f"its mean = {seat + amp / 2:g} Pa within 2 %",
         abs(mean_fit / (seat + amp / 2) - 1.0) < 0.02),
        ("the top platen moves up and down with the load",
         numpy.ptp(strain[last]) > 0.0 and ce[1] ** 2 + ce[2] ** 2 > 0.0),
        # Burgers contacts: the strain lags the stress, by less than a quarter period.
        ("the strain lags the stress by 0-90 degrees", 0.0 < lag < 90.0),
    ], f"amplitude {amp_fit:.2f} Pa (config {amp:g}), mean {mean_fit:.2f} Pa, lag {lag:.2f} deg"


def periodic_pairs(scene, out):
    start = table(os.path.join(out, "discs_initial.csv"))
    end = table(os.path.join(out, "discs_final.csv"))
    rows = table(os.path.join(out, "1_hold.csv"))
    quartz, water = scene["discs"]
    dry, wet = scene["contacts"]["quartz_quartz"], scene["contacts"]["water_water"]
    # Two equal discs: effective mass m / 2, a damped oscillator while they overlap.
    r = quartz["radius_m"][0]
    m = quartz["density_kg_per_m3"] * math.pi * r * r * scene.get("thickness_m", 1.0)
    beta, k = dry["normal_damping_ratio"], dry["normal_stiffness_N_per_m"]
    wd = math.sqrt(k / (m / 2)) * math.sqrt(1 - beta * beta)
    restitution = math.exp(-beta * math.pi / math.sqrt(1 - beta * beta))
    v0 = start["velocity_x_m_per_s"][1] - start["velocity_x_m_per_s"][0]
    v1 = end["velocity_x_m_per_s"][1] - end["velocity_x_m_per_s"][0]
    measured = -v1 / v0
    dt_row = rows["time_s"][1] - rows["time_s"][0]
    touching = (rows["contacts"] == 2).sum() * dt_row  # the wet pair is one contact throughout
    # Willett at zero gap: F = 2 pi R gamma cos(theta), R = 2 r1 r2 / (r1 + r2); balanced by
    # the spring at overlap F / k.
    rw = water["radius_m"][0]
    f0 = 2 * math.pi * rw * wet["surface_tension_N_per_m"] * math.cos(
        math.radians(wet.get("contact_angle_deg", 0.0)))
    gap = end["x_m"][3] - end["x_m"][2]
    overlap = 2 * rw - gap
    return [
        ("the dry pair met across the seam and separated", v1 < 0.0 < v0),
        (f"restitution = exp(-beta pi / sqrt(1 - beta^2)) = {restitution:.5f} within 0.5 %",
         abs(measured / restitution - 1.0) < 0.005),
        (f"contact duration = pi / omega_d = {math.pi / wd:.4e} s within 2 rows",
         abs(touching - math.pi / wd) <= 2 * dt_row),
        ("total momentum stays 0", abs(sum(
            mm * v for mm, v in zip(end["mass_kg"], end["velocity_x_m_per_s"]))) < 1e-15),
        (f"the wet pair's overlap = F(0) / k = {f0 / wet['normal_stiffness_N_per_m']:.5e} m "
         "within 0.1 %", abs(overlap / (f0 / wet["normal_stiffness_N_per_m"]) - 1.0) < 0.001),
    ], f"restitution {measured:.6f} (closed form {restitution:.6f}), contact {touching:.4e} s " \
       f"(closed form {math.pi / wd:.4e} s), wet overlap {overlap:.6e} m"


def vtk_series(out):
    """The last snapshot of vtk/scene.pvd, read with VTK's own XML reader, holds the discs of
    discs_final.csv; one snapshot at the start and one per stage end at least."""
    try:
        import vtk
        from vtk.util.numpy_support import vtk_to_numpy
    except ImportError:
        print("note  no python3-vtk9: the VTK files were not read back")
        return []
    import xml.etree.ElementTree as ET
    folder = os.path.join(out, "vtk")
    files = [d.get("file") for d in ET.parse(os.path.join(folder, "scene.pvd")).iter("DataSet")]
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(os.path.join(folder, files[-1]))
    reader.Update()
    points = vtk_to_numpy(reader.GetOutput().GetPoints().GetData())
    radius = vtk_to_numpy(reader.GetOutput().GetPointData().GetArray("radius"))
    body = vtk_to_numpy(reader.GetOutput().GetPointData().GetArray("body")).astype(int)
    order = numpy.argsort(body)  # the pebbles of lone discs, in body order
    points, radius = points[order], radius[order]
    end = table(os.path.join(out, "discs_final.csv"))
    summary = table(os.path.join(out, "summary.csv"))
    return [
        ("VTK: a snapshot at the start and at each stage's end",
         len(files) >= 1 + len(summary["stage"])),
        ("VTK: the last snapshot holds the final discs (positions, radii)",
         len(points) == len(end["x_m"])
         and numpy.array_equal(body[order], numpy.arange(len(points)))
         # the CSV has 12 significant digits
         and numpy.allclose(points[:, 0], end["x_m"], rtol=1e-11, atol=0)
         and numpy.allclose(points[:, 1], end["y_m"], rtol=1e-11, atol=0)
         and numpy.allclose(radius, end["radius_m"], rtol=1e-11, atol=0)),
    ]


def main():
    path, out = sys.argv[1], sys.argv[2]
    with open(path, "rb") as f:
        scene = tomllib.load(f)
    name = os.path.splitext(os.path.basename(path))[0]
    checks, figures = {"pour_servo": pour_servo, "pour_servo_auto": pour_servo_auto,
                       "burgers_haversine": burgers_haversine,
                       "periodic_pairs": periodic_pairs}[name](scene, out)
    checks += vtk_series(out)
    for what, ok in checks:
        print(("ok    " if ok else "FAIL  ") + what)
    print(figures)
    sys.exit(0 if all(ok for _, ok in checks) else 1)


if __name__ == "__main__":
    main()
