"""Helpers shared by the plot scripts of the studies: CSV rows, numbers that
may be empty, and figures written under a temporary name."""
import csv
import math
import os


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def save(fig, path):
    tmp = path + ".partial.png"
    fig.savefig(tmp, dpi=100)
    os.replace(tmp, path)
