#!/usr/bin/env /usr/bin/python3
"""Roughness beside amplitude (issue 14): for each fold run summary given as LABEL=FILE.json,
the grid-scale monitor's roughness R (theory §8) and the mid-line amplitude over the seed
against shortening, with the step of any grid-scale warning marked.

  scripts/plot_grid_scale.py OUT.png "case 3, 128 x 64=output/c3_128.json" ...
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    if len(sys.argv) < 3 or any("=" not in a for a in sys.argv[2:]):
        sys.exit("usage: plot_grid_scale.py OUT.png LABEL=SUMMARY.json ...")
    fig, (ax_r, ax_a) = plt.subplots(1, 2, figsize=(11, 4.2))
    for arg in sys.argv[2:]:
        label, path = arg.split("=", 1)
        s = json.load(open(path))
        d = s["diagnostics"]
        sh = d["shortening"]
        R = s["roughness"]
        amp = [a / d["seed_amplitude"] for a in d["amplitude"]["mid"]]
        line, = ax_r.semilogy(sh[:len(R)], R, label=label)
        ax_a.plot(sh, amp, color=line.get_color(), label=label)
        for step in s["grid_scale_warnings"]["step"]:
            ax_r.plot(sh[int(step)], R[int(step)], "o", color=line.get_color())
            ax_a.plot(sh[int(step)], amp[int(step)], "o", color=line.get_color())
    ax_r.set_xlabel("shortening")
    ax_r.set_ylabel("roughness R = |d2 v_y| / |v_y| in the layer")
    ax_r.set_title("grid-scale monitor (dots: warning)")
    ax_a.set_xlabel("shortening")
    ax_a.set_ylabel("mid-line amplitude / seed")
    ax_a.set_title("fold amplitude")
    ax_r.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[1], dpi=110)


if __name__ == "__main__":
    main()
