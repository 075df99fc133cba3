// data.js: the "uavsim-view/1" JSON object in #uavsim-data, decoded into typed arrays.
//
// Everything per sample stays in the flat arrays the packer wrote (sample-major:
// index (k*N + i) or (k*N + i)*3), so the trail shader can use pos_m as its vertex
// buffer unchanged and nothing per UAV is ever an object.

export const FORMAT = 'uavsim-view/1';

// defaults for scenes written before run_scene.json carried a "mission" object
const MISSION_DEFAULTS = { loiter_radius_m: 600, arrival_radius_m: 300, waypoint_radius_m: 300 };

class DataError extends Error {}

function need(cond, msg) {
  if (!cond) throw new DataError(msg);
}

// bytes that a base64 string decodes to, from its length alone
function base64Bytes(s) {
  const pad = s.endsWith('==') ? 2 : s.endsWith('=') ? 1 : 0;
  return (s.length / 4) * 3 - pad;
}

// base64 of little-endian typed-array bytes -> a typed array of `count` elements
function decode(obj, key, Type, count) {
  const s = obj[key];
  need(typeof s === 'string', `"${key}" must be a base64 string`);
  const want = count * Type.BYTES_PER_ELEMENT;
  need(s.length % 4 === 0 && base64Bytes(s) === want, `"${key}" holds ${Math.floor(base64Bytes(s))} bytes, expected ${want} (${count} x ${Type.name})`);
  let bytes;
  if (typeof Uint8Array.fromBase64 === 'function') {
    bytes = Uint8Array.fromBase64(s);
  } else {
    const bin = atob(s);
    bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  }
  return new Type(bytes.buffer, bytes.byteOffset, count);
}

// a property decoded on first use: arrays that only the info panel reads (speed, trend,
// nearest neighbour) wait until a UAV is selected; their sizes are checked now
function lazy(run, name, obj, key, Type, count) {
  const s = obj[key];
  need(typeof s === 'string', `"${key}" must be a base64 string`);
  const want = count * Type.BYTES_PER_ELEMENT;
  need(s.length % 4 === 0 && base64Bytes(s) === want, `"${key}" holds ${Math.floor(base64Bytes(s))} bytes, expected ${want} (${count} x ${Type.name})`);
  let value = null;
  Object.defineProperty(run, name, {
    get() {
      if (!value) value = decode(obj, key, Type, count);
      return value;
    },
  });
}

// parse and check the embedded object; throws DataError with a message naming the key
export function loadData(doc = document) {
  const el = doc.getElementById('uavsim-data');
  need(el, 'no <script id="uavsim-data"> in this page: it was not made by `uavsim view`');
  let d;
  try {
    d = JSON.parse(el.textContent);
  } catch (e) {
    throw new DataError(`#uavsim-data is not valid JSON: ${e.message}`);
  }
  need(d && d.format === FORMAT, `#uavsim-data has format ${JSON.stringify(d && d.format)}, this viewer reads "${FORMAT}"`);
  const N = d.n;
  need(Number.isInteger(N) && N >= 1, '"n" must be a positive integer');
  for (const k of ['ids', 'colors', 'roles', 'collision_radius_m', 'airframe']) {
    need(Array.isArray(d[k]) && d[k].length === N, `"${k}" must be an array of n = ${N} entries`);
  }
  need(d.decimation && Number.isInteger(d.decimation.samples) && d.decimation.samples >= 1, '"decimation.samples" must be a positive integer');
  const M = d.decimation.samples;
  need(Array.isArray(d.origin_m) && d.origin_m.length === 3, '"origin_m" must be [x, y, z]');
  need(Array.isArray(d.phase_names), '"phase_names" must be an array');

  const run = {
    raw: d,
    N,
    M,
    ids: d.ids.map(String),
    colors: d.colors,
    roles: d.roles,
    radius: Float32Array.from(d.collision_radius_m),
    airframe: d.airframe,
    origin: d.origin_m.map(Number),
    scene: d.scene || {},
    metrics: d.metrics || null,
    events: Array.isArray(d.events) ? d.events : [],
    decimation: d.decimation,
    phaseNames: d.phase_names,
    t: decode(d, 't_s', Float64Array, M),
    pos: decode(d, 'pos_m', Float32Array, M * N * 3),
    pitch: decode(d, 'pitch_rad', Float32Array, M * N),
    yaw: decode(d, 'yaw_rad', Float32Array, M * N),
    target: decode(d, 'target_m', Float32Array, M * N * 3),
    phase: decode(d, 'phase', Uint8Array, M * N),
    nearestM: decode(d, 'nearest_m', Float32Array, M * N),
    terrain: d.terrain || { kind: 'flat', ground_z_m: 0 },
    obstacles: Array.isArray(d.obstacles) ? d.obstacles : [],
  };
  lazy(run, 'speed', d, 'speed_mps', Float32Array, M * N);
  lazy(run, 'trend', d, 'trend', Int8Array, M * N * 3);
  lazy(run, 'nearestIdx', d, 'nearest_idx', Int32Array, M * N);
  for (let k = 1; k < M; k++) need(run.t[k] > run.t[k - 1], `"t_s" must increase (sample ${k}: ${run.t[k - 1]} then ${run.t[k]})`);
  if (run.terrain.kind === 'heightmap') {
    const tr = run.terrain;
    need(tr.nx >= 2 && tr.ny >= 2, '"terrain.nx" and "terrain.ny" must be at least 2');
    run.heights = decode(tr, 'heights_m', Float32Array, tr.nx * tr.ny);
  }
  run.idIndex = new Map(run.ids.map((id, i) => [id, i]));
  run.mission = { ...MISSION_DEFAULTS, ...(run.scene.mission || {}) };
  run.waypoints = run.scene.waypoints_m || (run.scene.mission && run.scene.mission.waypoints_m) || [];
  run.phaseId = (name) => run.phaseNames.indexOf(name);
  derive(run);
  return run;
}

// per-sample figures the charts and the info panel share
function derive(run) {
  const { N, M, pos, target, phase, roles } = run;
  const assemble = run.phaseId('assemble');
  const formation = run.phaseId('formation');
  // slot error: |pos - target| for a wingman whose target is its slot (phases assemble, formation); NaN otherwise
  const slotErr = new Float32Array(M * N).fill(NaN);
  const isWing = Uint8Array.from(roles, (r) => (r === 'wingman' ? 1 : 0));
  for (let k = 0; k < M; k++) {
    for (let i = 0; i < N; i++) {
      const o = k * N + i;
      const p = phase[o];
      if (!isWing[i] || (p !== assemble && p !== formation)) continue;
      const dx = pos[o * 3] - target[o * 3];
      const dy = pos[o * 3 + 1] - target[o * 3 + 1];
      const dz = pos[o * 3 + 2] - target[o * 3 + 2];
      slotErr[o] = Math.sqrt(dx * dx + dy * dy + dz * dz);
    }
  }
  run.isWing = isWing;
  run.slotErr = slotErr;
  run.tFirst = run.t[0];
  run.tLast = run.t[M - 1];
  // the smallest sample spacing sets how many decimals the clock shows
  let dtMin = Infinity;
  for (let k = 1; k < M; k++) dtMin = Math.min(dtMin, run.t[k] - run.t[k - 1]);
  run.dtMin = Number.isFinite(dtMin) ? dtMin : 1;
  // largest collision radius: Fig. 9's dashed 2 R_o line
  run.radiusMax = run.radius.reduce((a, b) => Math.max(a, b), 0);
}

// terrain height (absolute z, m) at absolute (x, y), bilinear over the packed grid; null outside it
export function terrainHeight(run, x, y) {
  const tr = run.terrain;
  if (tr.kind !== 'heightmap') return tr.ground_z_m ?? 0;
  const u = ((x - tr.origin_m[0]) / tr.size_m[0]) * (tr.nx - 1);
  const v = ((y - tr.origin_m[1]) / tr.size_m[1]) * (tr.ny - 1);
  if (!(u >= 0 && v >= 0 && u <= tr.nx - 1 && v <= tr.ny - 1)) return null;
  const i = Math.min(Math.floor(u), tr.nx - 2);
  const j = Math.min(Math.floor(v), tr.ny - 2);
  const fu = u - i;
  const fv = v - j;
  const h = run.heights;
  const W = tr.nx;
  const a = h[j * W + i] * (1 - fu) + h[j * W + i + 1] * fu;
  const b = h[(j + 1) * W + i] * (1 - fu) + h[(j + 1) * W + i + 1] * fu;
  return a * (1 - fv) + b * fv;
}

export { DataError };
