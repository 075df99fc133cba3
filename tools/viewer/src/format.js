// format.js: numbers as the info panel and the clock show them
export const DEG = 180 / Math.PI;

export function fixed(v, d = 1) {
  return Number.isFinite(v) ? v.toFixed(d) : '-';
}

// an angle in degrees and radians; yaw wrapped into (-180, 180]
export function angle(rad, wrap = false) {
  if (!Number.isFinite(rad)) return '-';
  let r = rad;
  if (wrap) {
    r = Math.atan2(Math.sin(rad), Math.cos(rad));
  }
  return `${(r * DEG).toFixed(1)}\u00b0  ${r.toFixed(3)} rad`;
}

// decimals enough to tell samples dt apart
export function timeDecimals(dt) {
  if (!(dt > 0)) return 2;
  return Math.min(4, Math.max(1, Math.ceil(-Math.log10(dt) - 1e-9)));
}

export function metres(v) {
  if (!Number.isFinite(v)) return '-';
  return Math.abs(v) >= 10000 ? `${(v / 1000).toFixed(2)} km` : `${v.toFixed(1)} m`;
}
