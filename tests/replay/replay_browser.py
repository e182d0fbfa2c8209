#!/usr/bin/python3
"""The 3-D replay in a real browser (ctest replay.browser; docs/replay.md).

Usage: replay_browser.py OMMPC WORKDIR

Flies helix-flips (quadrotor, ideal plant) and a 4-lap figure eight on the hills (ground vehicle,
6221 log rows: decimated to 5000 frames) with --replay, loads each page in headless Chromium
from its file:// URL with #probe=T1,T2 (the page writes the number of frames and every vehicle's
pose at those times into <pre id="ommpc-probe">), and compares:
  * the frame count with the log's rows and the decimation rule (at most 5000, evenly spaced,
    first and last kept);
  * the pose at a frame time with the CSV row at that time, and between two frames with the
    linear / spherical interpolation of the two rows (quaternion as w, x, y, z, sign-free);
  * the ground vehicle's attitude: body z up the surface, body x along its heading;
  * a screenshot: not blank (the 3-D view has many colours, WebGL rendered) and no error text.
Exits 77 (ctest SKIP) only when no Chromium binary exists; a page without WebGL FAILS.
"""
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys

SKIP = 77
MAX_FRAMES = 5000
failures = []


def check(ok, what):
    print(("ok:   " if ok else "FAIL: ") + what)
    if not ok:
        failures.append(what)


def browser():
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


def chromium(exe, profile, url, *extra):
    args = [exe, "--headless=new", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader", "--hide-scrollbars", "--no-first-run",
            "--disable-extensions", "--user-data-dir=" + profile, "--window-size=1280,800",
            "--virtual-time-budget=8000", *extra, url]
    r = subprocess.run(args, capture_output=True, text=True, timeout=240)
    return r


def probe(exe, profile, page, times):
    url = "file://" + os.path.abspath(page) + "#probe=" + ",".join(repr(t) for t in times) + \
        "&pixels=1"
    r = chromium(exe, profile, url, "--dump-dom")
    m = re.search(r'<pre id="ommpc-probe">(.*?)</pre>', r.stdout, re.S)
    if not m or not m.group(1).strip():
        err = re.search(r'<div id="ommpc-error">(.*?)</div>', r.stdout, re.S)
        print(r.stderr[-3000:])
        check(False, f"{os.path.basename(page)}: the page reported no probe"
              + (f" (error: {err.group(1)})" if err else ""))
        return None
    data = json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    if "error" in data:
        check(False, f"{os.path.basename(page)}: the page failed: {data['error']}")
        return None
    return data


def screenshot(exe, profile, page, png, t):
    url = "file://" + os.path.abspath(page) + f"#t={t}"
    if os.path.exists(png):
        os.remove(png)
    chromium(exe, profile, url, "--screenshot=" + png)
    check(os.path.exists(png), f"screenshot {os.path.basename(png)} taken")
    if not os.path.exists(png):
        return
    import matplotlib.image as mpimg
    import numpy as np
    img = mpimg.imread(png)[:, :, :3]
    h, w = img.shape[:2]
    check((w, h) == (1280, 800), f"screenshot is 1280 x 800 (got {w} x {h})")
    view = img[: int(0.9 * h), : int(0.68 * w)]  # the 3-D view (the plots are on the right)
    q = (np.round(view * 31)).astype(int)
    colours = len(np.unique(q[:, :, 0] * 1024 + q[:, :, 1] * 32 + q[:, :, 2]))
    check(colours >= 40, f"{os.path.basename(png)}: the 3-D view has {colours} distinct colours (>= 40)")
    bg = np.array([0xF3, 0xF5, 0xF8]) / 255.0
    differs = float(np.mean(np.abs(view - bg).sum(axis=2) > 0.08))
    check(0.01 < differs < 0.97,
          f"{os.path.basename(png)}: {100 * differs:.1f} % of the 3-D view is drawn (1-97 %)")


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return [{k: float(v) for k, v in r.items()} for r in rows]


def page_data(page):
    text = open(page, encoding="utf-8").read()
    m = re.search(r'<script type="application/json" id="ommpc-data">(.*?)</script>', text, re.S)
    check(m is not None, f"{os.path.basename(page)}: has the JSON data element")
    check(not re.search(r'(src|href)\s*=\s*["\']?(https?:)?//', text),
          f"{os.path.basename(page)}: loads nothing from outside (no src/href URLs)")
    return json.loads(m.group(1)), len(text)


def frame_indices(rows):
    if rows <= MAX_FRAMES:
        return list(range(rows))
    step = (rows - 1) / (MAX_FRAMES - 1)
    idx = [int(math.floor(k * step + 0.5)) for k in range(MAX_FRAMES)]
    idx[-1] = rows - 1
    return idx


def slerp(a, b, s):
    dot = sum(x * y for x, y in zip(a, b))
    if dot < 0:
        b = [-x for x in b]
        dot = -dot
    if dot > 0.9995:
        q = [x + s * (y - x) for x, y in zip(a, b)]
    else:
        th = math.acos(min(1.0, dot))
        wa = math.sin((1 - s) * th) / math.sin(th)
        wb = math.sin(s * th) / math.sin(th)
        q = [wa * x + wb * y for x, y in zip(a, b)]
    n = math.sqrt(sum(x * x for x in q))
    return [x / n for x in q]


def quat_close(a, b, tol):
    d1 = max(abs(x - y) for x, y in zip(a, b))
    d2 = max(abs(x + y) for x, y in zip(a, b))
    return min(d1, d2) < tol, min(d1, d2)


def rotate(q, v):
    w, x, y, z = q
    R = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
         [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
         [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
    return [sum(R[i][j] * v[j] for j in range(3)) for i in range(3)]


def quadrotor(exe, ommpc, work):
    out = os.path.join(work, "quadrotor")
    r = subprocess.run([ommpc, "sim", "quadrotor", "-t", "helix-flips", "--plant", "ideal", "-q",
                        "--replay", "--out", out], capture_output=True, text=True)
    print(r.stdout.strip())
    check(r.returncode == 0, f"sim quadrotor --replay exits 0 (got {r.returncode}: {r.stderr.strip()})")
    page = os.path.join(out, "helix-flips-replay.html")
    check(os.path.exists(page), "helix-flips-replay.html written")
    if not os.path.exists(page):
        return
    log = read_csv(os.path.join(out, "helix-flips.csv"))
    data, size = page_data(page)
    print(f"helix-flips: {len(log)} log rows, page {size / 1e6:.2f} MB")
    veh = data["vehicles"][0]
    check("pred" in veh and len(veh["pred"]) == len(veh["t"]) and len(veh["pred"][100]) >= 6,
          "the page has the MPC's predicted horizon at every frame")
    k = 250  # t = 2.5 s exactly (a frame: this log is not decimated)
    a, b = log[k], log[k + 1]
    tm = 0.5 * (a["t"] + b["t"])
    res = probe(exe, os.path.join(work, "profile-q"), page, [a["t"], tm])
    if res is None:
        return
    check(res["frames"] == [len(frame_indices(len(log)))] and res["rows"] == [len(log)],
          f"frames {res['frames']} = rows {len(log)} (no decimation below {MAX_FRAMES})")
    got = res["probes"][0]["vehicles"][0]
    p = [a["p.x"], a["p.y"], a["p.z"]]
    q = [a["R.qw"], a["R.qx"], a["R.qy"], a["R.qz"]]
    dp = max(abs(x - y) for x, y in zip(got["p"], p))
    check(dp < 1e-4, f"t = {a['t']}: position {got['p']} vs log {p} (|d| = {dp:.2e} < 1e-4)")
    ok, dq = quat_close(got["q"], q, 1e-5)
    check(ok, f"t = {a['t']}: attitude (w,x,y,z) {got['q']} vs log {q} (|d| = {dq:.2e} < 1e-5)")
    got = res["probes"][1]["vehicles"][0]
    p = [0.5 * (a[c] + b[c]) for c in ("p.x", "p.y", "p.z")]
    q = slerp([a["R.qw"], a["R.qx"], a["R.qy"], a["R.qz"]],
              [b["R.qw"], b["R.qx"], b["R.qy"], b["R.qz"]], 0.5)
    dp = max(abs(x - y) for x, y in zip(got["p"], p))
    check(dp < 1e-4, f"t = {tm}: position between frames (|d| = {dp:.2e} < 1e-4)")
    ok, dq = quat_close(got["q"], q, 1e-4)
    check(ok, f"t = {tm}: attitude slerped between frames (|d| = {dq:.2e} < 1e-4)")
    check(res.get("distinctColours", 0) >= 20,
          f"WebGL rendered: {res.get('distinctColours')} distinct colours read back (>= 20)")
    screenshot(exe, os.path.join(work, "profile-q"), page, os.path.join(work, "helix-flips.png"), 5.3)


def ugv(exe, ommpc, work):
    out = os.path.join(work, "ugv")
    os.makedirs(out, exist_ok=True)
    cfg = os.path.join(work, "four_laps.yaml")
    with open(cfg, "w") as f:
        f.write("sim:\n  loops: 4\n")
    r = subprocess.run([ommpc, "sim", "ugv", "-s", "hills", "-p", "figure-eight", "--plant",
                        "ideal", "-q", "-c", cfg, "--replay", "--out", out],
                       capture_output=True, text=True)
    check(r.returncode == 0, f"sim ugv --replay exits 0 (got {r.returncode}: {r.stderr.strip()})")
    page = os.path.join(out, "figure-eight_on_hills-replay.html")
    check(os.path.exists(page), "figure-eight_on_hills-replay.html written")
    if not os.path.exists(page):
        return
    log = read_csv(os.path.join(out, "figure-eight_on_hills.csv"))
    data, size = page_data(page)
    print(f"figure-eight on hills, 4 laps: {len(log)} log rows, page {size / 1e6:.2f} MB")
    check(len(log) > MAX_FRAMES, f"the log ({len(log)} rows) is longer than {MAX_FRAMES}")
    check(data.get("surface") is not None and len(data["surface"]["z"]) > 1000,
          "the page has the surface grid")
    idx = frame_indices(len(log))
    f = 3001  # a frame time, and the middle of the next frame interval
    a, b = log[idx[f]], log[idx[f + 1]]
    tm = 0.5 * (a["t"] + b["t"])
    res = probe(exe, os.path.join(work, "profile-u"), page, [a["t"], tm])
    if res is None:
        return
    check(res["frames"] == [MAX_FRAMES] and res["rows"] == [len(log)],
          f"frames {res['frames']} = {MAX_FRAMES} of {len(log)} rows (decimated, not truncated)")
    check(abs(res["tEnd"] - log[-1]["t"]) < 1e-6, f"the page ends at the log's last time {log[-1]['t']}")
    check(abs(data["vehicles"][0]["t"][f] - a["t"]) < 1e-6,
          f"frame {f} is log row {idx[f]} (evenly spaced)")
    got = res["probes"][0]["vehicles"][0]
    p = [a["p.x"], a["p.y"], a["p.z"]]
    dp = max(abs(x - y) for x, y in zip(got["p"], p))
    check(dp < 1e-4, f"t = {a['t']}: position {got['p']} vs log {p} (|d| = {dp:.2e})")
    q = got["q"]
    x = rotate(q, [1, 0, 0])
    z = rotate(q, [0, 0, 1])
    h = [math.cos(a["yaw"]), math.sin(a["yaw"]), 0.0]
    hz = [h[1] * z[2] - h[2] * z[1], h[2] * z[0] - h[0] * z[2], h[0] * z[1] - h[1] * z[0]]
    check(abs(math.sqrt(sum(c * c for c in q)) - 1) < 1e-6 and z[2] > 0.7
          and sum(u * v for u, v in zip(x, h)) > 0.95
          and abs(sum(u * v for u, v in zip(x, hz))) < 1e-4,
          f"t = {a['t']}: attitude: body z up the surface ({z[2]:.3f}), body x along yaw "
          f"{a['yaw']:.4f} in the tangent plane")
    got = res["probes"][1]["vehicles"][0]
    p = [0.5 * (a[c] + b[c]) for c in ("p.x", "p.y", "p.z")]
    dp = max(abs(x - y) for x, y in zip(got["p"], p))
    check(dp < 1e-4, f"t = {tm}: position between two decimated frames (|d| = {dp:.2e})")
    screenshot(exe, os.path.join(work, "profile-u"), page, os.path.join(work, "ugv.png"), 20.0)


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    ommpc, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    exe = browser()
    if exe is None:
        print("SKIP: no Chromium binary (chromium, chromium-browser, google-chrome): "
              "scripts/setup.sh installs Debian's chromium")
        return SKIP
    print("browser:", exe)
    if os.path.isdir(work):
        shutil.rmtree(work)
    os.makedirs(work)
    quadrotor(exe, ommpc, work)
    ugv(exe, ommpc, work)
    if failures:
        print(f"{len(failures)} check(s) FAILED")
        return 1
    print("all replay browser checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
