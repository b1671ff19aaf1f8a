"""Draws the scaling curves of benches/scaling.sh.

    python3 plot_scaling.py SCALING.csv OUTDIR "machine line"

Reads the CSV (sweep,case,x,renderer,threads,median_ms) and writes
OUTDIR/scaling_triangles.png (frame time against triangle count) and
OUTDIR/scaling_resolution.png (frame time against pixel count), log-log,
one line per renderer and thread count, with the ratio lumen / llvmpipe per
thread count underneath.
"""

import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {
    ("lumen", "1"): dict(color="#d62728", linestyle="--", marker="o"),
    ("lumen", "2"): dict(color="#d62728", linestyle="-", marker="o"),
    ("llvmpipe", "1"): dict(color="#1f77b4", linestyle="--", marker="s"),
    ("llvmpipe", "2"): dict(color="#1f77b4", linestyle="-", marker="s"),
}


def load(path):
    data = defaultdict(dict)  # (sweep, case, renderer, threads) -> {x: ms}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            try:
                ms = float(row["median_ms"])
            except ValueError:
                continue
            key = (row["sweep"], row["case"], row["renderer"], row["threads"])
            data[key][int(row["x"])] = ms
    return data


RESOLUTIONS = {
    640 * 360: "640x360",
    1280 * 720: "1280x720",
    1920 * 1080: "1920x1080",
    2560 * 1440: "2560x1440",
    3840 * 2160: "3840x2160",
}


def ticks(ax, xs, label):
    """Ticks at the measured points only, labelled by `label(x)`."""
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
    ax.set_xticks(xs)
    ax.set_xticklabels([label(x) for x in xs], fontsize=8)


def count(x):
    return f"{x / 1e6:.3g}M" if x >= 1e6 else f"{x / 1e3:.3g}k"


def panel(ax_t, ax_r, data, sweep, case, xlabel, title):
    for (renderer, threads), style in STYLE.items():
        pts = sorted(data.get((sweep, case, renderer, threads), {}).items())
        if pts:
            xs, ys = zip(*pts)
            label = f"{renderer}, {threads} thread{'s' if threads != '1' else ''}"
            ax_t.plot(xs, ys, label=label, **style)
    for threads in ("1", "2"):
        a = data.get((sweep, case, "lumen", threads), {})
        b = data.get((sweep, case, "llvmpipe", threads), {})
        xs = sorted(set(a) & set(b))
        if xs:
            ax_r.plot(
                xs,
                [a[x] / b[x] for x in xs],
                color="#444444",
                linestyle="--" if threads == "1" else "-",
                marker="o",
                label=f"{threads} thread{'s' if threads != '1' else ''}",
            )
    ax_t.set_xscale("log")
    ax_t.set_yscale("log")
    ax_t.set_ylabel("frame time, ms (median)")
    ax_t.set_title(title, fontsize=10)
    ax_t.grid(True, which="both", alpha=0.3)
    ax_t.legend(fontsize=8)
    ax_r.set_xscale("log")
    ax_r.set_xlabel(xlabel)
    ax_r.set_ylabel("lumen / llvmpipe")
    ax_r.axhline(0.5, color="#999999", linewidth=0.8)
    ax_r.set_ylim(bottom=0)
    ax_r.grid(True, which="both", alpha=0.3)
    ax_r.legend(fontsize=8)
    xs = sorted({x for k, v in data.items() if k[0] == sweep and k[1] == case for x in v})
    if xs:
        ticks(ax_r, xs, (lambda x: RESOLUTIONS.get(x, count(x))) if sweep == "resolution" else count)


def main():
    path, outdir, machine = sys.argv[1], sys.argv[2], sys.argv[3]
    data = load(path)

    fig, (t, r) = plt.subplots(
        2, 1, figsize=(7, 7), sharex=True, gridspec_kw={"height_ratios": [3, 1]}
    )
    panel(
        t,
        r,
        data,
        "triangles",
        "smooth",
        "triangles (UV sphere)",
        "Frame time against triangle count\n1920x1080, Gouraud, 1 light (glref bench1m)",
    )
    fig.text(0.5, 0.005, machine, ha="center", fontsize=7)
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    fig.savefig(f"{outdir}/scaling_triangles.png", dpi=100)

    fig, axes = plt.subplots(
        2, 2, figsize=(12, 7), sharex=True, gridspec_kw={"height_ratios": [3, 1]}
    )
    for col, (case, name) in enumerate([("smooth", "Gouraud"), ("phong", "per-pixel Phong")]):
        panel(
            axes[0][col],
            axes[1][col],
            data,
            "resolution",
            case,
            "resolution",
            f"Frame time against resolution: {name}\nfill8 (20k-triangle sphere filling the screen, 8 lights)",
        )
    fig.text(0.5, 0.005, machine, ha="center", fontsize=7)
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    fig.savefig(f"{outdir}/scaling_resolution.png", dpi=100)


if __name__ == "__main__":
    main()
