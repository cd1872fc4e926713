#!/usr/bin/env python3
"""Figure of `mobman sweep` and `mobman merge`: reads sweep.json and
results.csv from the directory given as the only argument and writes
sweep.png there: per metric, every run's value by combination of the grid's
values (a point each, the mean as a bar; true/false metrics as rates)."""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from plot_common import num, rows, save  # noqa: E402


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_sweep.py SWEEP_DIR")
    run = sys.argv[1]
    with open(os.path.join(run, "sweep.json")) as f:
        sweep = json.load(f)
    table = rows(os.path.join(run, "results.csv"))
    grid = sweep.get("grid_keys", [])
    metrics = [m for m in sweep.get("metrics", []) if m != "status"]
    groups = {}
    for r in table:
        key = " ".join("%s=%s" % (k.split(".")[-1], r[k]) for k in grid) or "all runs"
        groups.setdefault(key, []).append(r)
    names = sorted(groups)
    shown = []
    for m in metrics:
        cells = [r.get(m, "") for r in table]
        if any(c in ("true", "false") for c in cells):
            shown.append((m, "rate"))
        elif any(math.isfinite(num(c)) for c in cells):
            shown.append((m, "value"))
    shown = shown[:9]
    if not shown:
        return
    cols = min(3, len(shown))
    nrows = (len(shown) + cols - 1) // cols
    fig, axs = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.2 * nrows), squeeze=False)
    for ax, (m, kind) in zip(axs.flat, shown):
        for i, g in enumerate(names):
            if kind == "rate":
                vals = [r[m] == "true" for r in groups[g] if r[m] in ("true", "false")]
                rate = sum(vals) / len(vals) if vals else math.nan
                ax.bar(i, rate, color="tab:blue", alpha=0.6)
                ax.set_ylim(0, 1.05)
            else:
                vals = [num(r[m]) for r in groups[g]]
                vals = [v for v in vals if math.isfinite(v)]
                if vals:
                    ax.bar(i, sum(vals) / len(vals), color="tab:blue", alpha=0.35)
                    ax.plot([i] * len(vals), vals, "k.", ms=4)
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, fontsize=8, rotation=15)
        ax.set_title(m + (" (rate)" if kind == "rate" else ""), fontsize=9)
        ax.grid(alpha=0.3, axis="y")
    for ax in list(axs.flat)[len(shown):]:
        ax.axis("off")
    fig.suptitle("%s sweep: %d runs" % (sweep.get("study", ""), len(table)), fontsize=10)
    fig.tight_layout()
    save(fig, os.path.join(run, "sweep.png"))
    plt.close(fig)


if __name__ == "__main__":
    main()
