"""Shared helpers of the paper's plotting scripts (matplotlib, Agg backend).

Each script is called by its program as `python3 SCRIPT OUT_DIR` and reads the
CSV files the program wrote there.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# One colour per method, the same in every figure.
COLORS = {
    "pgpe_paper": "#9467bd",
    "pgpe": "#7f7f7f",
    "pgpe_tuned": "#7f7f7f",
    "natural": "#2ca02c",
    "natural_3": "#2ca02c",
    "natural_0.5": "#2ca02c",
    "npgpe_bh": "#d62728",
    "npgpe_0": "#1f77b4",
    "npgpe_bh_antithetic": "#ff7f0e",
    "npgpe_bh_tr": "#8c564b",
    "npgpe_bh_paper": "#bcbd22",
    "npgpe_bh_ls": "#e377c2",
    "npgpe_bh_anti": "#ff7f0e",
    "npgpe_reg": "#17becf",
}


def out_dir():
    if len(sys.argv) != 2:
        sys.exit("usage: %s OUT_DIR" % os.path.basename(sys.argv[0]))
    return sys.argv[1]


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return float("nan")


def style():
    plt.rcParams.update({
        "figure.dpi": 100,
        "font.size": 9,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "legend.fontsize": 8,
        "legend.frameon": False,
    })


def save(fig, path):
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
