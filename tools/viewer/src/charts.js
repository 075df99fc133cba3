// charts.js: the paper's Fig. 8 (slot distance per wingman) and Fig. 9 (minimum
// separation, 2 R_o dashed) on 2-D canvases, with a cursor at the current time.
// Clicking or dragging in a chart seeks. With many UAVs a chart shows summary lines
// (swarm minimum, 5th percentile, median) instead of one line per UAV.
import { fitCanvas, ticks, fmtTick, THEME } from './plotutil.js';

const MAX_LINES = 24;

// k-th smallest of a[0..n) (reorders a): Hoare's selection, O(n) on average
function select(a, n, k) {
  let lo = 0, hi = n - 1;
  while (lo < hi) {
    const pivot = a[(lo + hi) >> 1];
    let i = lo, j = hi;
    while (i <= j) {
      while (a[i] < pivot) i++;
      while (a[j] > pivot) j--;
      if (i <= j) {
        const t = a[i]; a[i] = a[j]; a[j] = t;
        i++; j--;
      }
    }
    if (k <= j) hi = j;
    else if (k >= i) lo = i;
    else return a[k];
  }
  return a[k];
}

// per-sample quantiles over the `members` of a sample-major M x N array (NaN and
// Infinity skipped; q = 0 and 1 are the minimum and maximum)
function quantiles(values, M, N, members, qs) {
  const out = qs.map(() => new Float32Array(M));
  const buf = new Float32Array(members.length);
  for (let k = 0; k < M; k++) {
    let n = 0, lo = Infinity, hi = -Infinity;
    const o = k * N;
    for (let j = 0; j < members.length; j++) {
      const v = values[o + members[j]];
      if (v - v === 0) { // finite
        buf[n++] = v;
        if (v < lo) lo = v;
        if (v > hi) hi = v;
      }
    }
    for (let j = 0; j < qs.length; j++) {
      const q = qs[j];
      out[j][k] = !n ? NaN : q === 0 ? lo : q === 1 ? hi : select(buf, n, Math.round(q * (n - 1)));
    }
  }
  return out;
}

// one UAV's column of a sample-major array
function column(values, M, N, i) {
  const c = new Float32Array(M);
  for (let k = 0; k < M; k++) c[k] = values[k * N + i];
  return c;
}

export class Chart {
  // spec: {canvas, title, unit, values (M x N), members (UAV indices drawn), log, refLine, hits, summary labels}
  constructor(run, spec, onSeek) {
    this.run = run;
    this.spec = spec;
    this.canvas = spec.canvas;
    this.log = !!spec.log;
    this.selected = -1;
    const { M, N } = run;
    const members = spec.members;
    this.perUav = members.length <= MAX_LINES;
    if (this.perUav) {
      this.lines = members.map((i) => ({ i, y: column(spec.values, M, N, i), color: run.colors[i], label: run.ids[i] }));
    } else {
      const q = quantiles(spec.values, M, N, Int32Array.from(members), spec.summary.map((s) => s.q));
      this.lines = spec.summary.map((s, j) => ({ i: -1, y: q[j], color: s.color, label: s.label, width: s.width || 1.5 }));
    }
    this.yRange();
    this.bg = document.createElement('canvas');
    this.bgValid = false;
    this.plot = { x: 0, y: 0, w: 1, h: 1 };
    this.cursor = document.createElement('div');
    this.cursor.className = 'cursor';
    this.readout = document.createElement('div');
    this.readout.className = 'readout';
    this.canvas.parentElement.append(this.cursor, this.readout);
    let dragging = false;
    const seekAt = (e) => {
      const r = this.canvas.getBoundingClientRect();
      const x = e.clientX - r.left;
      const f = Math.min(Math.max((x - this.plot.x) / this.plot.w, 0), 1);
      onSeek(run.tFirst + f * (run.tLast - run.tFirst));
    };
    this.canvas.addEventListener('pointerdown', (e) => {
      // the "log" toggle in the corner
      const r = this.canvas.getBoundingClientRect();
      if (this.logBox && e.clientX - r.left >= this.logBox.x && e.clientX - r.left <= this.logBox.x + this.logBox.w && e.clientY - r.top <= this.logBox.y + this.logBox.h) {
        this.log = !this.log;
        this.yRange();
        this.bgValid = false;
        onSeek(null);
        return;
      }
      dragging = true;
      this.canvas.setPointerCapture(e.pointerId);
      seekAt(e);
    });
    this.canvas.addEventListener('pointermove', (e) => dragging && seekAt(e));
    this.canvas.addEventListener('pointerup', () => (dragging = false));
  }

  yRange() {
    let hi = -Infinity, lo = Infinity;
    for (const l of this.lines) for (const v of l.y) if (Number.isFinite(v)) { hi = Math.max(hi, v); lo = Math.min(lo, v); }
    this.hasData = hi >= lo;
    if (this.spec.refLine) hi = Math.max(hi, this.spec.refLine.y * 1.3);
    // a linear axis may stop short of the largest value (lines leave the top; the readout
    // and the log axis still show them): Fig. 9's interest is near 2 R_o, not at 6 km
    this.clipped = !this.log && this.spec.linearMax && hi > this.spec.linearMax;
    if (this.clipped) hi = this.spec.linearMax;
    if (!Number.isFinite(hi)) { hi = 1; lo = 0; }
    if (this.log) {
      this.y0 = Math.log10(Math.max(Math.min(lo, hi / 10), 0.1));
      this.y0 = Math.floor(this.y0);
      this.y1 = Math.log10(Math.max(hi, 1)) + 0.05;
    } else {
      this.y0 = 0;
      this.y1 = hi * 1.05;
    }
  }

  setSelected(i) {
    if (i !== this.selected) {
      this.selected = i;
      this.bgValid = false;
    }
  }

  invalidate() {
    this.bgValid = false;
  }

  yOf(v) {
    const t = this.log ? Math.log10(Math.max(v, 1e-3)) : v;
    return this.plot.y + this.plot.h * (1 - (t - this.y0) / (this.y1 - this.y0));
  }

  xOf(t) {
    const run = this.run;
    return this.plot.x + (this.plot.w * (t - run.tFirst)) / (run.tLast - run.tFirst || 1);
  }

  drawBackground(w, h, dpr) {
    const run = this.run;
    const bg = this.bg;
    if (!(w >= 1 && h >= 1)) return; // laid out at zero size (hidden): nothing to draw
    bg.width = Math.round(w * dpr);
    bg.height = Math.round(h * dpr);
    const c = bg.getContext('2d');
    c.setTransform(dpr, 0, 0, dpr, 0, 0);
    c.clearRect(0, 0, w, h);
    const p = (this.plot = { x: 46, y: 24, w: Math.max(w - 46 - 12, 10), h: Math.max(h - 24 - 22, 10) });
    c.font = THEME.font;
    // title and legend
    c.fillStyle = THEME.text;
    c.textBaseline = 'middle';
    c.fillText(this.spec.title, 10, 11);
    let lx = 10 + c.measureText(this.spec.title).width + 14;
    const legend = this.perUav && this.lines.length > 8 ? [] : this.lines;
    for (const l of legend) {
      c.fillStyle = l.color;
      c.fillRect(lx, 9, 10, 3);
      c.fillStyle = THEME.dim;
      c.fillText(l.label, lx + 13, 11);
      lx += 13 + c.measureText(l.label).width + 10;
    }
    if (this.spec.refLine) {
      c.strokeStyle = THEME.bad;
      c.setLineDash([4, 3]);
      c.beginPath(); c.moveTo(lx, 11); c.lineTo(lx + 14, 11); c.stroke();
      c.setLineDash([]);
      c.fillStyle = THEME.dim;
      c.fillText(this.spec.refLine.label, lx + 18, 11);
      lx += 18 + c.measureText(this.spec.refLine.label).width + 10;
    }
    if (this.clipped) {
      c.fillStyle = THEME.dim;
      c.fillText(`(y cut at ${fmtTick(this.spec.linearMax)} m)`, lx, 11);
    }
    if (this.spec.allowLog) {
      // a toggle: lit when the y axis is logarithmic
      const label = 'log y';
      const tw = c.measureText(label).width + 10;
      this.logBox = { x: w - tw - 8, y: 3, w: tw, h: 16 };
      c.fillStyle = this.log ? '#1f3a5c' : 'transparent';
      c.fillRect(this.logBox.x, this.logBox.y, this.logBox.w, this.logBox.h);
      c.strokeStyle = this.log ? '#58a6ff' : THEME.axis;
      c.strokeRect(this.logBox.x + 0.5, this.logBox.y + 0.5, this.logBox.w, this.logBox.h);
      c.fillStyle = this.log ? THEME.text : THEME.dim;
      c.fillText(label, this.logBox.x + 5, this.logBox.y + 8);
    }
    // grid and axes
    c.strokeStyle = THEME.grid;
    c.lineWidth = 1;
    c.fillStyle = THEME.dim;
    c.textAlign = 'right';
    let yt;
    if (this.log) {
      yt = [];
      for (let e = Math.ceil(this.y0); e <= this.y1; e++) yt.push(Math.pow(10, e));
    } else {
      yt = ticks(this.y0, this.y1, 4);
    }
    for (const v of yt) {
      const y = Math.round(this.yOf(v)) + 0.5;
      c.beginPath(); c.moveTo(p.x, y); c.lineTo(p.x + p.w, y); c.stroke();
      c.fillText(fmtTick(v), p.x - 5, y);
    }
    c.textAlign = 'center';
    c.textBaseline = 'top';
    for (const t of ticks(run.tFirst, run.tLast, 8)) {
      const x = Math.round(this.xOf(t)) + 0.5;
      c.beginPath(); c.moveTo(x, p.y); c.lineTo(x, p.y + p.h); c.stroke();
      c.textAlign = x > p.x + p.w - 12 ? 'right' : 'center';
      c.fillText(fmtTick(t), x, p.y + p.h + 4);
    }
    c.textAlign = 'right';
    c.fillText('t (s)', p.x - 5, p.y + p.h + 4);
    c.save();
    c.translate(11, p.y + p.h / 2);
    c.rotate(-Math.PI / 2);
    c.textAlign = 'center';
    c.textBaseline = 'middle';
    c.fillText(this.spec.unit, 0, 0);
    c.restore();
    c.strokeStyle = THEME.axis;
    c.strokeRect(p.x + 0.5, p.y + 0.5, p.w, p.h);
    // lines, clipped to the plot
    c.save();
    c.beginPath(); c.rect(p.x, p.y, p.w, p.h); c.clip();
    const sel = this.selected;
    const drawLine = (y, color, width, alpha) => {
      c.strokeStyle = color;
      c.lineWidth = width;
      c.globalAlpha = alpha;
      c.beginPath();
      let pen = false;
      for (let k = 0; k < run.M; k++) {
        const v = y[k];
        if (!Number.isFinite(v)) { pen = false; continue; }
        const X = this.xOf(run.t[k]), Y = this.yOf(v);
        if (pen) c.lineTo(X, Y); else c.moveTo(X, Y);
        pen = true;
      }
      c.stroke();
      c.globalAlpha = 1;
    };
    for (const l of this.lines) {
      const dim = sel >= 0 && this.perUav && l.i !== sel;
      drawLine(l.y, l.color, l.width || (l.i === sel ? 2.5 : 1.4), dim ? 0.35 : 1);
    }
    if (sel >= 0 && !this.perUav && this.spec.members.includes(sel)) {
      drawLine(column(this.spec.values, run.M, run.N, sel), run.colors[sel], 2, 1);
    }
    if (this.spec.refLine) {
      const y = Math.round(this.yOf(this.spec.refLine.y)) + 0.5;
      c.strokeStyle = THEME.bad;
      c.lineWidth = 1.5;
      c.setLineDash([6, 4]);
      c.beginPath(); c.moveTo(p.x, y); c.lineTo(p.x + p.w, y); c.stroke();
      c.setLineDash([]);
    }
    // collisions: red lines (and a dot at the separation when it is known)
    for (const hit of this.spec.hits || []) {
      const x = Math.round(this.xOf(hit.t_s)) + 0.5;
      c.strokeStyle = THEME.bad;
      c.lineWidth = 1.5;
      c.globalAlpha = 0.8;
      c.beginPath(); c.moveTo(x, p.y); c.lineTo(x, p.y + p.h); c.stroke();
      c.globalAlpha = 1;
      if (this.spec.hitValue && Number.isFinite(hit.separation_m)) {
        c.fillStyle = THEME.bad;
        c.beginPath(); c.arc(x, this.yOf(Math.max(hit.separation_m, 1e-3)), 4, 0, 2 * Math.PI); c.fill();
      }
    }
    c.restore();
    if (!this.hasData) {
      c.fillStyle = THEME.dim;
      c.textAlign = 'center';
      c.textBaseline = 'middle';
      c.fillText(this.spec.empty, p.x + p.w / 2, p.y + p.h / 2);
    }
    this.bgValid = true;
  }

  // the chart is drawn only when it changes (size, selection, axis); the cursor and the
  // readout are DOM elements moved each frame, so playing repaints no canvas
  draw(st) {
    const { ctx, w, h } = fitCanvas(this.canvas);
    const dpr = this.canvas.width / Math.max(w, 1);
    if (!this.bgValid || this.drawnW !== this.canvas.width || this.drawnH !== this.canvas.height) {
      this.drawBackground(w, h, dpr);
      ctx.clearRect(0, 0, w, h);
      if (this.bg.width && this.bg.height) ctx.drawImage(this.bg, 0, 0, w, h);
      this.drawnW = this.canvas.width;
      this.drawnH = this.canvas.height;
      this.cursor.style.top = `${this.plot.y}px`;
      this.cursor.style.height = `${this.plot.h}px`;
      this.readout.style.top = `${this.plot.y + 3}px`;
    }
    const p = this.plot;
    const x = this.xOf(st.t);
    this.cursor.style.transform = `translateX(${x.toFixed(1)}px)`;
    // readout: the selected UAV's value, else the worst line's
    const run = this.run;
    const k = st.k, k1 = Math.min(k + 1, run.M - 1), a = st.a;
    const at = (y) => (Number.isFinite(y[k]) && Number.isFinite(y[k1]) ? y[k] * (1 - a) + y[k1] * a : y[k]);
    let label, v;
    const sel = this.selected;
    if (sel >= 0 && this.spec.members.includes(sel)) {
      label = run.ids[sel];
      v = this.spec.values[k * run.N + sel] * (1 - a) + this.spec.values[k1 * run.N + sel] * a;
      if (!Number.isFinite(v)) v = this.spec.values[k * run.N + sel];
    } else if (this.lines.length) {
      // per-UAV lines: the worst one (largest slot error, smallest separation)
      const worse = this.spec.readout === 'min' ? (a2, b2) => a2 < b2 : (a2, b2) => a2 > b2;
      const l = this.perUav ? this.lines.reduce((m, l2) => (Number.isFinite(at(l2.y)) && (!m || worse(at(l2.y), at(m.y))) ? l2 : m), null) : this.lines[0];
      if (l) { label = this.perUav ? `${this.spec.readout || 'max'} ${l.label}` : l.label; v = at(l.y); }
    }
    const text = label && Number.isFinite(v) ? `${label} ${v.toFixed(1)} m` : '';
    if (this.readout.textContent !== text) this.readout.textContent = text;
    const right = x > p.x + p.w - 150;
    this.readout.style.transform = right ? `translateX(calc(${(x - 5).toFixed(1)}px - 100%))` : `translateX(${(x + 5).toFixed(1)}px)`;
  }

  // the plot area in page CSS pixels and the times at its edges
  rect() {
    const r = this.canvas.getBoundingClientRect();
    return { left: r.left + this.plot.x, top: r.top + this.plot.y, width: this.plot.w, height: this.plot.h, t0_s: this.run.tFirst, t1_s: this.run.tLast };
  }
}

// Fig. 8 and Fig. 9 for a run
export function makeCharts(run, hits, onSeek) {
  const wingmen = [];
  for (let i = 0; i < run.N; i++) if (run.isWing[i]) wingmen.push(i);
  const all = Array.from({ length: run.N }, (_, i) => i);
  const slot = new Chart(run, {
    canvas: document.getElementById('chart-slot'),
    title: 'Slot distance, wingmen (Fig. 8)',
    empty: wingmen.length ? 'no wingman is in a slot phase (assemble, formation)' : 'no wingmen in this run',
    unit: 'm',
    values: run.slotErr,
    members: wingmen,
    log: true,
    allowLog: true,
    hits,
    summary: [
      { q: 1, label: 'max', color: '#f0883e' },
      { q: 0.95, label: 'p95', color: '#d29922' },
      { q: 0.5, label: 'median', color: '#3fb950' },
    ],
  }, onSeek);
  const twoR = 2 * run.radiusMax;
  const sep = new Chart(run, {
    canvas: document.getElementById('chart-sep'),
    title: 'Nearest teammate (Fig. 9)',
    empty: 'no teammates: this UAV flies alone',
    unit: 'm',
    values: run.nearestM,
    members: all,
    log: false,
    refLine: { y: twoR, label: `2 Ro = ${+twoR.toFixed(1)} m` },
    allowLog: true,
    linearMax: 10 * twoR,
    hits,
    hitValue: true,
    readout: 'min',
    summary: [
      { q: 0, label: 'swarm min', color: '#ff7b72', width: 2 },
      { q: 0.05, label: 'p5', color: '#d29922' },
      { q: 0.5, label: 'median', color: '#58a6ff' },
    ],
  }, onSeek);
  return { slot, sep };
}
