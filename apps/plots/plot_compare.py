"""Figures and the self-contained HTML page of an `ommpc compare` report.

usage: python3 plot_compare.py REPORT_DIR [LOG.csv ...]
reads the logs <controller>__<trajectory>.csv (given, or all of REPORT_DIR/logs) and
REPORT_DIR/report.md, writes
REPORT_DIR/<trajectory>.png (overlay of every controller, one colour each in every panel and
one legend beside the panels, a failed run marked as such from report.md: 3-D path, position
error, geodesic attitude error, both on log scales) and REPORT_DIR/report.html (the report
with the figures embedded as base64).
"""
import base64
import glob
import html
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from plot_common import REF_STYLE, controller_style, equal_box, inside_box, load, log_axis, save  # noqa: E402  (inlined by apps/embed_scripts.cmake)


def report_index(out):
    """From report.md (written before the figures; summary.json only after them): {log name:
    trajectory} from its figure lines `![trajectory](name.png)`, and {(controller, log name)} of
    the runs its table marks failed. Both empty without the file."""
    try:
        with open(os.path.join(out, "report.md"), encoding="utf-8") as f:
            lines = f.read().splitlines()
    except OSError:
        return {}, set()
    figs = (re.match(r"^!\[(.*)\]\((.*)\.png\)$", ln) for ln in lines)
    names = dict(m.groups() for m in figs if m)
    failed, col = set(), None
    for ln in lines:
        cells = [c.strip() for c in ln.strip().strip("|").split("|")] if ln.startswith("|") else []
        if col is None and "failed" in cells and cells[:2] == ["controller", "trajectory"]:
            col = cells.index("failed")
        elif col is not None and len(cells) > col and "yes" in cells[col]:
            failed.add((cells[0], names.get(cells[1], cells[1])))
        elif col is not None and not cells:
            break
    return {v: k for k, v in names.items()}, failed


def path_panel(ax, items):
    ref = items[0][1]
    ax.plot(ref["p_ref.x"], ref["p_ref.y"], ref["p_ref.z"], color="k", **REF_STYLE)
    # equal scale around the reference; a path that leaves the box is cut there
    box = equal_box(ax, np.vstack([ref["p_ref." + c] for c in "xyz"]), pad=0.6, floor=0.2)
    names = [c for c, _ in items]
    for ctrl, d in items:
        if len(d["t"]):
            ax.plot(*inside_box([d["p." + c] for c in "xyz"], box), **controller_style(ctrl, names))
    ax.set_title("3-D path (cut at the box)")


def error_panels(a_pos, a_att, items):
    names = [c for c, _ in items]
    for ctrl, d in items:
        if len(d["t"]):
            st = controller_style(ctrl, names)
            a_pos.plot(d["t"], np.maximum(d["pos_err"], 1e-5), **st)
            a_att.plot(d["t"], np.maximum(d["att_err_deg"], 1e-3), **st)
    log_axis(a_pos, floor=1e-4)
    a_pos.set_xlabel("t [s]")
    a_pos.set_ylabel("position error [m] (log scale)")
    a_pos.set_title("position error")
    log_axis(a_att, floor=1e-2)
    a_att.set_xlabel("t [s]")
    a_att.set_ylabel("attitude error [deg] (log scale)")
    a_att.set_title(r"geodesic attitude error (angle of $R_{ref}^T R$)")


def figures(out, logs):
    runs = {}
    for f in logs or sorted(glob.glob(os.path.join(out, "logs", "*__*.csv"))):
        ctrl, traj = os.path.basename(f)[:-4].split("__", 1)
        runs.setdefault(traj, []).append((ctrl, load(f)))
    titles, failed = report_index(out)
    for traj, items in runs.items():
        # ommpc first (its wide line under the others), then the order of the logs
        items.sort(key=lambda it: it[0] != "ommpc")
        fig = plt.figure(figsize=(15, 5.2))
        gs = fig.add_gridspec(1, 3, width_ratios=[1.2, 1.0, 1.0], wspace=0.45)
        path_panel(fig.add_subplot(gs[0], projection="3d"), items)
        error_panels(fig.add_subplot(gs[1]), fig.add_subplot(gs[2]), items)
        names = [c for c, _ in items]
        handles = [Line2D([], [], color="k", label="reference", **REF_STYLE)]
        handles += [Line2D([], [], label=c + (" (failed)" if (c, traj) in failed else ""),
                           **controller_style(c, names)) for c in names]
        fig.legend(handles=handles, loc="center left", bbox_to_anchor=(0.91, 0.5), frameon=False)
        fig.suptitle(titles.get(traj, traj))
        save(fig, os.path.join(out, traj + ".png"), dpi=80)
        plt.close(fig)


def inline(text):
    text = html.escape(text)
    text = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", text)
    text = re.sub(r"\*(.+?)\*", r"<i>\1</i>", text)
    return re.sub(r"`(.+?)`", r"<code>\1</code>", text)


def page(out):
    lines = open(os.path.join(out, "report.md"), encoding="utf-8").read().splitlines()
    body, table, bullets = [], [], []

    def flush():
        if table:
            rows = [r for r in table if not re.match(r"^\|[-| ]+\|$", r)]
            cells = [[c.strip() for c in r.strip("|").split("|")] for r in rows]
            body.append("<table><tr>" + "".join(f"<th>{inline(c)}</th>" for c in cells[0]) + "</tr>")
            for r in cells[1:]:
                body.append("<tr>" + "".join(f"<td>{inline(c)}</td>" for c in r) + "</tr>")
            body.append("</table>")
            table.clear()
        if bullets:
            body.append("<ul>" + "".join(f"<li>{inline(b)}</li>" for b in bullets) + "</ul>")
            bullets.clear()

    for ln in lines:
        if ln.startswith("|"):
            table.append(ln)
            continue
        if ln.startswith("* "):
            bullets.append(ln[2:])
            continue
        flush()
        m = re.match(r"^!\[(.*)\]\((.*)\)$", ln)
        if m:
            p = os.path.join(out, m.group(2))
            if os.path.exists(p):
                b64 = base64.b64encode(open(p, "rb").read()).decode("ascii")
                body.append(f'<img alt="{html.escape(m.group(1))}" src="data:image/png;base64,{b64}">')
        elif ln.startswith("## "):
            body.append(f"<h2>{inline(ln[3:])}</h2>")
        elif ln.startswith("# "):
            body.append(f"<h1>{inline(ln[2:])}</h1>")
        elif ln.strip():
            body.append(f"<p>{inline(ln)}</p>")
    flush()
    style = ("body{font-family:sans-serif;max-width:1300px;margin:2em auto}"
             "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:3px 8px}"
             "img{max-width:100%}")
    path = os.path.join(out, "report.html")
    with open(path + ".tmp", "w", encoding="utf-8") as f:
        f.write(f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>ommpc comparison</title>"
                f"<style>{style}</style></head><body>{''.join(body)}</body></html>\n")
    os.replace(path + ".tmp", path)


def main():
    out = sys.argv[1]
    figures(out, sys.argv[2:])
    page(out)


if __name__ == "__main__":
    main()
