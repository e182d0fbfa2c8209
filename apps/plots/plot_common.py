"""Helpers every figure script uses: reading an ommpc CSV log and writing a PNG atomically.

apps/embed_scripts.cmake puts this file in place of the `from plot_common import ...` line of
each script it embeds, so the scripts ommpc writes beside the logs stand alone; from the source
tree, the import finds this file beside the script.
"""
import csv
import os

import numpy as np


def save(fig, path, dpi=90):
    """Writes the figure through a temporary file: a PNG is complete or absent."""
    fig.savefig(path + ".tmp", dpi=dpi, format="png")
    os.replace(path + ".tmp", path)


def load(path):
    """A CSV log with a header row as {column name: NumPy array} (empty arrays for no rows)."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [[float(x) for x in r] for r in reader if r]
    data = np.array(rows) if rows else np.zeros((0, len(header)))
    return {name: data[:, i] for i, name in enumerate(header)}
