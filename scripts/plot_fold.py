#!/usr/bin/python3
"""Plots of fold runs (scene fold).

  scripts/plot_fold.py SUMMARY.json [SUMMARY.json ...] [-o amplitude.png] [--snapshot DIR] [--label-key ...]

Draws the mid-line amplitude over the seed amplitude (0.05 h) against shortening for every run
given (its label: the summary's file name), and with --snapshot DIR the layer (material 2) of the
last HDF5 file in DIR, coloured by |n1| (the paper's shading: blue small, red large), as
<output>_snapshot.png."""
import argparse
import glob
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def amplitude_plot(summaries, out, title):
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for path in summaries:
        with open(path) as f:
            s = json.load(f)
        d = s["diagnostics"]
        a0 = d["seed_amplitude"]
        label = os.path.basename(path)[:-5]
        ax.plot([100 * x for x in d["shortening"]], [a / a0 for a in d["amplitude"]["mid"]], label=label)
    ax.set_xlabel("shortening [%]")
    ax.set_ylabel("mid-line amplitude / 0.05 h")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print("wrote", out)


def snapshot(directory, out):
    import h5py
    import numpy as np
    files = sorted(glob.glob(os.path.join(directory, "fold_*.h5")))
    if not files:
        raise SystemExit(f"plot_fold.py: error: no fold_*.h5 in {directory}")
    with h5py.File(files[-1], "r") as f:
        x = f["/particles/position"][...]
        mat = f["/particles/material"][...].ravel()
        n = f["/particles/director"][...]
        shortening = float(f.attrs["shortening"])
        box = f["/mesh/coordinates"][...]
    layer = mat == 2
    fig, ax = plt.subplots(figsize=(8, 3.2))
    sc = ax.scatter(x[layer, 0], x[layer, 1], c=np.abs(n[layer, 0]), s=0.3, cmap="jet", vmin=0, vmax=max(0.05, np.abs(n[layer, 0]).max()))
    fig.colorbar(sc, ax=ax, label="|n1|")
    ax.set_xlim(box[..., 0].min(), box[..., 0].max())
    ax.set_aspect("equal")
    ax.set_title(f"{os.path.basename(files[-1])}: layer at {100 * shortening:.0f}% shortening")
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    print("wrote", out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("summaries", nargs="*")
    ap.add_argument("-o", "--output", default="fold_amplitude.png")
    ap.add_argument("--snapshot", help="output directory of one run: plot its last layer snapshot")
    ap.add_argument("--title", default="")
    a = ap.parse_args()
    if a.summaries:
        amplitude_plot(a.summaries, a.output, a.title)
    if a.snapshot:
        snapshot(a.snapshot, a.output[:-4] + "_snapshot.png")


if __name__ == "__main__":
    main()
