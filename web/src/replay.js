// The 3-D replay page of `ommpc ... --replay`: reads the run from the JSON blob
// <script type="application/json" id="ommpc-data"> (written by apps/replay.cpp) and replays it
// with three.js: the vehicles, the reference ghost, the flown and reference paths, the MPC's
// predicted horizon, the surface (ground vehicle), and plots synchronized with the 3-D view.
//
// URL hash parameters (all optional): t=SECONDS (start there, paused), follow=1, speed=X,
// probe=T1,T2,... (for tests: the pose of every vehicle at each time, as JSON in
// <pre id="ommpc-probe">), pixels=1 (with probe: count the distinct colours rendered).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b',
  '#e377c2', '#7f7f7f', '#bcbd22'];
const SERIES_PALETTE = ['#d62728', '#2ca02c', '#1f77b4', '#9467bd', '#ff7f0e'];
const REF_COLOR = '#555b66';
const HORIZON_COLOR = '#ff8c00';

const CSS = `
html,body{margin:0;height:100%;overflow:hidden;font:13px/1.35 system-ui,-apple-system,"Segoe UI",
Roboto,"DejaVu Sans",sans-serif;color:#1d2430;background:#eef1f5}
#ommpc-app{display:grid;grid-template-columns:1fr 380px;grid-template-rows:1fr auto;height:100%}
#ommpc-view{position:relative;grid-row:1;grid-column:1;min-width:0;min-height:0}
#ommpc-view canvas{display:block;width:100%;height:100%}
#ommpc-plots{grid-row:1/3;grid-column:2;overflow-y:auto;background:#fff;border-left:1px solid #d5dae1;
padding:6px 8px;box-sizing:border-box}
#ommpc-plots canvas{display:block;width:100%;height:170px;margin:2px 0 6px;cursor:crosshair}
#ommpc-bar{grid-row:2;grid-column:1;display:flex;align-items:center;gap:10px;padding:6px 10px;
background:#fff;border-top:1px solid #d5dae1;flex-wrap:wrap}
#ommpc-bar button{font:inherit;min-width:74px;padding:3px 10px;cursor:pointer}
#ommpc-bar select{font:inherit}
#ommpc-slider{flex:1;min-width:160px}
#ommpc-time{font-variant-numeric:tabular-nums;min-width:150px}
#ommpc-title{position:absolute;left:10px;top:8px;background:rgba(255,255,255,.86);padding:6px 10px;
border-radius:6px;pointer-events:none;max-width:70%}
#ommpc-title b{font-size:15px}
#ommpc-legend{position:absolute;left:10px;bottom:8px;background:rgba(255,255,255,.86);padding:5px 9px;
border-radius:6px;pointer-events:none}
#ommpc-legend div{display:flex;align-items:center;gap:6px;white-space:nowrap}
#ommpc-legend i{display:inline-block;width:18px;height:0;border-top:3px solid}
#ommpc-error{position:absolute;inset:30% 10% auto 10%;background:#fff3f3;border:2px solid #c00;
color:#900;padding:16px;font-size:16px;border-radius:8px}
#ommpc-probe{display:none}
`;

function el(tag, attrs = {}, parent = null) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'text') e.textContent = v;
    else e.setAttribute(k, v);
  }
  if (parent) parent.appendChild(e);
  return e;
}

function hashParams() {
  const out = {};
  const h = window.location.hash.replace(/^#/, '');
  for (const part of h.split('&')) {
    if (!part) continue;
    const i = part.indexOf('=');
    const k = decodeURIComponent(i < 0 ? part : part.slice(0, i));
    out[k] = i < 0 ? '1' : decodeURIComponent(part.slice(i + 1));
  }
  return out;
}

// The sample interval of sorted times ts holding time: index i and weight a of ts[i + 1].
function locate(ts, time) {
  const n = ts.length;
  if (n === 0) return { i: 0, a: 0 };
  if (!(time > ts[0])) return { i: 0, a: 0 };
  if (time >= ts[n - 1]) return { i: n - 1, a: 0 };
  let lo = 0;
  let hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (ts[mid] <= time) lo = mid;
    else hi = mid;
  }
  const span = ts[hi] - ts[lo];
  return { i: lo, a: span > 0 ? (time - ts[lo]) / span : 0 };
}

// A track: times, positions (x, y, z per sample), quaternions (x, y, z, w per sample).
class Track {
  constructor(t, p, q) {
    this.t = t;
    this.p = p;
    this.q = q;
    this.qa = new THREE.Quaternion();
    this.qb = new THREE.Quaternion();
  }
  get length() { return this.t.length; }
  get end() { return this.t.length ? this.t[this.t.length - 1] : 0; }
  // Position (linear) and attitude (slerp) at time, written into pos and quat.
  poseAt(time, pos, quat) {
    const { i, a } = locate(this.t, time);
    const j = Math.min(i + 1, this.t.length - 1);
    const p = this.p;
    pos.set(p[3 * i] + a * (p[3 * j] - p[3 * i]), p[3 * i + 1] + a * (p[3 * j + 1] - p[3 * i + 1]),
      p[3 * i + 2] + a * (p[3 * j + 2] - p[3 * i + 2]));
    const q = this.q;
    this.qa.set(q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]);
    this.qb.set(q[4 * j], q[4 * j + 1], q[4 * j + 2], q[4 * j + 3]);
    quat.slerpQuaternions(this.qa, this.qb, a);
    return i;
  }
}

function niceStep(range, target) {
  const raw = range / Math.max(1, target);
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  const m = raw / p;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

function fmt(v, step) {
  const d = Math.max(0, Math.min(6, -Math.floor(Math.log10(step) + 1e-9)));
  return v.toFixed(d);
}

// One plot: its series against time, bounds as dashed lines, a cursor at the current time.
class Plot {
  constructor(parent, spec, vehicles, multi, onSeek) {
    this.spec = spec;
    this.vehicles = vehicles;
    this.multi = multi;
    this.canvas = el('canvas', {}, parent);
    this.canvas.addEventListener('pointerdown', (e) => this.seek(e, onSeek));
    this.canvas.addEventListener('pointermove', (e) => { if (e.buttons) this.seek(e, onSeek); });
    this.background = null;
  }

  seek(e, onSeek) {
    const r = this.canvas.getBoundingClientRect();
    const x = e.clientX - r.left;
    if (!this.frame) return;
    const { x0, x1, t0, t1 } = this.frame;
    onSeek(t0 + ((x - x0) / (x1 - x0)) * (t1 - t0));
  }

  layout(tEnd) {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(100, this.canvas.clientWidth);
    const h = Math.max(60, this.canvas.clientHeight);
    this.canvas.width = Math.round(w * dpr);
    this.canvas.height = Math.round(h * dpr);
    this.dpr = dpr;
    this.w = w;
    this.h = h;
    this.tEnd = tEnd;
    this.background = this.drawStatic();
  }

  seriesColor(s, k) {
    if (s.color) return s.color;
    return this.multi ? PALETTE[s.vehicle % PALETTE.length] : SERIES_PALETTE[k % SERIES_PALETTE.length];
  }

  drawStatic() {
    const { spec } = this;
    const off = document.createElement('canvas');
    off.width = this.canvas.width;
    off.height = this.canvas.height;
    const g = off.getContext('2d');
    g.scale(this.dpr, this.dpr);
    const w = this.w;
    const h = this.h;
    let lo = Infinity;
    let hi = -Infinity;
    for (const s of spec.series) {
      for (const v of s.y) {
        if (v !== null && Number.isFinite(v)) {
          if (v < lo) lo = v;
          if (v > hi) hi = v;
        }
      }
    }
    if (spec.bounds) {
      for (const b of spec.bounds) {
        if (b !== null && Number.isFinite(b)) {
          lo = Math.min(lo, b);
          hi = Math.max(hi, b);
        }
      }
    }
    if (spec.zero) lo = Math.min(lo, 0);
    if (!Number.isFinite(lo)) { lo = 0; hi = 1; }
    if (hi - lo < 1e-9) { hi = lo + 1; }
    const pad = 0.06 * (hi - lo);
    lo -= spec.zero && lo === 0 ? 0 : pad;
    hi += pad;
    const labels = [];
    spec.series.forEach((s, k) => { if (s.label) labels.push([s.label, this.seriesColor(s, k), s.dashed]); });
    if (spec.bounds) labels.push(['bound', '#c0392b', true]);
    const legend = labels.length > 1 || (labels.length === 1 && spec.bounds);
    const x0 = 52;
    const x1 = w - 10;
    const y0 = h - 24;
    const y1 = legend ? 38 : 24;
    const t0 = 0;
    const t1 = Math.max(this.tEnd, 1e-6);
    this.frame = { x0, x1, y0, y1, t0, t1, lo, hi };
    const X = (t) => x0 + ((t - t0) / (t1 - t0)) * (x1 - x0);
    const Y = (v) => y0 - ((v - lo) / (hi - lo)) * (y0 - y1);
    g.fillStyle = '#fff';
    g.fillRect(0, 0, w, h);
    g.font = '11px system-ui,sans-serif';
    g.textBaseline = 'middle';
    // grid and ticks
    g.strokeStyle = '#e3e7ed';
    g.fillStyle = '#4a5260';
    g.lineWidth = 1;
    const ys = niceStep(hi - lo, 4);
    g.textAlign = 'right';
    for (let v = Math.ceil(lo / ys) * ys; v <= hi + 1e-12; v += ys) {
      const y = Math.round(Y(v)) + 0.5;
      g.beginPath(); g.moveTo(x0, y); g.lineTo(x1, y); g.stroke();
      g.fillText(fmt(v, ys), x0 - 5, y);
    }
    const ts = niceStep(t1 - t0, 6);
    g.textAlign = 'center';
    g.textBaseline = 'top';
    for (let t = 0; t <= t1 + 1e-12; t += ts) {
      const x = Math.round(X(t)) + 0.5;
      g.beginPath(); g.moveTo(x, y0); g.lineTo(x, y1); g.stroke();
      if (x < x1 - 34) g.fillText(fmt(t, ts), x, y0 + 4); // the unit's place at the right end
    }
    g.textAlign = 'right';
    g.fillText('t (s)', x1, y0 + 4 - 0);
    g.strokeStyle = '#9aa3af';
    g.strokeRect(x0 + 0.5, y1 + 0.5, x1 - x0, y0 - y1);
    // bounds
    if (spec.bounds) {
      g.save();
      g.setLineDash([5, 4]);
      g.strokeStyle = '#c0392b';
      g.lineWidth = 1.2;
      for (const b of spec.bounds) {
        if (b === null || !Number.isFinite(b)) continue;
        const y = Y(b);
        g.beginPath(); g.moveTo(x0, y); g.lineTo(x1, y); g.stroke();
      }
      g.restore();
    }
    // series
    g.save();
    g.beginPath();
    g.rect(x0, y1, x1 - x0, y0 - y1);
    g.clip();
    spec.series.forEach((s, k) => {
      const t = this.vehicles[s.vehicle].t;
      g.strokeStyle = this.seriesColor(s, k);
      g.lineWidth = 1.4;
      if (s.dashed) g.setLineDash([4, 3]);
      else g.setLineDash([]);
      g.beginPath();
      let pen = false;
      for (let i = 0; i < s.y.length && i < t.length; ++i) {
        const v = s.y[i];
        if (v === null || !Number.isFinite(v)) { pen = false; continue; }
        const x = X(t[i]);
        const y = Y(v);
        if (pen) g.lineTo(x, y);
        else g.moveTo(x, y);
        pen = true;
      }
      g.stroke();
    });
    g.restore();
    // title and legend
    g.textBaseline = 'middle';
    g.textAlign = 'left';
    g.font = 'bold 12px system-ui,sans-serif';
    g.fillStyle = '#1d2430';
    const title = spec.unit ? `${spec.title} (${spec.unit})` : spec.title;
    g.fillText(title, 8, 10);
    g.font = '11px system-ui,sans-serif';
    if (legend) {
      let lx = x0;
      const ly = 26;
      for (const [label, color, dashed] of labels) {
        const tw = g.measureText(label).width;
        if (lx + 22 + tw > w) break;
        g.strokeStyle = color;
        g.lineWidth = 2;
        g.setLineDash(dashed ? [4, 3] : []);
        g.beginPath(); g.moveTo(lx, ly); g.lineTo(lx + 16, ly); g.stroke();
        g.fillStyle = '#1d2430';
        g.fillText(label, lx + 19, ly);
        lx += 28 + tw;
      }
      g.setLineDash([]);
    }
    return off;
  }

  draw(time) {
    if (!this.background) return;
    const g = this.canvas.getContext('2d');
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.drawImage(this.background, 0, 0);
    g.scale(this.dpr, this.dpr);
    const { x0, x1, y0, y1, t0, t1 } = this.frame;
    const x = x0 + ((Math.min(Math.max(time, t0), t1) - t0) / (t1 - t0)) * (x1 - x0);
    g.strokeStyle = '#111';
    g.lineWidth = 1.2;
    g.beginPath(); g.moveTo(x, y1); g.lineTo(x, y0); g.stroke();
  }
}

// ---- vehicle models (unit size: about 1 across; scaled to the scene)

function quadrotorModel(color, ghost) {
  const g = new THREE.Group();
  const mat = ghost
    ? new THREE.MeshBasicMaterial({ color: 0x8a94a6, transparent: true, opacity: 0.28, depthWrite: false })
    : new THREE.MeshStandardMaterial({ color, roughness: 0.55, metalness: 0.1 });
  // the front arms (body x) in a light tint of the vehicle's colour: the heading at a glance
  const front = ghost ? mat : new THREE.MeshStandardMaterial({
    color: new THREE.Color(color).lerp(new THREE.Color(0xffffff), 0.6), roughness: 0.5 });
  const rotorMat = ghost ? mat : new THREE.MeshStandardMaterial({ color: 0x30343b, transparent: true,
    opacity: 0.55, roughness: 0.4 });
  g.add(new THREE.Mesh(new THREE.BoxGeometry(0.28, 0.2, 0.1), mat));
  const armGeo = new THREE.BoxGeometry(0.72, 0.05, 0.04);
  const rotorGeo = new THREE.CylinderGeometry(0.2, 0.2, 0.02, 28);
  rotorGeo.rotateX(Math.PI / 2); // the disc in the body x-y plane
  for (let k = 0; k < 4; ++k) {
    const ang = Math.PI / 4 + (k * Math.PI) / 2; // X frame: arms at ±45°, ±135°
    const frontArm = Math.cos(ang) > 0;
    const arm = new THREE.Mesh(armGeo, frontArm ? front : mat);
    arm.position.set(0.18 * Math.cos(ang), 0.18 * Math.sin(ang), 0);
    arm.rotation.z = ang;
    g.add(arm);
    const rotor = new THREE.Mesh(rotorGeo, rotorMat);
    rotor.position.set(0.36 * Math.cos(ang), 0.36 * Math.sin(ang), 0.04);
    g.add(rotor);
  }
  return g;
}

function carModel(color, ghost) {
  const g = new THREE.Group();
  const mat = ghost
    ? new THREE.MeshBasicMaterial({ color: 0x8a94a6, transparent: true, opacity: 0.3, depthWrite: false })
    : new THREE.MeshStandardMaterial({ color, roughness: 0.5 });
  const body = new THREE.Mesh(new THREE.BoxGeometry(1.0, 0.55, 0.22), mat);
  body.position.z = 0.2;
  g.add(body);
  const cab = new THREE.Mesh(new THREE.BoxGeometry(0.45, 0.45, 0.18),
    ghost ? mat : new THREE.MeshStandardMaterial({ color: 0xdfe6ee, roughness: 0.3 }));
  cab.position.set(-0.08, 0, 0.4);
  g.add(cab);
  const nose = new THREE.Mesh(new THREE.BoxGeometry(0.08, 0.5, 0.06),
    ghost ? mat : new THREE.MeshStandardMaterial({ color: 0xe03030 }));
  nose.position.set(0.5, 0, 0.28);
  g.add(nose);
  const wheelGeo = new THREE.CylinderGeometry(0.13, 0.13, 0.1, 20);
  const wheelMat = ghost ? mat : new THREE.MeshStandardMaterial({ color: 0x22252a, roughness: 0.8 });
  for (const [x, y] of [[0.33, 0.3], [0.33, -0.3], [-0.33, 0.3], [-0.33, -0.3]]) {
    const w = new THREE.Mesh(wheelGeo, wheelMat);
    w.position.set(x, y, 0.13);
    g.add(w);
  }
  return g;
}

function lineFrom(flat, color, opts = {}) {
  const geo = new THREE.BufferGeometry();
  geo.setAttribute('position', new THREE.Float32BufferAttribute(flat, 3));
  const mat = opts.dashed
    ? new THREE.LineDashedMaterial({ color, dashSize: opts.dash, gapSize: opts.dash * 0.6,
      transparent: true, opacity: opts.opacity ?? 1 })
    : new THREE.LineBasicMaterial({ color, transparent: (opts.opacity ?? 1) < 1,
      opacity: opts.opacity ?? 1 });
  const line = new THREE.Line(geo, mat);
  if (opts.dashed) line.computeLineDistances();
  return line;
}

function surfaceMesh(s) {
  const { nx, ny, x0, y0, dx, dy, z } = s;
  const pos = new Float32Array(nx * ny * 3);
  const col = new Float32Array(nx * ny * 3);
  let zmin = Infinity;
  let zmax = -Infinity;
  for (const v of z) if (v !== null) { zmin = Math.min(zmin, v); zmax = Math.max(zmax, v); }
  if (!Number.isFinite(zmin)) { zmin = 0; zmax = 1; }
  const span = Math.max(zmax - zmin, 1e-6);
  const lowC = new THREE.Color(0x5f8f5a);
  const highC = new THREE.Color(0xc9b98a);
  const c = new THREE.Color();
  for (let j = 0; j < ny; ++j) {
    for (let i = 0; i < nx; ++i) {
      const k = j * nx + i;
      const h = z[k] === null ? zmin : z[k];
      pos.set([x0 + i * dx, y0 + j * dy, h], 3 * k);
      c.copy(lowC).lerp(highC, (h - zmin) / span);
      col.set([c.r, c.g, c.b], 3 * k);
    }
  }
  const idx = [];
  for (let j = 0; j + 1 < ny; ++j) {
    for (let i = 0; i + 1 < nx; ++i) {
      const a = j * nx + i;
      const b = a + 1;
      const cc = a + nx;
      const d = cc + 1;
      if (z[a] === null || z[b] === null || z[cc] === null || z[d] === null) continue;
      idx.push(a, b, d, a, d, cc);
    }
  }
  const geo = new THREE.BufferGeometry();
  geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  geo.setAttribute('color', new THREE.BufferAttribute(col, 3));
  geo.setIndex(idx);
  geo.computeVertexNormals();
  const mesh = new THREE.Mesh(geo, new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.9,
    side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 }));
  const wire = new THREE.LineSegments(new THREE.WireframeGeometry(geo),
    new THREE.LineBasicMaterial({ color: 0x3d5a3a, transparent: true, opacity: 0.18 }));
  const grp = new THREE.Group();
  grp.add(mesh);
  grp.add(wire);
  return grp;
}

// ---- the page

function start() {
  const style = document.createElement('style');
  style.textContent = CSS;
  document.head.appendChild(style);
  const params = hashParams();
  const probeOut = el('pre', { id: 'ommpc-probe' }, document.body);
  const app = el('div', { id: 'ommpc-app' }, document.body);
  const view = el('div', { id: 'ommpc-view' }, app);

  let data;
  try {
    data = JSON.parse(document.getElementById('ommpc-data').textContent);
  } catch (e) {
    fail(view, probeOut, `the replay data cannot be read: ${e.message}`);
    return;
  }
  const ugv = data.kind === 'ugv';
  const multi = data.vehicles.length > 1;
  const vehicles = data.vehicles.map((v, k) => ({
    ...v,
    color: v.color || PALETTE[k % PALETTE.length],
    track: new Track(v.t, v.p, v.q),
  }));
  const ref = data.reference ? new Track(data.reference.t, data.reference.p, data.reference.q) : null;
  const tEnd = Math.max(...vehicles.map((v) => v.track.end), ref ? ref.end : 0);

  let renderer;
  try {
    const canvas = el('canvas', {}, view);
    renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    if (!renderer.getContext()) throw new Error('no WebGL context');
  } catch (e) {
    fail(view, probeOut, `WebGL is not available in this browser, so the 3-D replay cannot be shown (${e.message || e}).`);
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);

  // ---- scene extent and scale
  const box = new THREE.Box3();
  const tmp = new THREE.Vector3();
  const extend = (flat) => { for (let i = 0; i + 2 < flat.length; i += 3) box.expandByPoint(tmp.set(flat[i], flat[i + 1], flat[i + 2])); };
  for (const v of vehicles) extend(v.p);
  if (ref) extend(ref.p);
  if (box.isEmpty()) box.expandByPoint(tmp.set(0, 0, 0));
  const size = box.getSize(new THREE.Vector3());
  const center = box.getCenter(new THREE.Vector3());
  const extent = Math.max(size.x, size.y, size.z, 1);
  const vscale = ugv ? Math.min(Math.max(extent * 0.05, 0.5), 4) : Math.min(Math.max(extent * 0.075, 0.3), 1.5);

  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf3f5f8);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(0.4, -0.6, 1).multiplyScalar(extent * 3);
  scene.add(sun);

  if (ugv && data.surface) {
    scene.add(surfaceMesh(data.surface));
  } else {
    const gsize = Math.ceil((Math.max(size.x, size.y) + 2) / 1) * 1.2;
    const grid = new THREE.GridHelper(gsize, Math.max(4, Math.round(gsize)), 0xaab2bd, 0xd3d8df);
    grid.rotation.x = Math.PI / 2; // the x-y plane (z up)
    grid.position.set(center.x, center.y, Math.min(0, box.min.z));
    scene.add(grid);
  }
  const axes = new THREE.AxesHelper(vscale * 1.5);
  axes.position.set(box.min.x, box.min.y, ugv ? box.min.z : Math.min(0, box.min.z));
  scene.add(axes);

  // ---- paths
  const dash = extent * 0.012;
  if (ref) scene.add(lineFrom(ref.p, REF_COLOR, { dashed: true, dash, opacity: 0.9 }));
  const lift = ugv ? 0.03 * vscale : 0;
  for (const v of vehicles) {
    const flat = lift ? v.p.map((x, i) => (i % 3 === 2 ? x + lift : x)) : v.p;
    v.pathFaint = lineFrom(flat, v.color, { opacity: 0.22 });
    v.pathDone = lineFrom(flat, v.color, {});
    v.pathDone.geometry.setDrawRange(0, 0);
    scene.add(v.pathFaint);
    scene.add(v.pathDone);
  }

  // ---- vehicles, ghost, thrust axis, horizon
  const makeModel = ugv ? carModel : quadrotorModel;
  for (const v of vehicles) {
    v.obj = makeModel(v.color, false);
    v.obj.scale.setScalar(vscale);
    scene.add(v.obj);
    if (!ugv) {
      v.arrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), vscale, 0x0b7a3e,
        0.22 * vscale, 0.12 * vscale);
      scene.add(v.arrow);
    }
    if (v.pred) {
      let n = 0;
      for (const f of v.pred) n = Math.max(n, f ? f.length / 3 : 0);
      if (n > 0) {
        const geo = new THREE.BufferGeometry();
        geo.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * n), 3));
        v.horizon = new THREE.Line(geo, new THREE.LineBasicMaterial({ color: multi ? v.color : HORIZON_COLOR }));
        v.horizonPts = new THREE.Points(geo, new THREE.PointsMaterial({ color: multi ? v.color : HORIZON_COLOR,
          size: Math.max(3, 5 * (window.devicePixelRatio || 1)), sizeAttenuation: false }));
        scene.add(v.horizon);
        scene.add(v.horizonPts);
      }
    }
  }
  let ghost = null;
  if (ref) {
    ghost = makeModel(0x888888, true);
    ghost.scale.setScalar(vscale);
    scene.add(ghost);
  }

  // ---- camera
  const camera = new THREE.PerspectiveCamera(45, 1, extent * 0.002, extent * 100);
  camera.up.set(0, 0, 1);
  camera.position.copy(center).add(new THREE.Vector3(0.75, -1.35, 0.85).multiplyScalar(extent * 0.95));
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(center);
  controls.enableDamping = true;
  controls.update();

  // ---- overlay: title, legend
  const title = el('div', { id: 'ommpc-title' }, view);
  el('b', { text: data.title || 'ommpc replay' }, title);
  if (data.subtitle) { el('br', {}, title); el('span', { text: data.subtitle }, title); }
  const legend = el('div', { id: 'ommpc-legend' }, view);
  const legendRow = (color, label, dashed) => {
    const r = el('div', {}, legend);
    const i = el('i', {}, r);
    i.style.borderTopColor = color;
    if (dashed) i.style.borderTopStyle = 'dashed';
    el('span', { text: label }, r);
  };
  for (const v of vehicles) legendRow(v.color, multi ? v.name : `${v.name} (flown)`);
  if (ref) legendRow(REF_COLOR, 'reference (path, ghost)', true);
  if (vehicles.some((v) => v.horizon)) legendRow(multi ? '#777' : HORIZON_COLOR, 'MPC predicted horizon');
  if (!ugv) legendRow('#0b7a3e', 'thrust axis (length ∝ a_T)');

  // ---- controls bar
  const bar = el('div', { id: 'ommpc-bar' }, app);
  const play = el('button', { id: 'ommpc-play', text: '▶ Play' }, bar);
  const speedSel = el('select', { id: 'ommpc-speed', title: 'playback speed' }, bar);
  for (const s of [0.1, 0.25, 0.5, 1, 2, 4, 8]) el('option', { value: String(s), text: `${s}×` }, speedSel);
  speedSel.value = params.speed && [...speedSel.options].some((o) => o.value === params.speed) ? params.speed : '1';
  const slider = el('input', { id: 'ommpc-slider', type: 'range', min: '0', max: String(tEnd),
    step: String(data.period || 0.01), value: '0' }, bar);
  const timeLabel = el('span', { id: 'ommpc-time' }, bar);
  const followLabel = el('label', {}, bar);
  const follow = el('input', { id: 'ommpc-follow', type: 'checkbox' }, followLabel);
  followLabel.appendChild(document.createTextNode(' follow '));
  let followSel = null;
  if (multi) {
    followSel = el('select', { id: 'ommpc-follow-which' }, bar);
    vehicles.forEach((v, k) => el('option', { value: String(k), text: v.name }, followSel));
  }

  // ---- plots
  const plotsDiv = el('div', { id: 'ommpc-plots' }, app);
  let time = 0;
  let playing = false;
  const seek = (t) => { setTime(t); };
  const plots = (data.plots || []).map((spec) => new Plot(plotsDiv, spec, vehicles, multi, seek));

  // ---- state update
  const pos = new THREE.Vector3();
  const quat = new THREE.Quaternion();
  const zAxis = new THREE.Vector3();
  const lastFollow = new THREE.Vector3();
  let following = false;

  function followed() { return vehicles[followSel ? Number(followSel.value) : 0]; }

  function update() {
    for (const v of vehicles) {
      const i = v.track.poseAt(time, v.obj.position, v.obj.quaternion);
      v.obj.position.z += lift;
      const { a } = locate(v.t, time);
      const shown = Math.min(v.t.length, i + 1 + (a > 0 ? 1 : 0));
      v.pathDone.geometry.setDrawRange(0, shown);
      if (v.arrow) {
        zAxis.set(0, 0, 1).applyQuaternion(v.obj.quaternion);
        v.arrow.position.copy(v.obj.position);
        v.arrow.setDirection(zAxis);
        const g = data.gravity || 9.81;
        const thrust = v.thrust ? v.thrust[i] : g;
        const len = Math.max(0.15, Math.min(2.5, thrust / g)) * vscale * 0.8;
        v.arrow.setLength(len, 0.22 * vscale, 0.12 * vscale);
      }
      if (v.horizon) {
        const f = v.pred[Math.min(i, v.pred.length - 1)] || [];
        const attr = v.horizon.geometry.getAttribute('position');
        const n = f.length / 3;
        for (let k = 0; k < n; ++k) attr.setXYZ(k, f[3 * k], f[3 * k + 1], f[3 * k + 2] + lift);
        attr.needsUpdate = true;
        v.horizon.geometry.setDrawRange(0, n);
        v.horizon.geometry.computeBoundingSphere();
      }
    }
    if (ghost) {
      ref.poseAt(time, ghost.position, ghost.quaternion);
      ghost.position.z += lift;
    }
    if (following) {
      pos.copy(followed().obj.position).sub(lastFollow);
      camera.position.add(pos);
      controls.target.add(pos);
      lastFollow.copy(followed().obj.position);
    }
    slider.value = String(time);
    timeLabel.textContent = `t = ${time.toFixed(2)} s / ${tEnd.toFixed(2)} s`;
  }

  function setTime(t) {
    time = Math.min(Math.max(Number.isFinite(t) ? t : 0, 0), tEnd);
    update();
  }

  function setFollow(on) {
    following = on;
    follow.checked = on;
    if (on) {
      const p = followed().obj.position;
      const d = camera.position.clone().sub(controls.target);
      d.setLength(Math.min(d.length(), vscale * 6));
      controls.target.copy(p);
      camera.position.copy(p).add(d);
      lastFollow.copy(p);
    }
  }

  function resize() {
    const w = Math.max(1, view.clientWidth);
    const h = Math.max(1, view.clientHeight);
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    const ph = Math.max(150, Math.floor((plotsDiv.clientHeight - 14) / Math.max(1, plots.length)) - 8);
    for (const p of plots) {
      p.canvas.style.height = `${ph}px`;
      p.layout(tEnd);
    }
  }

  function render() {
    controls.update();
    renderer.render(scene, camera);
    for (const p of plots) p.draw(time);
  }

  play.addEventListener('click', () => {
    playing = !playing;
    if (playing && time >= tEnd) setTime(0);
    play.textContent = playing ? '❚❚ Pause' : '▶ Play';
  });
  slider.addEventListener('input', () => setTime(Number(slider.value)));
  follow.addEventListener('change', () => setFollow(follow.checked));
  if (followSel) followSel.addEventListener('change', () => setFollow(follow.checked));
  window.addEventListener('resize', () => { resize(); render(); });
  window.addEventListener('keydown', (e) => {
    if (e.target && e.target.tagName === 'SELECT') return;
    if (e.code === 'Space') { e.preventDefault(); play.click(); }
  });

  resize();
  if (params.follow === '1') { setTime(0); setFollow(true); }

  // ---- the probe (tests): poses at the given times, then the start time
  if (params.probe !== undefined) {
    const result = {
      kind: data.kind,
      frames: vehicles.map((v) => v.t.length),
      rows: vehicles.map((v) => v.rows),
      names: vehicles.map((v) => v.name),
      tEnd,
      probes: [],
    };
    for (const s of params.probe.split(',')) {
      const t = Number(s);
      setTime(t);
      result.probes.push({
        t,
        vehicles: vehicles.map((v) => ({
          p: [v.obj.position.x, v.obj.position.y, v.obj.position.z - lift],
          q: [v.obj.quaternion.w, v.obj.quaternion.x, v.obj.quaternion.y, v.obj.quaternion.z],
        })),
      });
    }
    setTime(params.t !== undefined ? Number(params.t) : time);
    if (params.follow === '1') setFollow(true);
    render();
    if (params.pixels === '1') result.distinctColours = distinctColours(renderer);
    result.webgl = true;
    probeOut.textContent = JSON.stringify(result);
  } else {
    setTime(params.t !== undefined ? Number(params.t) : 0);
    if (params.follow === '1') setFollow(true);
  }

  let last = performance.now();
  function loop(now) {
    const dt = Math.min(0.1, (now - last) / 1000);
    last = now;
    if (playing) {
      setTime(time + dt * Number(speedSel.value));
      if (time >= tEnd) {
        playing = false;
        play.textContent = '▶ Play';
      }
    } else if (following) {
      update();
    }
    render();
    requestAnimationFrame(loop);
  }
  render();
  requestAnimationFrame(loop);
}

// Distinct colours (quantized to 5 bits per channel) in a grid of samples of the 3-D view.
function distinctColours(renderer) {
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth;
  const h = gl.drawingBufferHeight;
  const px = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const seen = new Set();
  for (let i = 0; i < px.length; i += 4 * 7) seen.add(((px[i] >> 3) << 10) | ((px[i + 1] >> 3) << 5) | (px[i + 2] >> 3));
  return seen.size;
}

function fail(view, probeOut, message) {
  el('div', { id: 'ommpc-error', text: message }, view);
  probeOut.textContent = JSON.stringify({ error: message });
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
