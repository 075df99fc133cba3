// interp.js: the state at any time t, interpolated between samples. The only place
// that interpolates; everything drawn or reported at a time reads State.
//
// Continuous quantities (position, target, pitch, speed) are linear between the two
// samples around t; yaw goes the short way round. Discrete ones (phase, trend f, nearest
// neighbour) are those of the sample at or before t: a trajectory.csv row holds the state
// at t_s and the command chosen there, which is flown over [t_s, t_s + dt].

import { toWorld } from './frames.js';

// index k of the last sample with t[k] <= t (0 before the first), by bisection
export function sampleBefore(times, t) {
  let lo = 0;
  let hi = times.length - 1;
  if (!(t > times[0])) return 0;
  if (t >= times[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid;
    else hi = mid;
  }
  return lo;
}

const TWO_PI = 2 * Math.PI;

export class State {
  constructor(run) {
    this.run = run;
    const N = run.N;
    this.t = run.tFirst;
    this.k = 0; // sample at or before t
    this.a = 0; // fraction of the way to sample k+1
    this.pos = new Float32Array(N * 3); // scene frame (origin_m subtracted)
    this.target = new Float32Array(N * 3);
    this.yaw = new Float32Array(N);
    this.pitch = new Float32Array(N);
  }

  // clamp t into the run and fill every array
  set(t) {
    const run = this.run;
    const { N, M } = run;
    t = Math.min(Math.max(t, run.tFirst), run.tLast);
    const k = sampleBefore(run.t, t);
    const k1 = Math.min(k + 1, M - 1);
    const a = k1 === k ? 0 : (t - run.t[k]) / (run.t[k1] - run.t[k]);
    this.t = t;
    this.k = k;
    this.a = a;
    const b = 1 - a;
    const o0 = k * N;
    const o1 = k1 * N;
    const P = run.pos, G = run.target;
    for (let j = 0; j < N * 3; j++) {
      this.pos[j] = P[o0 * 3 + j] * b + P[o1 * 3 + j] * a;
      this.target[j] = G[o0 * 3 + j] * b + G[o1 * 3 + j] * a;
    }
    const Y = run.yaw, T = run.pitch;
    for (let i = 0; i < N; i++) {
      const y0 = Y[o0 + i];
      let dy = Y[o1 + i] - y0;
      dy -= TWO_PI * Math.round(dy / TWO_PI); // the short way round
      this.yaw[i] = y0 + a * dy;
      this.pitch[i] = T[o0 + i] * b + T[o1 + i] * a;
    }
    return this;
  }

  // absolute position of UAV i (float64), in trajectory.csv's frame
  worldPos(i) {
    return toWorld(this.run.origin, this.pos[i * 3], this.pos[i * 3 + 1], this.pos[i * 3 + 2]);
  }

  // speed of UAV i, m/s (per UAV on demand: only the info panel shows it)
  speed(i) {
    const run = this.run;
    const S = run.speed;
    const k1 = Math.min(this.k + 1, run.M - 1);
    return S[this.k * run.N + i] * (1 - this.a) + S[k1 * run.N + i] * this.a;
  }

  phase(i) {
    return this.run.phase[this.k * this.run.N + i];
  }

  trend(i) {
    const o = (this.k * this.run.N + i) * 3;
    const f = this.run.trend;
    return [f[o], f[o + 1], f[o + 2]];
  }

  nearest(i) {
    return this.run.nearestIdx[this.k * this.run.N + i];
  }

  // distance between the interpolated positions of i and j
  distance(i, j) {
    const p = this.pos;
    return Math.hypot(p[i * 3] - p[j * 3], p[i * 3 + 1] - p[j * 3 + 1], p[i * 3 + 2] - p[j * 3 + 2]);
  }
}
