// scene3d.js: what does not move: ground or terrain with a grid drawn on it, obstacles,
// the leader's route and waypoints, the disperse point, each UAV's target area with its
// orbit circle. Built once; everything is in the scene frame (frames.js: origin_m subtracted).
import * as THREE from 'three';
import { Markers } from './markers.js';
import { terrainHeight } from './data.js';

// above this many target areas, orbits are drawn as ring markers
const MANY_TARGETS = 150;

// a "nice" step (1, 2 or 5 x 10^n) near x
export function niceStep(x) {
  const p = Math.pow(10, Math.floor(Math.log10(x)));
  const m = x / p;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

// bounds of everything that flies or is aimed at, over the whole run (scene frame)
export function runBounds(run) {
  const b = new THREE.Box3();
  const P = run.pos;
  let x0 = Infinity, y0 = Infinity, z0 = Infinity, x1 = -Infinity, y1 = -Infinity, z1 = -Infinity;
  for (let j = 0; j < P.length; j += 3) {
    const x = P[j], y = P[j + 1], z = P[j + 2];
    if (x < x0) x0 = x; if (x > x1) x1 = x;
    if (y < y0) y0 = y; if (y > y1) y1 = y;
    if (z < z0) z0 = z; if (z > z1) z1 = z;
  }
  b.set(new THREE.Vector3(x0, y0, z0), new THREE.Vector3(x1, y1, z1));
  const o = run.origin;
  for (const w of run.waypoints) b.expandByPoint(new THREE.Vector3(w[0] - o[0], w[1] - o[1], w[2] - o[2]));
  for (const u of run.scene.uavs || []) {
    if (Array.isArray(u.target_m)) {
      const r = run.mission.loiter_radius_m;
      b.expandByPoint(new THREE.Vector3(u.target_m[0] - o[0] - r, u.target_m[1] - o[1] - r, u.target_m[2] - o[2]));
      b.expandByPoint(new THREE.Vector3(u.target_m[0] - o[0] + r, u.target_m[1] - o[1] + r, u.target_m[2] - o[2]));
    }
  }
  return b;
}

// hypsometric colours, low to high (t in [0, 1])
const HYPSO = [
  [0.0, [0.15, 0.30, 0.20]],
  [0.3, [0.30, 0.42, 0.24]],
  [0.55, [0.52, 0.48, 0.30]],
  [0.8, [0.50, 0.38, 0.28]],
  [1.0, [0.80, 0.78, 0.76]],
];
function hypso(t, out, o) {
  t = Math.min(Math.max(t, 0), 1);
  let s = 1;
  while (s < HYPSO.length - 1 && HYPSO[s][0] < t) s++;
  const [ta, ca] = HYPSO[s - 1];
  const [tb, cb] = HYPSO[s];
  const f = (t - ta) / (tb - ta || 1);
  for (let c = 0; c < 3; c++) out[o + c] = ca[c] + (cb[c] - ca[c]) * f;
}

// ground and terrain: unlit vertex colours (the sun is baked in per vertex) and the grid as
// lines draped on top. A per-pixel grid shader looked the same but cost a software
// rasteriser (SwiftShader) ~10 ms a frame in fill; this costs a few hundred line segments.
const SUN = new THREE.Vector3(-0.45, -0.35, 0.82).normalize();

function groundMaterial() {
  // pushed back a little in depth so the draped grid lines win the depth test
  return new THREE.MeshBasicMaterial({ vertexColors: true, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 2 });
}

// display colour (sRGB, 0..1) -> the linear value three.js expects in a colour attribute
function setColor(out, o, rgb, shade = 1) {
  const c = new THREE.Color().setRGB(rgb[0] * shade, rgb[1] * shade, rgb[2] * shade, THREE.SRGBColorSpace);
  out[o] = c.r; out[o + 1] = c.g; out[o + 2] = c.b;
}

function flatGround(x0, y0, x1, y1, z, color, material) {
  const g = new THREE.PlaneGeometry(x1 - x0, y1 - y0, 1, 1); // in the xy plane, normal +z
  g.translate((x0 + x1) / 2, (y0 + y1) / 2, z);
  const n = g.attributes.position.count;
  const col = new Float32Array(n * 3);
  for (let v = 0; v < n; v++) setColor(col, v * 3, color);
  g.setAttribute('color', new THREE.BufferAttribute(col, 3));
  return new THREE.Mesh(g, material);
}

// grid lines every `step` m (brighter every 5th) over [x0, x1] x [y0, y1], at height z(x, y)
function gridLines(x0, y0, x1, y1, step, z, segments) {
  const minor = [], major = [];
  const add = (list, ax, a, b0, b1) => {
    for (let s = 0; s < segments; s++) {
      const u0 = b0 + ((b1 - b0) * s) / segments, u1 = b0 + ((b1 - b0) * (s + 1)) / segments;
      if (ax === 0) list.push(a, u0, z(a, u0), a, u1, z(a, u1));
      else list.push(u0, a, z(u0, a), u1, a, z(u1, a));
    }
  };
  for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) add(Math.round(x / step) % 5 ? minor : major, 0, x, y0, y1);
  for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) add(Math.round(y / step) % 5 ? minor : major, 1, y, x0, x1);
  const group = new THREE.Group();
  for (const [list, color, opacity] of [[minor, 0x8ca0b8, 0.3], [major, 0xb4c8e0, 0.5]]) {
    if (!list.length) continue;
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(list, 3));
    group.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color, transparent: true, opacity, depthWrite: false })));
  }
  return group;
}

// the heightmap as a mesh of at most maxCells x maxCells cells (every s-th sample; the
// full grid stays in run.heights for height look-ups)
function terrainMesh(run, material, maxCells) {
  const tr = run.terrain;
  const h = run.heights, o = run.origin;
  const pick = (n) => {
    const s = Math.max(1, Math.ceil((n - 1) / maxCells));
    const out = [];
    for (let i = 0; i < n - 1; i += s) out.push(i);
    out.push(n - 1);
    return out;
  };
  const cols = pick(tr.nx), rows = pick(tr.ny);
  const W = cols.length, H = rows.length;
  let lo = Infinity, hi = -Infinity;
  for (let j = 0; j < h.length; j++) { lo = Math.min(lo, h[j]); hi = Math.max(hi, h[j]); }
  const pos = new Float32Array(W * H * 3);
  const col = new Float32Array(W * H * 3);
  for (let j = 0; j < H; j++) {
    for (let i = 0; i < W; i++) {
      const v = j * W + i;
      const src = rows[j] * tr.nx + cols[i]; // row 0 is the south edge (contract)
      pos[v * 3] = tr.origin_m[0] + (cols[i] * tr.size_m[0]) / (tr.nx - 1) - o[0];
      pos[v * 3 + 1] = tr.origin_m[1] + (rows[j] * tr.size_m[1]) / (tr.ny - 1) - o[1];
      pos[v * 3 + 2] = h[src] - o[2];
      hypso((h[src] - lo) / (hi - lo || 1), col, v * 3);
    }
  }
  const cols_ = cols, rows_ = rows;
  // two triangles a cell, split along the same diagonal as Bullet's heightfield
  const idx = new Uint32Array((W - 1) * (H - 1) * 6);
  let n = 0;
  for (let j = 0; j < H - 1; j++) {
    for (let i = 0; i < W - 1; i++) {
      const a = j * W + i, b = a + 1, c = a + W, d = c + 1;
      idx[n++] = a; idx[n++] = b; idx[n++] = d;
      idx[n++] = a; idx[n++] = d; idx[n++] = c;
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('color', new THREE.BufferAttribute(col, 3));
  g.setIndex(new THREE.BufferAttribute(idx, 1));
  g.computeVertexNormals();
  // bake the sun into the colours, then convert them for three.js (they were sRGB)
  const nrm = g.attributes.normal.array;
  for (let v = 0; v < W * H; v++) {
    const light = 0.55 + 0.5 * Math.max(nrm[v * 3] * SUN.x + nrm[v * 3 + 1] * SUN.y + nrm[v * 3 + 2] * SUN.z, 0);
    setColor(col, v * 3, [col[v * 3], col[v * 3 + 1], col[v * 3 + 2]], light);
  }
  g.deleteAttribute('normal');
  return { mesh: new THREE.Mesh(g, material), lo, hi, cols: cols_, rows: rows_ };
}

// circles (as line segments) centred at `centres` (scene frame) with radius r, per-circle colour
function circles(list, segs) {
  const pos = new Float32Array(list.length * segs * 6);
  const col = new Float32Array(list.length * segs * 6);
  let n = 0;
  for (const { c, r, color } of list) {
    for (let s = 0; s < segs; s++) {
      const a0 = (s / segs) * 2 * Math.PI, a1 = ((s + 1) / segs) * 2 * Math.PI;
      pos.set([c[0] + r * Math.cos(a0), c[1] + r * Math.sin(a0), c[2], c[0] + r * Math.cos(a1), c[1] + r * Math.sin(a1), c[2]], n * 6);
      col.set([...color, ...color], n * 6);
      n++;
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('color', new THREE.BufferAttribute(col, 3));
  return g;
}

export function buildStatic(run, { maxTerrainCells = 96 } = {}) {
  const root = new THREE.Group();
  const layers = { route: new THREE.Group(), targets: new THREE.Group() };
  const labels = []; // {text, pos: [x,y,z] scene frame, cls}
  const bounds = runBounds(run);
  const o = run.origin;
  const size = bounds.getSize(new THREE.Vector3());
  const extent = Math.max(size.x, size.y, 1000);
  const step = niceStep(extent / 14);

  // ground: the heightmap (alone: outside it there is no terrain) or a flat plain, each
  // with the grid draped on it
  const material = groundMaterial();
  let groundZ; // scene frame
  const pad = Math.max(extent * 0.6, 3000);
  const lift = Math.max(extent / 4000, 1); // grid lines this far above the ground
  if (run.terrain.kind === 'heightmap') {
    const t = terrainMesh(run, material, maxTerrainCells);
    root.add(t.mesh);
    groundZ = t.lo - o[2];
    const tr = run.terrain;
    const x0 = tr.origin_m[0] - o[0], y0 = tr.origin_m[1] - o[1];
    bounds.expandByPoint(new THREE.Vector3(x0, y0, t.lo - o[2]));
    bounds.expandByPoint(new THREE.Vector3(x0 + tr.size_m[0], y0 + tr.size_m[1], t.hi - o[2]));
    const zAt = (x, y) => (terrainHeight(run, x + o[0], y + o[1]) ?? t.lo) - o[2] + lift;
    root.add(gridLines(x0, y0, x0 + tr.size_m[0], y0 + tr.size_m[1], step, zAt, Math.max(t.cols.length, t.rows.length) - 1));
  } else {
    groundZ = (run.terrain.ground_z_m ?? 0) - o[2];
    const [x0, y0, x1, y1] = [bounds.min.x - pad, bounds.min.y - pad, bounds.max.x + pad, bounds.max.y + pad];
    root.add(flatGround(x0, y0, x1, y1, groundZ, [0.12, 0.15, 0.18], material));
    root.add(gridLines(x0, y0, x1, y1, step, () => groundZ + lift, 1));
  }

  // obstacles: translucent solids with their edges drawn
  const obsMat = new THREE.MeshLambertMaterial({ color: 0xb98a6a, transparent: true, opacity: 0.82 });
  const edgeMat = new THREE.LineBasicMaterial({ color: 0xf0c8a8, transparent: true, opacity: 0.55 });
  for (const ob of run.obstacles) {
    let g;
    const c = ob.center_m || [0, 0, 0];
    if (ob.type === 'sphere') {
      g = new THREE.SphereGeometry(ob.radius_m, 32, 16);
      g.translate(c[0] - o[0], c[1] - o[1], c[2] - o[2]);
    } else if (ob.type === 'box') {
      const h = ob.half_extents_m;
      g = new THREE.BoxGeometry(2 * h[0], 2 * h[1], 2 * h[2]);
      g.translate(c[0] - o[0], c[1] - o[1], c[2] - o[2]);
    } else if (ob.type === 'cylinder') {
      g = new THREE.CylinderGeometry(ob.radius_m, ob.radius_m, ob.z_max_m - ob.z_min_m, 32);
      g.rotateX(Math.PI / 2); // three's cylinder runs along y; ours is vertical (z)
      g.translate(c[0] - o[0], c[1] - o[1], (ob.z_min_m + ob.z_max_m) / 2 - o[2]);
    } else {
      continue;
    }
    root.add(new THREE.Mesh(g, obsMat));
    root.add(new THREE.LineSegments(new THREE.EdgesGeometry(g, 25), edgeMat));
    bounds.expandByPoint(new THREE.Vector3(c[0] - o[0], c[1] - o[1], (ob.z_max_m ?? c[2]) - o[2]));
  }

  // the leader's route: start, waypoints (with capture circles), disperse point
  const wps = run.waypoints.map((w) => [w[0] - o[0], w[1] - o[1], w[2] - o[2]]);
  if (wps.length) {
    const lead = run.roles.indexOf('leader');
    const start = lead >= 0 ? [run.pos[lead * 3], run.pos[lead * 3 + 1], run.pos[lead * 3 + 2]] : wps[0];
    const pts = [start, ...wps].map((p) => new THREE.Vector3(...p));
    const route = new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), new THREE.LineDashedMaterial({ color: 0xc9d1d9, dashSize: step / 8, gapSize: step / 12, transparent: true, opacity: 0.6 }));
    route.computeLineDistances();
    layers.route.add(route);
    const cap = circles(wps.map((c) => ({ c, r: run.mission.waypoint_radius_m, color: [0.8, 0.84, 0.88] })), 48);
    layers.route.add(new THREE.LineSegments(cap, new THREE.LineBasicMaterial({ vertexColors: true, transparent: true, opacity: 0.7 })));
    const dia = new THREE.OctahedronGeometry(1, 0);
    const wpMesh = new THREE.InstancedMesh(dia, new THREE.MeshBasicMaterial({ color: 0xe6edf3, wireframe: true }), wps.length);
    wpMesh.userData.minPx = 10;
    wpMesh.userData.centres = wps;
    wpMesh.userData.worldSize = run.mission.waypoint_radius_m * 0.3;
    layers.route.add(wpMesh);
    wps.forEach((p, k) => labels.push({ text: `WP${k}`, pos: [p[0], p[1], p[2]], cls: 'wp', dy: -14 }));
  }
  const dp = run.scene.disperse_point_m;
  if (Array.isArray(dp)) {
    const s = run.mission.waypoint_radius_m;
    const sq = [[-s, -s], [s, -s], [s, s], [-s, s], [-s, -s]].map(([dx, dy]) => new THREE.Vector3(dp[0] - o[0] + dx, dp[1] - o[1] + dy, dp[2] - o[2]));
    layers.route.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(sq), new THREE.LineBasicMaterial({ color: 0xffd166 })));
    labels.push({ text: 'disperse', pos: [dp[0] - o[0], dp[1] - o[1], dp[2] - o[2]], cls: 'wp', dy: 14 });
  }

  // target areas: orbit circle (loiter radius) and arrival circle, in each UAV's colour
  const tlist = [];
  const alist = [];
  (run.scene.uavs || []).forEach((u, i) => {
    if (!Array.isArray(u.target_m)) return;
    const c = [u.target_m[0] - o[0], u.target_m[1] - o[1], u.target_m[2] - o[2]];
    const color = new THREE.Color(run.colors[i] || '#cccccc').toArray();
    tlist.push({ c, r: run.mission.loiter_radius_m, color });
    alist.push({ c, r: run.mission.arrival_radius_m, color: color.map((v) => v * 0.6) });
  });
  if (tlist.length > MANY_TARGETS) {
    // many UAVs: each orbit as a ring marker of the loiter radius facing the camera (one
    // point each) rather than 64 line segments each, which software WebGL cannot afford
    const m = new Markers(tlist.length, (j) => new THREE.Color().setRGB(...tlist[j].color), { style: 4, minPx: 4, opacity: 0.55 });
    tlist.forEach((t, j) => m.set(j, t.c[0], t.c[1], t.c[2], t.r));
    m.commitOnDraw = true;
    layers.targets.add(m.points);
    layers.targets.userData.markers = m;
  } else if (tlist.length) {
    layers.targets.add(new THREE.LineSegments(circles(tlist, 64), new THREE.LineBasicMaterial({ vertexColors: true, transparent: true, opacity: 0.8 })));
    layers.targets.add(new THREE.LineSegments(circles(alist, 64), new THREE.LineBasicMaterial({ vertexColors: true, transparent: true, opacity: 0.45 })));
  }
  root.add(layers.route, layers.targets);
  return { root, layers, labels, bounds, groundZ, gridStep: step };
}
