"""Helpers every figure script uses: reading an ommpc CSV log and its config.yaml, one style
(fonts, line styles, controller colours, legends outside the data) and writing a PNG atomically.

apps/embed_scripts.cmake puts this file in place of the `from plot_common import ...` line of
each script it embeds, so the scripts ommpc writes beside the logs stand alone; from the source
tree, the import finds this file beside the script.
"""
import csv
import os
import re

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter, ScalarFormatter

plt.rcParams.update({"font.size": 11, "axes.titlesize": 12, "axes.labelsize": 11,
                     "legend.fontsize": 10, "xtick.labelsize": 10, "ytick.labelsize": 10,
                     "axes.grid": True, "grid.alpha": 0.3, "lines.linewidth": 1.3})

# One colour per controller, the same in every figure.
CONTROLLER_COLOURS = {"ommpc": "tab:blue", "ommpc-sqp": "tab:cyan", "ommpc-reference": "tab:orange",
                      "ommpc-unaware": "tab:red", "euler-mpc": "tab:red",
                      "attitude-mpc": "tab:green", "geometric": "tab:purple"}
SPARE_COLOURS = ["tab:olive", "tab:brown", "tab:pink", "tab:gray"]
XYZ_COLOURS = ("tab:blue", "tab:orange", "tab:green")
REF_STYLE = {"lw": 4.0, "alpha": 0.3, "solid_capstyle": "butt"}
BOUND_STYLE = {"color": "0.25", "ls": "--", "lw": 1.0}


def controller_colour(name, names=()):
    """The colour of a controller: its own, or a spare one by its place in `names`."""
    if name in CONTROLLER_COLOURS:
        return CONTROLLER_COLOURS[name]
    others = [n for n in names if n not in CONTROLLER_COLOURS]
    i = others.index(name) if name in others else 0
    return SPARE_COLOURS[i % len(SPARE_COLOURS)]


def controller_style(name, names=()):
    """Line keywords of a controller, the same in every panel and figure: its colour; the
    ommpc variants, which often fly the same path, told apart by width and dashes."""
    style = {"color": controller_colour(name, names), "lw": 1.3}
    if name == "ommpc":
        style.update(lw=2.6, alpha=0.75)
    elif name == "ommpc-sqp":
        style.update(ls=(0, (5, 2)))
    elif name == "ommpc-reference":
        style.update(ls=(0, (1, 1.2)), lw=1.6)
    return style


def save(fig, path, dpi=90):
    """Writes the figure through a temporary file: a PNG is complete or absent. The bounding box
    is fitted to the drawing, so legends placed outside the axes are kept."""
    fig.savefig(path + ".tmp", dpi=dpi, format="png", bbox_inches="tight", pad_inches=0.15)
    os.replace(path + ".tmp", path)


def config_entry(path, key):
    """The text of `key: value` in the config.yaml that ommpc wrote beside the log `path` (or in
    the folder `path`). A dotted key (`mpc.thrust_max`, `plant.motor.thrust_max`) follows the
    sections; a plain key is the first line with that key at any depth. None when the file or
    the key is missing."""
    folder = path if os.path.isdir(path) else os.path.dirname(path)
    try:
        with open(os.path.join(folder, "config.yaml")) as f:
            lines = f.read().splitlines()
    except OSError:
        return None
    parts = key.split(".")
    stack = []  # (indent, name) of the sections the line is in
    for ln in lines:
        m = re.match(r"^(\s*)([A-Za-z_][A-Za-z0-9_]*):\s*(.*?)\s*$", ln)
        if not m:
            continue
        indent, name, value = len(m.group(1)), m.group(2), m.group(3)
        while stack and stack[-1][0] >= indent:
            stack.pop()
        if (len(parts) == 1 and name == key) or [s for _, s in stack] + [name] == parts:
            return value
        stack.append((indent, name))
    return None


def config_value(path, key):
    """The number at `key` of the config.yaml beside the log (see config_entry); None when the
    file, the key or a number is missing."""
    value = config_entry(path, key)
    try:
        return float(value) if value is not None else None
    except ValueError:
        return None


def config_bounds(path, *keys, symmetric=False):
    """[(value, label)] of the bounds at `keys` of config.yaml (value None when missing), for
    draw_bounds; `symmetric`: each key's value v gives v and -v."""
    out = []
    for key in keys:
        v = config_value(path, key)
        out.append((v, f"{key} {v:g}" if v is not None else key))
        if symmetric and v is not None:
            out.append((-v, f"−{v:g}"))
    return out


def load(path):
    """A CSV log with a header row as {column name: NumPy array} (empty arrays for no rows)."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [[float(x) for x in r] for r in reader if r]
    data = np.array(rows) if rows else np.zeros((0, len(header)))
    return {name: data[:, i] for i, name in enumerate(header)}


def plot_tracked(ax, t, state, ref, colour, label=None):
    """A state and its reference that hide neither: the reference a wide translucent band, the
    state a thin line over it."""
    ax.plot(t, ref, color=colour, **REF_STYLE)
    ax.plot(t, state, color=colour, lw=1.2, label=label)


def draw_bounds(ax, bounds, data=None):
    """Dashed horizontal lines at the bounds (value, label) whose value is not None, each
    labelled at the right end, inside the axes. With `data`, a bound far outside its range (by
    more than the range) is not drawn, so as not to squash the data: a note beside the axes
    says it is off the scale."""
    far, drawn = [], []
    has = data is not None and len(data) > 0
    lo, hi = (float(np.min(data)), float(np.max(data))) if has else (0.0, 0.0)
    margin = hi - lo
    for v, text in bounds:
        if v is None:
            continue
        if has and not lo - margin <= v <= hi + margin:
            far.append(text)
            continue
        drawn.append(v)
        ax.axhline(v, **BOUND_STYLE)
        ax.annotate(text, xy=(1.0, v), xycoords=("axes fraction", "data"), xytext=(-3, 2),
                    textcoords="offset points", ha="right", va="bottom", fontsize=9,
                    color="0.25")
    if drawn and ax.get_yscale() == "linear":  # room for the labels above the lines
        y0, y1 = ax.get_ylim()
        pad = 0.12 * (max(y1, *drawn) - min(y0, *drawn))
        ax.set_ylim(min(y0, min(drawn) - pad), max(y1, max(drawn) + pad))
    if far:
        ax.text(1.01, 0.0, "off the scale:\n" + "\n".join(far), transform=ax.transAxes,
                ha="left", va="bottom", fontsize=9, color="0.25")


def style_legend(bound=True, state="state / plant", ref="reference / command", colours=()):
    """Proxy handles for a figure legend: the line styles (state thin, reference wide and
    translucent, bound dashed), then a patch per (label, colour) in `colours`."""
    h = [Line2D([], [], color="0.2", lw=1.2, label=state),
         Line2D([], [], color="0.2", label=ref, **REF_STYLE)]
    if bound:
        h.append(Line2D([], [], label="bound", **BOUND_STYLE))
    return h + [Line2D([], [], color=c, lw=6, label=lab) for lab, c in colours]


def legend_right(ax, **kw):
    """The legend of `ax` beside it, outside the data."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kw)


def log_axis(ax, axis="y", floor=None):
    """A log axis with plain numbers (0.01, 1, 100) as tick labels, set after the data are
    drawn; `floor`: the lowest value shown (a run's first samples start at 0 error)."""
    a = ax.yaxis if axis == "y" else ax.xaxis
    (ax.set_yscale if axis == "y" else ax.set_xscale)("log")
    lim = ax.get_ylim if axis == "y" else ax.get_xlim
    if floor is not None:
        (ax.set_ylim if axis == "y" else ax.set_xlim)(max(lim()[0], floor), None)
    lo, hi = lim()
    narrow = hi < 30 * lo
    a.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0) if hi < 3000 * lo else (1.0,)))
    if narrow:
        fmt = ScalarFormatter()
        fmt.set_scientific(False)
        a.set_major_formatter(fmt)
    else:
        a.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    a.set_minor_formatter(NullFormatter())


def equal_box(ax, pts, pad=0.5, floor=0.1):
    """Equal scale on the three axes of a 3-D plot around the 3 x n points `pts` (a circle must
    look like one); returns the box's (lower, upper) corners, for inside_box."""
    mid = 0.5 * (pts.max(axis=1) + pts.min(axis=1))
    half = pad * max(float(np.max(pts.max(axis=1) - pts.min(axis=1))), floor)
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    return mid - half, mid + half


def inside_box(xyz, box):
    """The coordinates (x, y, z) with NaN where the point leaves the box (lower, upper): a 3-D
    axes does not clip its lines at its limits."""
    out = np.all([(c >= lo) & (c <= hi) for c, lo, hi in zip(xyz, *box)], axis=0)
    return [np.where(out, c, np.nan) for c in xyz]
