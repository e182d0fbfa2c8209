"""Helpers every figure script uses: reading an ommpc CSV log and writing a PNG atomically.

apps/embed_scripts.cmake puts this file in place of the `from plot_common import ...` line of
each script it embeds, so the scripts ommpc writes beside the logs stand alone; from the source
tree, the import finds this file beside the script.
"""
import csv
import os
import re

import numpy as np


def save(fig, path, dpi=90):
    """Writes the figure through a temporary file: a PNG is complete or absent."""
    fig.savefig(path + ".tmp", dpi=dpi, format="png")
    os.replace(path + ".tmp", path)


def config_value(log_path, key):
    """The number `key: value` of the config.yaml that ommpc wrote beside the log (the first
    line with that key, at any depth); None when the file or the key is missing."""
    cfg = os.path.join(os.path.dirname(log_path), "config.yaml")
    try:
        with open(cfg) as f:
            m = re.search(r"^\s*" + re.escape(key) + r":\s*([0-9.eE+-]+)", f.read(), re.M)
    except OSError:
        return None
    return float(m.group(1)) if m else None


def load(path):
    """A CSV log with a header row as {column name: NumPy array} (empty arrays for no rows)."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [[float(x) for x in r] for r in reader if r]
    data = np.array(rows) if rows else np.zeros((0, len(header)))
    return {name: data[:, i] for i, name in enumerate(header)}
