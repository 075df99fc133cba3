// cameras.js: orbit (free), overview, frame all, top (plan view, north up), chase.
//
// Two cameras: a perspective one driven by OrbitControls (orbit, overview, frame all,
// chase) and an orthographic one looking straight down with its own pan/zoom controls
// (top). Both are placed in the scene frame of frames.js (z up).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const FOV = 40;
// framing direction: from the south-south-west, 42 deg above the horizon
const VIEW_AZIMUTH = (-105 * Math.PI) / 180; // from +x (east) towards +y (north)
const VIEW_ELEVATION = (42 * Math.PI) / 180;
const Z = new THREE.Vector3(0, 0, 1);

export class Cameras {
  constructor(canvas, statics, onChange) {
    this.canvas = canvas;
    this.statics = statics;
    this.persp = new THREE.PerspectiveCamera(FOV, 1, 1, 1e6);
    this.persp.up.set(0, 0, 1);
    this.orbit = new OrbitControls(this.persp, canvas);
    this.orbit.zoomToCursor = true;
    this.orbit.screenSpacePanning = false; // pan along the ground, like a map
    this.orbit.maxPolarAngle = Math.PI * 0.495;
    this.top = new THREE.OrthographicCamera(-1, 1, 1, -1, 1, 1e6);
    this.top.up.set(0, 1, 0); // north is up on screen
    this.topControls = new OrbitControls(this.top, canvas);
    this.topControls.enableRotate = false;
    this.topControls.screenSpacePanning = true;
    this.topControls.zoomToCursor = true;
    this.topControls.enabled = false;
    this.orbit.addEventListener('change', onChange);
    this.topControls.addEventListener('change', onChange);
    this.mode = 'orbit';
    this.follow = -1; // chase: the UAV index followed
    this.chaseBody = null; // chase: camera offset in the followed UAV's yaw frame
    this.chaseYaw = 0;
    this.tmpP = new THREE.Vector3();
    this.tmpQ = new THREE.Vector3();
    this.aspect = 1;
    this.size = statics.bounds.getSize(new THREE.Vector3()).length() || 1000;
  }

  get camera() {
    return this.mode === 'top' ? this.top : this.persp;
  }

  setSize(w, h) {
    this.aspect = w / Math.max(h, 1);
    this.persp.aspect = this.aspect;
    this.persp.updateProjectionMatrix();
    this.height = h;
    this.setTopFrustum(this.topHalfH || 1000);
  }

  setTopFrustum(halfH) {
    this.topHalfH = halfH;
    const t = this.top;
    t.top = halfH; t.bottom = -halfH;
    t.left = -halfH * this.aspect; t.right = halfH * this.aspect;
    t.updateProjectionMatrix();
  }

  // the perspective camera from the standard direction, at the smallest distance that
  // keeps all 8 corners of `box` inside 92 % of the view
  frameBox(box) {
    const c = box.getCenter(new THREE.Vector3());
    const dir = new THREE.Vector3(Math.cos(VIEW_ELEVATION) * Math.cos(VIEW_AZIMUTH), Math.cos(VIEW_ELEVATION) * Math.sin(VIEW_AZIMUTH), Math.sin(VIEW_ELEVATION));
    const corners = [];
    for (let b = 0; b < 8; b++) corners.push(new THREE.Vector3(b & 1 ? box.max.x : box.min.x, b & 2 ? box.max.y : box.min.y, b & 4 ? box.max.z : box.min.z));
    const cam = this.persp;
    const fits = (d) => {
      cam.position.copy(c).addScaledVector(dir, d);
      cam.lookAt(c);
      this.clip(d);
      cam.updateMatrixWorld();
      const v = new THREE.Vector3();
      for (const p of corners) {
        v.copy(p).applyMatrix4(cam.matrixWorldInverse);
        if (v.z > -cam.near) return false;
        v.applyMatrix4(cam.projectionMatrix);
        if (Math.abs(v.x) > 0.92 || Math.abs(v.y) > 0.92) return false;
      }
      return true;
    };
    let lo = 1, hi = Math.max(box.getSize(new THREE.Vector3()).length(), 100) * 20;
    for (let it = 0; it < 40; it++) {
      const mid = Math.sqrt(lo * hi);
      if (fits(mid)) hi = mid; else lo = mid;
    }
    fits(hi);
    this.orbit.target.copy(c);
    this.orbit.update();
  }

  // near/far planes that follow the viewing distance (keeps depth precision at any zoom)
  clip(d) {
    this.persp.near = Math.max(0.5, d / 3000);
    this.persp.far = d * 12 + this.size * 4;
    this.persp.updateProjectionMatrix();
  }

  topView(box) {
    const c = box.getCenter(new THREE.Vector3());
    const s = box.getSize(new THREE.Vector3());
    this.top.position.set(c.x, c.y, box.max.z + this.size + 1000);
    this.top.lookAt(c.x, c.y, c.z);
    this.top.near = 1;
    this.top.far = box.max.z - this.statics.groundZ + this.size * 2 + 4000;
    this.top.zoom = 1;
    this.setTopFrustum(Math.max(s.y / 2, s.x / 2 / this.aspect, 200) * 1.1);
    this.topControls.target.set(c.x, c.y, c.z);
    this.topControls.update();
  }

  setMode(mode) {
    this.mode = mode;
    this.orbit.enabled = mode !== 'top';
    this.topControls.enabled = mode === 'top';
  }

  // called every frame before drawing: the chase camera follows, clip planes track distance
  update(st) {
    if (this.mode === 'chase' && this.follow >= 0) {
      const i = this.follow;
      const p = this.tmpP.set(st.pos[i * 3], st.pos[i * 3 + 1], st.pos[i * 3 + 2]);
      const yaw = st.yaw[i];
      const cam = this.persp;
      if (!this.chaseBody) {
        const D = this.chaseDistance;
        this.chaseBody = new THREE.Vector3(-D, 0, 0.32 * D);
      } else {
        // keep what the user did with the mouse: re-express the offset in the yaw frame
        this.chaseBody.copy(cam.position).sub(this.orbit.target).applyAxisAngle(Z, -this.chaseYaw);
      }
      this.chaseYaw = yaw;
      this.orbit.target.copy(p);
      cam.position.copy(p).add(this.tmpQ.copy(this.chaseBody).applyAxisAngle(Z, yaw));
      cam.lookAt(p);
    }
    if (this.mode !== 'top') this.clip(this.persp.position.distanceTo(this.orbit.target));
  }

  startChase(i, span) {
    this.follow = i;
    this.chaseBody = null;
    this.chaseDistance = Math.max(span * 7, 300);
    this.setMode('chase');
  }

  // metres per CSS pixel at the centre of the view (for the scale bar)
  metresPerPixel() {
    if (this.mode === 'top') return (this.top.top - this.top.bottom) / this.top.zoom / Math.max(this.height, 1);
    const d = this.persp.position.distanceTo(this.orbit.target);
    return (2 * d * Math.tan((FOV * Math.PI) / 360)) / Math.max(this.height, 1);
  }

  // the angle on screen (radians, clockwise from up) of world north at the view centre
  northAngle() {
    if (this.mode === 'top') return 0;
    const cam = this.persp;
    const t = this.orbit.target;
    const a = t.clone().project(cam);
    const b = t.clone().add(new THREE.Vector3(0, Math.max(this.metresPerPixel() * 50, 1), 0)).project(cam);
    return Math.atan2(b.x - a.x, (b.y - a.y) / this.aspect);
  }
}
