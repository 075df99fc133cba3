// fleet.js: everything that moves, for all N UAVs at once. Each layer is one object with
// one draw call and a buffer sized for N at start-up; update() rewrites the buffers from
// State and allocates nothing:
//   aircraft  InstancedMesh (one per airframe type; all UAVs share one today)
//   trails    the whole trajectory as one static LineSegments over pos_m, drawn by a
//             draw range (samples are time-major), plus N "head" segments to the current point
//   slots     ghost markers (points, markers.js) at each wingman's slot and a line to it
//   drops     vertical lines to the ground
//   spheres   collision spheres of radius R_o (points drawn at their projected size)
//   hits      red markers where collisions happened (points)
//
// Primitive counts are kept low on purpose: software WebGL (SwiftShader: headless
// Chromium, remote desktops) pays about a microsecond per triangle or line segment, so
// with many UAVs the aircraft use a 2-triangle dart and trails skip samples (trailStride).
import * as THREE from 'three';
import { writeAttitudeMatrix } from './frames.js';
import { terrainHeight } from './data.js';
import { Markers } from './markers.js';

// above this many UAVs: the dart airframe and strided trails
export const MANY = 150;
// trail segments the default trail may cost per frame
const TRAIL_BUDGET = 4000;

// 2 triangles, same frame and span: a delta wing with a notched tail (reads as an arrow
// from any side; enough at the few pixels a swarm's aircraft get)
function dartGeometry() {
  const tri = [
    [0.5, 0, 0], [-0.14, 0, 0.02], [-0.34, 0.5, 0],
    [0.5, 0, 0], [-0.34, -0.5, 0], [-0.14, 0, 0.02],
  ];
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(tri.flat(), 3));
  return g;
}

// a small fixed-wing: nose on +x, left wing on +y, top on +z, span 1
function airframeGeometry() {
  const tri = [];
  const quad = (a, b, c, d) => tri.push(a, b, c, a, c, d);
  const nose = [0.52, 0, 0], tail = [-0.47, 0, 0.01];
  const sq = [[0.22, 0.05, 0], [0.22, 0, 0.045], [0.22, -0.05, 0], [0.22, 0, -0.04]];
  for (let s = 0; s < 4; s++) {
    const a = sq[s], b = sq[(s + 1) % 4];
    tri.push(nose, a, b, a, tail, b);
  }
  quad([0.14, 0, 0], [-0.08, 0.5, 0], [-0.2, 0.5, 0], [-0.14, 0, 0]); // left wing (swept)
  quad([0.14, 0, 0], [-0.14, 0, 0], [-0.2, -0.5, 0], [-0.08, -0.5, 0]); // right wing
  quad([-0.34, 0, 0.005], [-0.43, 0.19, 0.005], [-0.48, 0.19, 0.005], [-0.46, 0, 0.005]); // tailplane
  quad([-0.34, 0, 0.005], [-0.46, 0, 0.005], [-0.48, -0.19, 0.005], [-0.43, -0.19, 0.005]);
  quad([-0.33, 0, 0.02], [-0.46, 0, 0.02], [-0.5, 0, 0.17], [-0.43, 0, 0.17]); // fin
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(tri.flat(), 3));
  g.computeVertexNormals();
  return g;
}

// every triangle of a non-indexed position array, followed by the same triangles reversed
function bothSides(p) {
  const out = new Float32Array(p.length * 2);
  out.set(p);
  for (let t = 0; t < p.length / 9; t++) {
    const o = p.length + t * 9;
    out.set(p.subarray(t * 9, t * 9 + 3), o);
    out.set(p.subarray(t * 9 + 6, t * 9 + 9), o + 3);
    out.set(p.subarray(t * 9 + 3, t * 9 + 6), o + 6);
  }
  return out;
}

// world metres per CSS pixel at scene point (x, y, z) for the current camera
export function worldPerPixel(camera, heightPx, x, y, z) {
  if (camera.isOrthographicCamera) return (camera.top - camera.bottom) / camera.zoom / heightPx;
  const p = camera.position;
  const d = Math.hypot(x - p.x, y - p.y, z - p.z);
  return (2 * d * Math.tan((camera.fov * Math.PI) / 360)) / heightPx;
}

const TRAIL_VS = `
  uniform sampler2D uColors; uniform int uN; uniform float uKNow; uniform float uKLen;
  out vec4 vColor;
  void main() {
    int i = gl_VertexID % uN;              // pos_m is sample-major: vertex = k*N + i
    float k = float(gl_VertexID / uN);
    vec3 c = texelFetch(uColors, ivec2(i % 1024, i / 1024), 0).rgb;
    float age = (uKNow - k) / max(uKLen, 1.0);
    vColor = vec4(c, clamp(1.0 - age, 0.0, 1.0) * 0.85);
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
  }`;
const TRAIL_FS = `
  in vec4 vColor; out vec4 fragColor;
  void main() { if (vColor.a <= 0.0) discard; fragColor = vColor; }`;

export class Fleet {
  constructor(run, statics) {
    this.run = run;
    this.statics = statics;
    const N = run.N;
    this.group = new THREE.Group();
    this.layers = {};
    this.colors = run.colors.map((c) => new THREE.Color(c || '#cccccc'));
    this.span = Float32Array.from(run.radius, (r) => 1.6 * r); // drawn inside the collision sphere
    this.minPx = N > 200 ? 12 : 22;

    // aircraft: one mesh holding N copies of the airframe, its vertices placed on the CPU
    // each frame (N x 9 vertices for the dart). Why not an InstancedMesh: SwiftShader pays
    // ~50 us per instance (60 ms a frame for 1000), a merged mesh costs one draw call of
    // the same triangles, and the transform is ~0.1 ms of JS. Normals come from flat shading.
    this.template = bothSides((N > MANY ? dartGeometry() : airframeGeometry()).attributes.position.array);
    const V = this.template.length / 3;
    const ag = new THREE.BufferGeometry();
    const apos = new THREE.BufferAttribute(new Float32Array(N * V * 3), 3);
    apos.setUsage(THREE.DynamicDrawUsage);
    const acol = new Float32Array(N * V * 3);
    for (let i = 0; i < N; i++) {
      const c = this.colors[i];
      for (let v = 0; v < V; v++) acol.set([c.r, c.g, c.b], (i * V + v) * 3);
    }
    ag.setAttribute('position', apos);
    ag.setAttribute('color', new THREE.BufferAttribute(acol, 3));
    // front faces only, each triangle twice (both windings): a software rasteriser drew
    // DoubleSide 4x slower than twice the triangles
    const mat = new THREE.MeshLambertMaterial({ side: THREE.FrontSide, vertexColors: true, flatShading: true, emissive: 0x303030 });
    this.aircraft = new THREE.Mesh(ag, mat);
    this.aircraft.frustumCulled = false;
    this.xf = new Float32Array(16);
    this.addLayer('aircraft', this.aircraft);

    // trails: static segments (k, i) -> (k + s, i) for k = 0, s, 2s, ... (s = trailStride);
    // the index buffer is sample-major too, so the segments ending in a window of samples
    // are one contiguous index range
    const M = run.M;
    const dtMean = M > 1 ? (run.tLast - run.tFirst) / (M - 1) : 1;
    const defaultTrailSamples = (N > 100 ? 10 : 30) / dtMean;
    this.trailStride = Math.max(1, Math.ceil((N * defaultTrailSamples) / TRAIL_BUDGET));
    const st = this.trailStride;
    const Q = Math.floor((M - 1) / st); // segments per UAV
    const tg = new THREE.BufferGeometry();
    tg.setAttribute('position', new THREE.BufferAttribute(run.pos, 3));
    const IndexType = M * N > 65535 ? Uint32Array : Uint16Array;
    const idx = new IndexType(Q * N * 2);
    for (let q = 0, n = 0; q < Q; q++) {
      for (let i = 0; i < N; i++) {
        idx[n++] = q * st * N + i;
        idx[n++] = (q + 1) * st * N + i;
      }
    }
    tg.setIndex(new THREE.BufferAttribute(idx, 1));
    tg.boundingSphere = new THREE.Sphere(new THREE.Vector3(), Infinity);
    const rows = Math.ceil(N / 1024);
    const ctex = new Uint8Array(1024 * rows * 4);
    // the trail shader writes its colour as is: give it the sRGB bytes, not three's linear values
    this.colors.forEach((c, i) => {
      const hex = c.getHex();
      ctex.set([(hex >> 16) & 255, (hex >> 8) & 255, hex & 255, 255], i * 4);
    });
    const colorTex = new THREE.DataTexture(ctex, 1024, rows, THREE.RGBAFormat);
    colorTex.needsUpdate = true;
    this.trailMat = new THREE.ShaderMaterial({
      glslVersion: THREE.GLSL3,
      uniforms: { uColors: { value: colorTex }, uN: { value: N }, uKNow: { value: 0 }, uKLen: { value: 1 } },
      vertexShader: TRAIL_VS,
      fragmentShader: TRAIL_FS,
      transparent: true,
      depthWrite: false,
    });
    this.trails = new THREE.LineSegments(tg, this.trailMat);
    this.trails.frustumCulled = false;
    this.trailHead = this.dynamicLines(N, (i) => this.colors[i], 0.85);
    const trailGroup = new THREE.Group();
    trailGroup.add(this.trails, this.trailHead);
    this.addLayer('trails', trailGroup);
    this.trailSeconds = 30;

    // slot ghosts and lines
    this.ghosts = new Markers(N, (i) => this.colors[i], { style: 3, minPx: 11, opacity: 0.9 });
    this.slotLines = this.dynamicLines(N, (i) => this.colors[i], 0.55);
    const slotGroup = new THREE.Group();
    slotGroup.add(this.ghosts.points, this.slotLines);
    this.addLayer('slots', slotGroup);
    const ia = run.phaseId('assemble'), ifm = run.phaseId('formation');
    this.slotPhase = new Uint8Array(256);
    if (ia >= 0) this.slotPhase[ia] = 1;
    if (ifm >= 0) this.slotPhase[ifm] = 1;

    // drop lines to the ground
    this.drops = this.dynamicLines(N, (i) => this.colors[i], 0.28);
    this.addLayer('drops', this.drops);

    // collision spheres
    this.spheres = new Markers(N, (i) => this.colors[i], { style: 0, minPx: 3, opacity: 0.6 });
    this.addLayer('spheres', this.spheres.points);

    // collision markers, placed at each collision's interpolated position (set by setHits)
    this.hitList = [];
    this.hits = null;
    this.hitPast = new THREE.Color(0xff2a2a);
    this.hitFuture = new THREE.Color(0x6a2020);
  }

  addLayer(name, obj) {
    this.layers[name] = obj;
    this.group.add(obj);
  }

  // a LineSegments of n segments with per-vertex colours, positions rewritten every frame
  dynamicLines(n, color, opacity) {
    const g = new THREE.BufferGeometry();
    const pos = new THREE.BufferAttribute(new Float32Array(n * 6), 3);
    pos.setUsage(THREE.DynamicDrawUsage);
    const col = new Float32Array(n * 6);
    for (let i = 0; i < n; i++) {
      const c = color(i);
      col.set([c.r, c.g, c.b, c.r, c.g, c.b], i * 6);
    }
    g.setAttribute('position', pos);
    g.setAttribute('color', new THREE.BufferAttribute(col, 3));
    const l = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ vertexColors: true, transparent: true, opacity, depthWrite: false }));
    l.frustumCulled = false;
    return l;
  }

  // collisions: [{t_s, pos: [x,y,z] scene frame, r}]
  setHits(list) {
    this.hitList = list;
    if (!list.length) return;
    this.hits = new Markers(list.length, () => this.hitFuture, { style: 2, minPx: 18, opacity: 0.9 });
    list.forEach((h, j) => this.hits.set(j, h.pos[0], h.pos[1], h.pos[2], h.r));
    this.hits.points.renderOrder = 2;
    this.addLayer('hits', this.hits.points);
  }

  setTrailSeconds(s) {
    this.trailSeconds = s;
  }

  // rewrite every buffer for the state at st.t, seen from `camera` in a canvas heightPx tall
  update(st, camera, heightPx, dpr = 1) {
    const run = this.run;
    const N = run.N;
    const P = st.pos;
    const vis = (name) => this.layers[name] && this.layers[name].visible;

    // aircraft: attitude from pitch and yaw, at least minPx across on screen
    if (vis('aircraft')) {
      const a = this.aircraft.geometry.attributes.position;
      const out = a.array, T = this.template, V = T.length / 3, m = this.xf;
      for (let i = 0; i < N; i++) {
        const x = P[i * 3], y = P[i * 3 + 1], z = P[i * 3 + 2];
        const wpp = worldPerPixel(camera, heightPx, x, y, z);
        const s = Math.max(this.span[i], this.minPx * wpp);
        writeAttitudeMatrix(m, 0, x, y, z, st.yaw[i], st.pitch[i], s);
        for (let v = 0, o = i * V * 3; v < V; v++, o += 3) {
          const tx = T[v * 3], ty = T[v * 3 + 1], tz = T[v * 3 + 2];
          out[o] = m[0] * tx + m[4] * ty + m[8] * tz + m[12];
          out[o + 1] = m[1] * tx + m[5] * ty + m[9] * tz + m[13];
          out[o + 2] = m[2] * tx + m[6] * ty + m[10] * tz + m[14];
        }
      }
      a.needsUpdate = true;
    }
    if (vis('spheres')) {
      for (let i = 0; i < N; i++) this.spheres.set(i, P[i * 3], P[i * 3 + 1], P[i * 3 + 2], run.radius[i]);
      this.spheres.commit(heightPx * dpr, dpr);
    }

    // trails: segments ending in samples (kStart, k] come from the static buffer, the
    // last one (sample k -> now) from the head buffer
    if (vis('trails')) {
      const k = st.k;
      const sd = this.trailStride;
      const whole = this.trailSeconds >= run.tLast - run.tFirst;
      const tFrom = st.t - this.trailSeconds;
      const qEnd = Math.floor(k / sd); // last strided sample at or before k
      let qStart = qEnd;
      while (qStart > 0 && run.t[(qStart - 1) * sd] >= tFrom) qStart--;
      if (whole) qStart = 0;
      this.trails.geometry.setDrawRange(qStart * N * 2, (qEnd - qStart) * N * 2);
      this.trailMat.uniforms.uKNow.value = k + st.a;
      this.trailMat.uniforms.uKLen.value = whole ? 1e9 : Math.max(k + st.a - qStart * sd, 1);
      const h = this.trailHead.geometry.attributes.position;
      const a = h.array;
      const R = run.pos;
      const o = qEnd * sd * N * 3;
      for (let i = 0; i < N; i++) {
        a[i * 6] = R[o + i * 3]; a[i * 6 + 1] = R[o + i * 3 + 1]; a[i * 6 + 2] = R[o + i * 3 + 2];
        a[i * 6 + 3] = P[i * 3]; a[i * 6 + 4] = P[i * 3 + 1]; a[i * 6 + 5] = P[i * 3 + 2];
      }
      h.needsUpdate = true;
      this.trailHead.visible = this.trailSeconds > 0;
      this.trails.visible = this.trailSeconds > 0;
    }

    // slots: a ghost at each wingman's slot (phases assemble and formation) and a line to it
    if (vis('slots')) {
      const la = this.slotLines.geometry.attributes.position.array;
      const G = st.target;
      for (let i = 0; i < N; i++) {
        const on = run.isWing[i] && this.slotPhase[st.phase(i)];
        const x = P[i * 3], y = P[i * 3 + 1], z = P[i * 3 + 2];
        const gx = on ? G[i * 3] : x, gy = on ? G[i * 3 + 1] : y, gz = on ? G[i * 3 + 2] : z;
        if (on) this.ghosts.set(i, gx, gy, gz, this.span[i] * 0.3);
        else this.ghosts.hide(i);
        la[i * 6] = x; la[i * 6 + 1] = y; la[i * 6 + 2] = z;
        la[i * 6 + 3] = gx; la[i * 6 + 4] = gy; la[i * 6 + 5] = gz;
      }
      this.ghosts.commit(heightPx * dpr, dpr);
      this.slotLines.geometry.attributes.position.needsUpdate = true;
    }

    // drop lines to the terrain (or the ground plane where the map ends)
    if (vis('drops')) {
      const da = this.drops.geometry.attributes.position.array;
      const o = run.origin;
      for (let i = 0; i < N; i++) {
        const x = P[i * 3], y = P[i * 3 + 1], z = P[i * 3 + 2];
        const h = terrainHeight(run, x + o[0], y + o[1]);
        da[i * 6] = x; da[i * 6 + 1] = y; da[i * 6 + 2] = z;
        da[i * 6 + 3] = x; da[i * 6 + 4] = y; da[i * 6 + 5] = h === null ? this.statics.groundZ : h - o[2];
      }
      this.drops.geometry.attributes.position.needsUpdate = true;
    }

    // collision markers: bright red once they have happened, dark red before
    if (this.hits) {
      this.hitList.forEach((h, j) => this.hits.setColor(j, st.t >= h.t_s ? this.hitPast : this.hitFuture));
      this.hits.commit(heightPx * dpr, dpr);
    }
  }
}
