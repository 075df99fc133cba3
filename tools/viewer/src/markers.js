// markers.js: round screen-facing markers as GL points, one draw call for any number.
//
// Why points: under software WebGL (SwiftShader, which the headless tests and many
// remote desktops use) every triangle and line segment costs about a microsecond, so a
// wireframe sphere per UAV (120 segments) for 1000 UAVs alone would cost a frame budget.
// A point costs one primitive, and its fragment shader draws the circle. Each marker has
// a world radius (drawn at its projected size) and the layer a minimum size in CSS pixels.
import * as THREE from 'three';

const VS = `
  uniform float uViewportH;   // drawing buffer height, device pixels
  uniform float uMinPx;       // minimum diameter, device pixels
  attribute float aRadius;    // world radius, m; < 0 hides the marker
  attribute vec3 aColor;
  varying vec3 vColor;
  void main() {
    vColor = aColor;
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
    if (aRadius < 0.0) { gl_Position = vec4(2.0, 2.0, 2.0, 1.0); gl_PointSize = 0.0; return; }
    // projected diameter: 2 r * P[1][1] * (H / 2) / w, for perspective and orthographic cameras alike
    float px = aRadius * projectionMatrix[1][1] * uViewportH / gl_Position.w;
    gl_PointSize = max(px, uMinPx);
  }`;

// style: 0 ring with a faint fill, 1 ring with a centre dot, 2 filled disc with a bright rim,
// 3 a thin ring with a gap at four points (a slot: where a wingman should be), 4 a bare ring
const FS = `
  uniform float uStyle; uniform float uOpacity;
  varying vec3 vColor;
  void main() {
    vec2 q = gl_PointCoord * 2.0 - 1.0;
    float d = length(q);
    if (d > 1.0) discard;
    float w = fwidth(d) * 1.5 + 0.04;
    float ring = smoothstep(1.0 - 2.5 * w, 1.0 - 1.5 * w, d) * (1.0 - smoothstep(1.0 - w, 1.0, d));
    float a;
    if (uStyle < 0.5) a = max(ring, 0.10);
    else if (uStyle < 1.5) a = max(ring, 1.0 - smoothstep(0.16, 0.16 + w, d));
    else if (uStyle < 2.5) a = max(ring, 0.55);
    else if (uStyle > 3.5) a = ring;
    else {
      float gap = step(0.25, min(abs(q.x), abs(q.y)) / max(d, 1e-3));
      a = ring * gap + (1.0 - smoothstep(0.10, 0.10 + w, d));
    }
    gl_FragColor = vec4(vColor, a * uOpacity);
  }`;

export class Markers {
  // n markers; color(i) -> THREE.Color; style as above; minPx in CSS pixels
  constructor(n, color, { style = 0, minPx = 8, opacity = 1 } = {}) {
    this.n = n;
    const g = new THREE.BufferGeometry();
    this.pos = new THREE.BufferAttribute(new Float32Array(n * 3), 3);
    this.pos.setUsage(THREE.DynamicDrawUsage);
    this.radius = new THREE.BufferAttribute(new Float32Array(n).fill(-1), 1);
    this.radius.setUsage(THREE.DynamicDrawUsage);
    const col = new Float32Array(n * 3);
    for (let i = 0; i < n; i++) {
      const c = color(i);
      col[i * 3] = c.r; col[i * 3 + 1] = c.g; col[i * 3 + 2] = c.b;
    }
    this.color = new THREE.BufferAttribute(col, 3);
    g.setAttribute('position', this.pos);
    g.setAttribute('aRadius', this.radius);
    g.setAttribute('aColor', this.color);
    this.minPx = minPx;
    this.material = new THREE.ShaderMaterial({
      uniforms: {
        uViewportH: { value: 1 },
        uMinPx: { value: minPx },
        uStyle: { value: style },
        uOpacity: { value: opacity },
      },
      vertexShader: VS,
      fragmentShader: FS,
      transparent: true,
      depthWrite: false,
    });
    this.points = new THREE.Points(g, this.material);
    this.points.frustumCulled = false;
  }

  set(i, x, y, z, r) {
    const p = this.pos.array;
    p[i * 3] = x; p[i * 3 + 1] = y; p[i * 3 + 2] = z;
    this.radius.array[i] = r;
  }

  hide(i) {
    this.radius.array[i] = -1;
  }

  setColor(i, c) {
    const a = this.color.array;
    a[i * 3] = c.r; a[i * 3 + 1] = c.g; a[i * 3 + 2] = c.b;
    this.color.needsUpdate = true;
  }

  // after the set() calls of a frame; heightPx: drawing buffer height in device pixels, dpr
  commit(heightPx, dpr) {
    this.material.uniforms.uViewportH.value = heightPx;
    this.material.uniforms.uMinPx.value = this.minPx * dpr;
    this.pos.needsUpdate = true;
    this.radius.needsUpdate = true;
  }
}
