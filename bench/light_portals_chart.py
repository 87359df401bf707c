"""Charts of ``docs/light_portals.csv`` (written by bench/light_portals.py): RMSE against seconds.

    .venv/bin/python bench/light_portals_chart.py [--csv docs/light_portals.csv] [--out docs]

One chart per scene and world: a curve per variant and repeat, one point per sample count,
log-log, so equal time reads vertically. Needs matplotlib (bench/requirements.txt).
"""

from __future__ import annotations

import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COLOURS = {"none": "tab:red", "product": "tab:blue", "hand": "tab:green"}
LABELS = {"none": "no portals", "product": "OpenPortals light portals", "hand": "hand-placed (exact)"}


def _panel(ax, rows, case, col):
    for variant in ("none", "product", "hand"):
        for rep in sorted({r["repeat"] for r in rows}):
            pts = sorted((float(r[col]), float(r["rmse"]), int(r["samples"])) for r in rows
                         if (r["scene"], r["world"]) == case and r["variant"] == variant and r["repeat"] == rep)
            if not pts:
                continue
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", ms=3, color=COLOURS[variant],
                    alpha=1.0 if rep == "0" else 0.45, label=LABELS[variant] if rep == "0" else None)
            if rep == "0":
                for s, e, n in pts:
                    ax.annotate(str(n), (s, e), fontsize=6, xytext=(2, 2), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--csv", default=os.path.join(ROOT, "docs", "light_portals.csv"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"))
    args = ap.parse_args(argv)
    with open(args.csv) as f:
        rows = list(csv.DictReader(f))
    for case in sorted({(r["scene"], r["world"]) for r in rows}):
        fig, axes = plt.subplots(1, 2, figsize=(9.6, 3.6), dpi=110, sharey=True)
        for ax, col, clock in zip(axes, ("seconds", "cpu_seconds"), ("wall", "CPU")):
            _panel(ax, rows, case, col)
            ax.set_xlabel(f"{clock} seconds per render (1 thread)")
            ax.set_title(f"{case[0]}, {case[1]} world: {clock} time (labels: samples)", fontsize=8)
        axes[0].set_ylabel("RMSE against the reference")
        fig.tight_layout()
        path = os.path.join(args.out, f"light_portals_{case[0]}_{case[1]}.png")
        fig.savefig(path)
        plt.close(fig)
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
