#!/usr/bin/python3
"""Figures of the oil-sand cyclic study: plot.py OUT_DIR [MEASURED_CSV].
MEASURED_CSV defaults to OUT_DIR/measured.csv, the config's measured_csv copied there by the run.

strain_response.png  strain (and applied stress) vs time, per temperature and frequency
modulus_phase.png    |E*| and phase angle vs frequency, both temperatures (measured overlaid)
hysteresis.png       stress-strain loops per frequency
hysteresis_detrended.png  every cycle's loop with its creep chord removed, per temperature and
                     frequency (the conditioning cycles dotted)
temperature.png      |E*| and phase angle vs temperature per frequency (three or more temperatures)
A sweep over samples (summary.csv with a sample column, the config's [[samples]]) draws the
first four per sample (strain_response_<sample>.png, ...), and modulus_phase.png and
temperature.png as the mean over the samples with bars from the lowest to the highest sample
(each sample a thin line): the spread across samples.
Cases that fail one of report.md's checks (checks.csv, failed_checks) are drawn with open markers:
their |E*| and phase are not measurements of the material.
All inputs of the study are SYNTHETIC (data/README.md); the figures say so.
"""
import csv
import glob
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

NOTE = "ViscoDEM, SYNTHETIC inputs (data/README.md)"


def read(path):
    """A CSV's rows, numbers as floats; the sample column (a sweep's) stays text."""
    with open(path) as f:
        rows = [r for r in f if not r.startswith("#")]
    reader = csv.DictReader(rows)
    return [{k: v if k == "sample" else float(v) for k, v in r.items()} for r in reader]


def case_key(r):
    return (r.get("sample", ""), r["temperature_C"], r["frequency_Hz"])


def histories(out):
    """Each case's history by (sample, T, f); the sample is "" outside a sweep."""
    cases = {}
    for path in glob.glob(os.path.join(out, "history_*C_*Hz.csv")):
        m = re.search(r"history_(?:(.+)_)?(-?[\d.]+)C_([\d.]+)Hz\.csv$", os.path.basename(path))
        if m:
            cases[(m.group(1) or "", float(m.group(2)), float(m.group(3)))] = read(path)
    return cases


def failed_cases(out):
    path = os.path.join(out, "checks.csv")
    if not os.path.exists(path):
        return set()
    return {case_key(r) for r in read(path) if r.get("failed_checks", 0) > 0}


def plot_cases(ax, rows, x, y, style, label, failed, **kw):
    """A line through every case; open markers on the cases that fail a check."""
    line = ax.plot([x(r) for r in rows], [y(r) for r in rows], style, label=label, **kw)[0]
    bad = [r for r in rows if case_key(r) in failed]
    if bad:
        ax.plot([x(r) for r in bad], [y(r) for r in bad], line.get_marker(), ls="none",
                color=line.get_color(), markerfacecolor="white", zorder=3)
    return line


def mark_failed_legend(axes, failed):
    if failed:
        for ax in axes:
            ax.plot([], [], "o", color="0.4", markerfacecolor="white",
                    label="open: fails a check (report.md)")


def finish_modulus_phase(fig, a1, a2, xlabel, title, path):
    a1.set_yscale("log")
    a1.set_ylabel("|E*| [Pa]")
    a2.set_ylabel("phase angle [deg]")
    for ax in (a1, a2):
        ax.set_xlabel(xlabel)
        ax.legend(fontsize=7)
    fig.suptitle(title + "\n" + NOTE, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def skipped_cycles(out):
    """The conditioning cycles left out of the means, as report.md states them (0 if absent)."""
    path = os.path.join(out, "report.md")
    if os.path.exists(path):
        with open(path) as f:
            m = re.search(r"\| cycles \(skipped\), samples per cycle \| \d+ \((\d+)\)", f.read())
        if m:
            return int(m.group(1))
    return 0


def detrended_cycles(h, f):
    """Each whole cycle of a history as (strain, stress), the chord from its first to its last
    strain removed: the creep of the cycle, so that the loop closes. It is the detrending of the
    library's peak method (measure/dynamic.hpp)."""
    time = [r["time_s"] for r in h]
    loops = []
    for k in range(round(time[-1] * f)):
        rows = [r for r, t in zip(h, time) if k / f - 1e-9 <= t <= (k + 1) / f + 1e-9]
        if len(rows) < 3:
            continue
        t0, t1 = rows[0]["time_s"], rows[-1]["time_s"]
        e0, e1 = rows[0]["strain"], rows[-1]["strain"]
        slope = (e1 - e0) / (t1 - t0)
        loops.append(([1e6 * (r["strain"] - e0 - slope * (r["time_s"] - t0)) for r in rows],
                      [1e-3 * r["stress_Pa"] for r in rows]))
    return loops


def plot_detrended_loops(out, summary, cases, temps, freqs, sample="", suffix=""):
    skip = skipped_cycles(out)
    fig, axes = plt.subplots(len(temps), len(freqs), figsize=(3.2 * len(freqs), 3.0 * len(temps)),
                             squeeze=False)
    for row, t in zip(axes, temps):
        for ax, f in zip(row, freqs):
            h = cases.get((sample, t, f))
            s = [r for r in summary if r["temperature_C"] == t and r["frequency_Hz"] == f]
            if not h or not s:
                ax.set_visible(False)
                continue
            for k, (strain, stress) in enumerate(detrended_cycles(h, f)):
                if k < skip:
                    ax.plot(strain, stress, lw=0.6, ls=":", color="0.6",
                            label="conditioning" if k == 0 else None)
                else:
                    ax.plot(strain, stress, lw=0.8, label=f"cycle {k + 1}")
            e = s[0]["dynamic_modulus_lsq_Pa"] / 1e6
            modulus = f"{e:.0f}" if e >= 100 else f"{e:.3g}"
            ax.set_title(f"{t:g} degC, {f:g} Hz: |E*| {modulus} MPa, "
                         f"phi {s[0]['phase_angle_lsq_deg']:.2g} deg (lsq)", fontsize=7)
            ax.set_xlabel("strain - creep chord [microstrain]", fontsize=8)
            ax.set_ylabel("stress [kPa]", fontsize=8)
            ax.legend(fontsize=6)
    of = f"sample {sample}: " if sample else ""
    fig.suptitle(of + "Hysteresis loops, each cycle's creep removed\n" + NOTE, fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"hysteresis_detrended{suffix}.png"), dpi=120)


def plot_case_figures(out, summary, cases, temps, freqs, sample="", suffix=""):
    """strain_response, hysteresis and hysteresis_detrended of one sample's cases."""
    of = f"sample {sample}: " if sample else ""
    fig, axes = plt.subplots(len(temps), 1, figsize=(8, 3.2 * len(temps)), squeeze=False)
    for ax, t in zip(axes[:, 0], temps):
        twin = ax.twinx()
        for f in freqs:
            h = cases.get((sample, t, f))
            if not h:
                continue
            time = [r["time_s"] for r in h]
            ax.plot(time, [1e6 * r["strain"] for r in h], label=f"{f:g} Hz")
            twin.plot(time, [1e-3 * r["stress_Pa"] for r in h], color="0.7", lw=0.6)
        ax.set_xlabel("time since loading [s]")
        ax.set_ylabel("strain [microstrain]")
        twin.set_ylabel("applied stress [kPa] (grey)")
        ax.set_title(f"{t:g} degC")
        ax.legend(fontsize=8)
    fig.suptitle(of + "Strain response to haversine stress (compression positive)\n" + NOTE,
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"strain_response{suffix}.png"), dpi=120)

    fig, axes = plt.subplots(1, len(freqs), figsize=(3.2 * len(freqs), 3.4), squeeze=False)
    for ax, f in zip(axes[0], freqs):
        for t in temps:
            h = cases.get((sample, t, f))
            if not h:
                continue
            ax.plot([1e6 * r["strain"] for r in h], [1e-3 * r["stress_Pa"] for r in h], lw=0.8,
                    label=f"{t:g} degC")
        ax.set_title(f"{f:g} Hz")
        ax.set_xlabel("strain [microstrain]")
        ax.set_ylabel("stress [kPa]")
        ax.legend(fontsize=7)
    fig.suptitle(of + "Hysteresis loops\n" + NOTE, fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"hysteresis{suffix}.png"), dpi=120)

    plot_detrended_loops(out, summary, cases, temps, freqs, sample, suffix)


def plot_measured(a1, a2, measured):
    """The measured |E*| and phase (the config's measured_csv), if given."""
    if measured and os.path.exists(measured):
        m = read(measured)
        for t in sorted({r["temperature_C"] for r in m}):
            rs = sorted((r for r in m if r["temperature_C"] == t), key=lambda r: r["frequency_Hz"])
            a1.plot([r["frequency_Hz"] for r in rs], [r["dynamic_modulus_Pa"] for r in rs], "k^",
                    label=f"{t:g} degC, measured")
            a2.plot([r["frequency_Hz"] for r in rs], [r["phase_angle_deg"] for r in rs], "k^",
                    label=f"{t:g} degC, measured")


def plot_spread(out, summary, samples, temps, freqs, failed, measured):
    """modulus_phase.png and temperature.png of a sweep: per group (a temperature, or a
    frequency), the mean over the samples with bars from the lowest to the highest, and each
    sample as a thin line (open markers: cases that fail a check)."""

    def spread(x_key, xs, group_key, group, style, label, a1, a2):
        for ax, col in ((a1, "dynamic_modulus_lsq_Pa"), (a2, "phase_angle_lsq_deg")):
            points = []
            for x in xs:
                v = [r[col] for r in summary if r[x_key] == x and r[group_key] == group]
                if v:
                    points.append((x, sum(v) / len(v), min(v), max(v)))
            if not points:
                continue
            line = ax.errorbar([p[0] for p in points], [p[1] for p in points],
                               yerr=[[p[1] - p[2] for p in points], [p[3] - p[1] for p in points]],
                               fmt=style, capsize=3,
                               label=f"{label}: mean of {len(samples)} samples, min-max")[0]
            for s in samples:
                rs = sorted((r for r in summary if r["sample"] == s and r[group_key] == group),
                            key=lambda r: r[x_key])
                plot_cases(ax, rs, lambda r: r[x_key], lambda r: r[col], ".-", None, failed,
                           color=line.get_color(), lw=0.5, alpha=0.5, markersize=3)

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for t in temps:
        spread("frequency_Hz", sorted(freqs), "temperature_C", t, "s-", f"{t:g} degC", a1, a2)
    mark_failed_legend((a1, a2), failed)
    plot_measured(a1, a2, measured)
    finish_modulus_phase(fig, a1, a2, "frequency [Hz]",
                         "Dynamic modulus and phase angle (lsq) across samples: "
                         + ", ".join(samples), os.path.join(out, "modulus_phase.png"))
    if len(temps) < 3:
        return
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for f in freqs:
        spread("temperature_C", temps, "frequency_Hz", f, "s-", f"{f:g} Hz", a1, a2)
    mark_failed_legend((a1, a2), failed)
    finish_modulus_phase(fig, a1, a2, "temperature [degC]",
                         "Dynamic modulus and phase angle (lsq) vs temperature across samples",
                         os.path.join(out, "temperature.png"))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "out/oil_sand_cyclic"
    # The run copies the config's measured_csv here (and removes an old one when none is given).
    measured = sys.argv[2] if len(sys.argv) > 2 else os.path.join(out, "measured.csv")
    summary = read(os.path.join(out, "summary.csv"))
    cases = histories(out)
    temps = sorted({r["temperature_C"] for r in summary})
    freqs = sorted({r["frequency_Hz"] for r in summary}, reverse=True)
    failed = failed_cases(out)
    if summary and "sample" in summary[0]:
        samples = list(dict.fromkeys(r["sample"] for r in summary))
        for s in samples:
            rows = [r for r in summary if r["sample"] == s]
            plot_case_figures(out, rows, cases, temps, freqs, s, "_" + s)
        plot_spread(out, summary, samples, temps, freqs, failed, measured)
        return
    plot_case_figures(out, summary, cases, temps, freqs)

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))

    def frequency(r):
        return r["frequency_Hz"]

    for t in temps:
        rs = sorted((r for r in summary if r["temperature_C"] == t), key=frequency)
        for ax, peak, lsq in ((a1, "dynamic_modulus_Pa", "dynamic_modulus_lsq_Pa"),
                              (a2, "phase_angle_deg", "phase_angle_lsq_deg")):
            plot_cases(ax, rs, frequency, lambda r: r[peak], "o-", f"{t:g} degC, peak", failed)
            plot_cases(ax, rs, frequency, lambda r: r[lsq], "s--", f"{t:g} degC, lsq", failed)
    mark_failed_legend((a1, a2), failed)
    plot_measured(a1, a2, measured)
    finish_modulus_phase(fig, a1, a2, "frequency [Hz]", "Dynamic modulus and phase angle",
                         os.path.join(out, "modulus_phase.png"))

    if len(temps) < 3:
        return
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))

    def temperature(r):
        return r["temperature_C"]

    for f in freqs:
        rs = sorted((r for r in summary if r["frequency_Hz"] == f), key=temperature)
        for ax, lsq, peak in ((a1, "dynamic_modulus_lsq_Pa", "dynamic_modulus_Pa"),
                              (a2, "phase_angle_lsq_deg", "phase_angle_deg")):
            line = plot_cases(ax, rs, temperature, lambda r: r[lsq], "s-", f"{f:g} Hz, lsq",
                              failed)
            plot_cases(ax, rs, temperature, lambda r: r[peak], "o:", f"{f:g} Hz, peak", failed,
                       color=line.get_color())
    mark_failed_legend((a1, a2), failed)
    finish_modulus_phase(fig, a1, a2, "temperature [degC]",
                         "Dynamic modulus and phase angle vs temperature",
                         os.path.join(out, "temperature.png"))


if __name__ == "__main__":
    main()
