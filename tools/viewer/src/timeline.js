// timeline.js: the time slider. A band coloured by the focused UAV's phase (the selected
// one, else the leader), ticks for every phase change, glyphs for events (assembled,
// arrivals, collisions, lost, waypoints, formation changes), the play head. Click or drag
// to seek; hovering names the events under the pointer.
import { fitCanvas, ticks, fmtTick, phaseColor, THEME } from './plotutil.js';

const GLYPH = {
  collision: { color: '#ff4d4f', shape: 'tri', row: 0 },
  lost: { color: '#f0883e', shape: 'x', row: 0 },
  assembled: { color: '#3fb950', shape: 'diamond', row: 0 },
  arrival: { color: '#a371f7', shape: 'tick', row: 0 },
  disperse: { color: '#ffd166', shape: 'square', row: 0 },
  formation_change: { color: '#39c5cf', shape: 'diamond', row: 0 },
  waypoint: { color: '#c9d1d9', shape: 'tick', row: 0 },
  warning: { color: '#f0883e', shape: 'tick', row: 0 },
  reslotted: { color: '#39c5cf', shape: 'tick', row: 0 },
  phase: { color: '#8593a4', shape: 'phase', row: 1 },
};

export function describeEvent(e) {
  const t = `${e.t_s} s`;
  switch (e.type) {
    case 'collision': {
      const who = Array.isArray(e.uavs) ? e.uavs.join(' - ') : e.uav;
      const sep = Number.isFinite(e.separation_m) ? `, ${e.separation_m.toFixed(1)} m` : '';
      return `${t}  collision (${e.kind || 'uav'}) ${who ?? ''}${sep}`;
    }
    case 'assembled': return `${t}  assembled${e.formation ? ` (${e.formation})` : ''}`;
    case 'arrival': return `${t}  ${e.uav} arrived`;
    case 'phase': return `${t}  ${e.uav}: ${e.from} -> ${e.to}`;
    case 'waypoint': return `${t}  ${e.uav ?? ''} waypoint ${e.waypoint ?? ''}`;
    case 'disperse': return `${t}  disperse`;
    case 'formation_change': return `${t}  formation -> ${e.formation ?? ''}`;
    case 'lost': return `${t}  ${e.uav} lost`;
    case 'warning': return `${t}  warning: ${e.message ?? e.what ?? ''}`;
    default: return `${t}  ${e.type}${e.uav ? ` ${e.uav}` : ''}`;
  }
}

export class Timeline {
  constructor(run, canvas, tip, onSeek) {
    this.run = run;
    this.canvas = canvas;
    this.tip = tip;
    this.focus = Math.max(run.roles.indexOf('leader'), 0);
    this.events = run.events.filter((e) => Number.isFinite(e.t_s));
    this.bg = document.createElement('canvas');
    this.bgValid = false;
    this.x0 = 8;
    this.head = document.createElement('div');
    this.head.className = 'playhead';
    canvas.parentElement.appendChild(this.head);
    let dragging = false;
    const tAt = (e) => {
      const r = canvas.getBoundingClientRect();
      const f = Math.min(Math.max((e.clientX - r.left - this.x0) / this.w, 0), 1);
      return run.tFirst + f * (run.tLast - run.tFirst);
    };
    canvas.addEventListener('pointerdown', (e) => {
      dragging = true;
      canvas.setPointerCapture(e.pointerId);
      onSeek(tAt(e));
    });
    canvas.addEventListener('pointermove', (e) => {
      if (dragging) onSeek(tAt(e));
      this.hover(e);
    });
    canvas.addEventListener('pointerup', () => (dragging = false));
    canvas.addEventListener('pointerleave', () => (tip.hidden = true));
  }

  setFocus(i) {
    const f = i >= 0 ? i : Math.max(this.run.roles.indexOf('leader'), 0);
    if (f !== this.focus) {
      this.focus = f;
      this.bgValid = false;
    }
  }

  xOf(t) {
    const run = this.run;
    return this.x0 + (this.w * (t - run.tFirst)) / (run.tLast - run.tFirst || 1);
  }

  hover(e) {
    const r = this.canvas.getBoundingClientRect();
    const x = e.clientX - r.left;
    const near = this.events.filter((ev) => Math.abs(this.xOf(ev.t_s) - x) <= 4 && (ev.type !== 'phase' || this.events.length < 400));
    if (!near.length) {
      this.tip.hidden = true;
      return;
    }
    const lines = near.slice(0, 8).map(describeEvent);
    if (near.length > 8) lines.push(`+${near.length - 8} more`);
    this.tip.textContent = '';
    for (const l of lines) {
      const d = document.createElement('div');
      d.textContent = l;
      this.tip.appendChild(d);
    }
    this.tip.style.left = `${Math.min(Math.max(x, 120), r.width - 120)}px`;
    this.tip.hidden = false;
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
    const bandY = 16, bandH = 8;
    // phase band of the focused UAV
    const N = run.N, f = this.focus;
    let k0 = 0;
    for (let k = 1; k <= run.M; k++) {
      if (k === run.M || run.phase[k * N + f] !== run.phase[k0 * N + f]) {
        const x0 = this.xOf(run.t[k0]), x1 = this.xOf(run.t[Math.min(k, run.M - 1)]);
        c.fillStyle = phaseColor(run.phaseNames[run.phase[k0 * N + f]]);
        c.globalAlpha = 0.75;
        c.fillRect(x0, bandY, Math.max(x1 - x0, 1), bandH);
        k0 = k;
      }
    }
    c.globalAlpha = 1;
    c.strokeStyle = THEME.axis;
    c.strokeRect(this.x0 + 0.5, bandY + 0.5, this.w, bandH);
    // time ticks
    c.font = THEME.font;
    c.fillStyle = THEME.dim;
    c.textAlign = 'center';
    c.textBaseline = 'top';
    for (const t of ticks(run.tFirst, run.tLast, Math.max(2, Math.floor(w / 90)))) {
      const x = Math.round(this.xOf(t)) + 0.5;
      c.fillRect(x - 0.5, bandY + bandH, 1, 3);
      c.textAlign = x > w - 14 ? 'right' : x < 14 ? 'left' : 'center';
      c.fillText(fmtTick(t), x, bandY + bandH + 3);
    }
    // events: phase changes as thin ticks under the band, the rest as glyphs above it
    const phases = this.events.filter((e) => e.type === 'phase');
    c.globalAlpha = phases.length > 200 ? 0.25 : 0.8;
    c.fillStyle = '#c9d1d9';
    for (const e of phases) c.fillRect(Math.round(this.xOf(e.t_s)), bandY - 3, 1, 3);
    c.globalAlpha = 1;
    const order = ['waypoint', 'warning', 'reslotted', 'arrival', 'formation_change', 'disperse', 'assembled', 'lost', 'collision'];
    const others = this.events.filter((e) => e.type !== 'phase').sort((a, b) => order.indexOf(a.type) - order.indexOf(b.type));
    for (const e of others) {
      const g = GLYPH[e.type] || { color: '#8593a4', shape: 'tick' };
      const x = this.xOf(e.t_s), y = 7;
      c.fillStyle = g.color;
      c.strokeStyle = g.color;
      c.beginPath();
      if (g.shape === 'tri') { c.moveTo(x, y + 5); c.lineTo(x - 5, y - 4); c.lineTo(x + 5, y - 4); c.fill(); c.fillRect(x - 0.75, bandY, 1.5, bandH); }
      else if (g.shape === 'diamond') { c.moveTo(x, y - 5); c.lineTo(x + 4, y); c.lineTo(x, y + 5); c.lineTo(x - 4, y); c.fill(); }
      else if (g.shape === 'square') { c.fillRect(x - 3.5, y - 3.5, 7, 7); }
      else if (g.shape === 'x') { c.lineWidth = 2; c.moveTo(x - 4, y - 4); c.lineTo(x + 4, y + 4); c.moveTo(x + 4, y - 4); c.lineTo(x - 4, y + 4); c.stroke(); }
      else { c.fillRect(x - 0.75, y - 5, 1.5, 10); }
    }
    this.bgValid = true;
  }

  // the track is drawn only when it changes; the play head is a DOM element moved each frame
  draw(st) {
    const { ctx, w, h } = fitCanvas(this.canvas);
    this.w = Math.max(w - 2 * this.x0, 10);
    const dpr = this.canvas.width / Math.max(w, 1);
    if (!this.bgValid || this.drawnW !== this.canvas.width || this.drawnH !== this.canvas.height) {
      this.drawBackground(w, h, dpr);
      ctx.clearRect(0, 0, w, h);
      if (this.bg.width && this.bg.height) ctx.drawImage(this.bg, 0, 0, w, h);
      this.drawnW = this.canvas.width;
      this.drawnH = this.canvas.height;
    }
    this.head.style.transform = `translateX(${this.xOf(st.t).toFixed(1)}px)`;
  }

  rect() {
    const r = this.canvas.getBoundingClientRect();
    return { left: r.left + this.x0, top: r.top, width: this.w, height: r.height, t0_s: this.run.tFirst, t1_s: this.run.tLast };
  }
}
