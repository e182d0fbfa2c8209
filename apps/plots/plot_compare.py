"""Figures and the self-contained HTML page of an `ommpc compare` report.

usage: python3 plot_compare.py REPORT_DIR [LOG.csv ...]
reads the logs <controller>__<trajectory>.csv (given, or all of REPORT_DIR/logs) and
REPORT_DIR/report.md, writes
REPORT_DIR/<trajectory>.png (overlay of every controller: 3-D path, position error, attitude
error) and REPORT_DIR/report.html (the report with the figures embedded as base64).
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
from plot_common import load, save  # noqa: E402  (inlined by apps/embed_scripts.cmake)

COLORS = {"ommpc": "tab:blue", "ommpc-sqp": "tab:cyan", "euler-mpc": "tab:red",
          "attitude-mpc": "tab:green",
          "geometric": "tab:purple"}


def figures(out, logs):
    runs = {}
    for f in logs or sorted(glob.glob(os.path.join(out, "logs", "*__*.csv"))):
        ctrl, traj = os.path.basename(f)[:-4].split("__", 1)
        runs.setdefault(traj, []).append((ctrl, load(f)))
    for traj, items in runs.items():
        fig = plt.figure(figsize=(17, 5))
        fig.suptitle(traj)
        ax = fig.add_subplot(1, 3, 1, projection="3d")
        ref = items[0][1]
        ax.plot(ref["p_ref.x"], ref["p_ref.y"], ref["p_ref.z"], "k--", lw=1.0, label="reference")
        for ctrl, d in items:
            if len(d["t"]):
                ax.plot(d["p.x"], d["p.y"], d["p.z"], "-", color=COLORS.get(ctrl), lw=1.0, label=ctrl)
        # equal scale on the three axes, around the reference
        pts = np.vstack([ref["p_ref." + c] for c in "xyz"])
        mid = 0.5 * (pts.max(axis=1) + pts.min(axis=1))
        half = 0.6 * max(float(np.max(pts.max(axis=1) - pts.min(axis=1))), 0.2)
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_zlim(mid[2] - half, mid[2] + half)
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.legend(loc="upper left", fontsize=8)
        a2 = fig.add_subplot(1, 3, 2)
        a3 = fig.add_subplot(1, 3, 3)
        for ctrl, d in items:
            if len(d["t"]):
                a2.semilogy(d["t"], np.maximum(d["pos_err"], 1e-5), color=COLORS.get(ctrl), label=ctrl)
                a3.plot(d["t"], d["att_err_deg"], color=COLORS.get(ctrl), label=ctrl)
        a2.set_xlabel("t [s]")
        a2.set_ylabel("position error [m] (log scale)")
        a2.legend(fontsize=8)
        a3.set_xlabel("t [s]")
        a3.set_ylabel("attitude error [deg]")
        a3.legend(fontsize=8)
        fig.tight_layout()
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
