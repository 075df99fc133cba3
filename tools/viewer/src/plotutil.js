// plotutil.js: small helpers shared by the 2-D canvases (timeline, charts)
import { niceStep } from './scene3d.js';

// a canvas whose backing store follows its CSS size and the device pixel ratio
export function fitCanvas(canvas) {
  const r = canvas.getBoundingClientRect();
  const dpr = Math.min(window.devicePixelRatio || 1, 2);
  const w = Math.max(1, Math.round(r.width * dpr));
  const h = Math.max(1, Math.round(r.height * dpr));
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return { ctx, w: r.width, h: r.height };
}

// tick values covering [a, b] with about `n` steps
export function ticks(a, b, n) {
  if (!(b > a)) return [a];
  const s = niceStep((b - a) / n);
  const out = [];
  for (let v = Math.ceil(a / s) * s; v <= b + s * 1e-9; v += s) out.push(Math.abs(v) < s * 1e-9 ? 0 : v);
  return out;
}

export function fmtTick(v) {
  const a = Math.abs(v);
  if (a >= 1e4) return `${(v / 1000).toFixed(0)}k`;
  if (a >= 1000) return `${(v / 1000).toFixed(1).replace(/\.0$/, '')}k`;
  if (a >= 1 || a === 0) return `${+v.toFixed(1)}`;
  return `${+v.toPrecision(2)}`;
}

export const PHASE_COLORS = {
  assemble: '#d29922',
  formation: '#3fb950',
  disperse: '#58a6ff',
  loiter: '#a371f7',
  lost: '#ff7b72',
  removed: '#6e7681',
};
export function phaseColor(name) {
  return PHASE_COLORS[name] || '#6e7681';
}

export const THEME = {
  text: '#d5dde7',
  dim: '#8593a4',
  grid: '#263040',
  axis: '#3a4656',
  cursor: '#ffffff',
  bad: '#ff4d4f',
  font: '11px system-ui, -apple-system, "Segoe UI", "DejaVu Sans", Roboto, sans-serif',
  mono: '11px ui-monospace, "DejaVu Sans Mono", Menlo, Consolas, monospace',
};
