#!/usr/bin/python3
"""Plots of `topspin audit`: held-out residuals of the current and the extended model.

usage: audit_plots.py RESIDUALS.csv OUTDIR
Writes residuals_x.png, residuals_y.png, residuals_z.png (residual against time since the
measured bounce, current vs extended model) and trajectory_rmse.png (per-trajectory RMSE).
Run with Debian's /usr/bin/python3 (matplotlib, numpy)."""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: audit_plots.py RESIDUALS.csv OUTDIR")
    rows = {"base": [], "final": []}
    with open(sys.argv[1]) as f:
        for r in csv.DictReader(f):
            if r["stage"] in rows:
                rows[r["stage"]].append(r)
    out = sys.argv[2]
    labels = {"base": "current model", "final": "extended model"}
    for axis in "xyz":
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for stage, colour in (("base", "tab:red"), ("final", "tab:blue")):
            t, r = [], []
            for row in rows[stage]:
                tb = row["t_bounce_rel"]
                t.append(float(tb) if tb else float(row["t"]))
                r.append(1000.0 * float(row["r" + axis]))
            ax.scatter(t, r, s=3, alpha=0.5, color=colour, label=labels[stage])
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlabel("time since the measured bounce [s]")
        ax.set_ylabel("held-out residual %s (model - measured) [mm]" % axis)
        ax.set_title("Held-out residuals in %s, current vs extended model" % axis)
        ax.legend(loc="best", markerscale=4)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "residuals_%s.png" % axis), dpi=90)
        plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for k, stage in enumerate(("base", "final")):
        acc = {}
        for row in rows[stage]:
            e = acc.setdefault(row["trajectory"], [0.0, 0])
            e[0] += sum(float(row["r" + a]) ** 2 for a in "xyz")
            e[1] += 1
        names = sorted(acc)
        vals = [1000.0 * math.sqrt(acc[n][0] / acc[n][1]) for n in names]
        ax.bar([i + 0.4 * k for i in range(len(names))], vals, width=0.4, label=labels[stage])
    ax.set_xlabel("trajectory (sorted by id)")
    ax.set_ylabel("held-out RMSE [mm]")
    ax.set_title("Per-trajectory held-out RMSE")
    ax.legend(loc="best")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "trajectory_rmse.png"), dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    main()
