// main.js: the replay viewer's entry point. Reads the run from #uavsim-data, builds the
// 3-D scene, the transport bar, the charts and the side panel, runs the animation loop and
// publishes window.uavsimViewer (hook.js). Nothing is fetched: the page is self-contained.
import './frames.js'; // first: sets three.js's up axis to +z before any object exists
import * as THREE from 'three';
import { loadData, terrainHeight } from './data.js';
import { State } from './interp.js';
import { buildStatic } from './scene3d.js';
import { Fleet, worldPerPixel, MANY } from './fleet.js';
import { Cameras } from './cameras.js';
import { makeCharts } from './charts.js';
import { Timeline } from './timeline.js';
import { angle, fixed, metres, timeDecimals } from './format.js';
import { phaseColor } from './plotutil.js';
import { installHook } from './hook.js';

const SPEEDS = [0.25, 0.5, 1, 2, 4, 8, 16, 32];
const TRAILS = [0, 5, 10, 20, 30, 60, 120, Infinity]; // seconds; the last is the whole run
const LABEL_MAX = 40; // id labels in 3-D up to this many UAVs
const $ = (id) => document.getElementById(id);
// milliseconds since navigation start at each stage of loading (stats().load_stages)
const stages = {};
const mark = (name) => (stages[name] = Math.round(performance.now()));

// true when a WebGL context runs on a CPU rasteriser (SwiftShader, llvmpipe)
function isSoftwareGL(gl) {
  const ext = gl.getExtension('WEBGL_debug_renderer_info');
  const name = String(gl.getParameter(ext ? ext.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
  return /swiftshader|llvmpipe|software|softpipe/i.test(name);
}

// the renderer: multisampled on a GPU, not on a software rasteriser, where MSAA triples the
// fill cost (the context is made once without it, and again with it only on a GPU)
function makeRenderer(canvas, wantAA) {
  let r = new THREE.WebGLRenderer({ canvas, antialias: false, alpha: false, powerPreference: 'high-performance' });
  const software = isSoftwareGL(r.getContext());
  if (wantAA && !software) {
    r.dispose();
    r.forceContextLoss();
    const fresh = canvas.cloneNode();
    canvas.replaceWith(fresh);
    canvas = fresh;
    r = new THREE.WebGLRenderer({ canvas, antialias: true, alpha: false, powerPreference: 'high-performance' });
  }
  return { renderer: r, canvas, software };
}

class App {
  constructor(run, made) {
    this.run = run;
    this.state = new State(run).set(run.tFirst);
    this.scratch = new State(run);
    this.playing = false;
    this.speed = 4;
    this.selected = -1;
    this.dirty = true;
    this.frames = [];
    this.fps = 0;
    this.lastDrawCalls = 0;
    this.renderScale = 1;

    // renderer and scene
    this.renderer = made.renderer;
    this.canvas = made.canvas;
    this.software = made.software;
    const canvas = this.canvas;
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(0x0b0f14, 1);
    this.scene = new THREE.Scene();
    this.scene.add(new THREE.HemisphereLight(0xe6eeff, 0x3a3f47, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(-0.45, -0.35, 0.82);
    this.scene.add(sun);
    mark('renderer');
    this.statics = buildStatic(run, { maxTerrainCells: run.N > MANY ? 48 : 96 });
    this.scene.add(this.statics.root);
    mark('statics');
    this.fleet = new Fleet(run, this.statics);
    mark('fleet');
    this.fleet.setHits(this.collisionMarkers());
    this.scene.add(this.fleet.group);
    this.cams = new Cameras(canvas, this.statics, () => (this.dirty = true));
    this.layers = {
      aircraft: this.fleet.layers.aircraft,
      trails: this.fleet.layers.trails,
      slots: this.fleet.layers.slots,
      drops: this.fleet.layers.drops,
      spheres: this.fleet.layers.spheres,
      targets: this.statics.layers.targets,
      route: this.statics.layers.route,
    };
    this.labelsOn = run.N <= LABEL_MAX;
    this.layers.drops.visible = run.N <= 50;
    this.layers.spheres.visible = false;

    mark('cameras');
    this.buildHeader();
    this.buildControls();
    this.buildLabels();
    this.charts = makeCharts(run, this.fleet.hitList, (t) => (t === null ? (this.dirty = true) : this.seek(t)));
    mark('charts');
    this.timeline = new Timeline(run, $('timeline'), $('tl-tip'), (t) => this.seek(t));
    this.buildPicking();
    this.buildKeys();

    const view = $('view3d');
    const resize = () => {
      const r = view.getBoundingClientRect();
      this.renderer.setSize(Math.max(r.width, 1), Math.max(r.height, 1), false);
      this.cams.setSize(r.width, r.height);
      this.viewW = r.width;
      this.viewH = r.height;
      this.charts.slot.invalidate();
      this.charts.sep.invalidate();
      this.timeline.bgValid = false;
      this.dirty = true;
    };
    resize();
    new ResizeObserver(() => {
      resize();
      this.draw();
    }).observe(view);
    mark('ui');
    this.renderer.compile(this.scene, this.cams.camera);
    mark('shaders');
    this.setCamera('overview');
  }

  // where collisions happened: the pair's midpoint (or the UAV) at the event time
  collisionMarkers() {
    const run = this.run;
    const st = this.scratch;
    const list = [];
    for (const e of run.events) {
      if (e.type !== 'collision' || !Number.isFinite(e.t_s)) continue;
      let who = Array.isArray(e.uavs) ? e.uavs : e.uav !== undefined ? [e.uav] : [];
      let idx = who.map((id) => run.idIndex.get(String(id))).filter((i) => i !== undefined);
      if (!idx.length && Array.isArray(e.uav_index)) idx = e.uav_index.filter((i) => i >= 0 && i < run.N);
      if (!idx.length) continue;
      st.set(e.t_s);
      const p = [0, 0, 0];
      for (const i of idx) for (let a = 0; a < 3; a++) p[a] += st.pos[i * 3 + a] / idx.length;
      list.push({ t_s: e.t_s, pos: p, r: Math.max(...idx.map((i) => run.radius[i])), separation_m: e.separation_m, uavs: idx });
    }
    return list;
  }

  buildHeader() {
    const run = this.run;
    const sc = run.scene;
    const title = $('title');
    title.textContent = '';
    const b = document.createElement('b');
    b.textContent = sc.scene || sc.name || run.raw.run_dir || 'run';
    title.appendChild(b);
    if (sc.description) title.appendChild(document.createTextNode(` \u2014 ${sc.description}`));
    title.title = `${run.raw.run_dir || ''}  (${run.raw.generator || ''})`;
    const badges = $('badges');
    const add = (text, cls = '', tip = '') => {
      const s = document.createElement('span');
      s.className = `badge ${cls}`;
      s.textContent = text;
      if (tip) s.title = tip;
      badges.appendChild(s);
    };
    add(`${run.N} UAV${run.N > 1 ? 's' : ''}`);
    if (sc.model) add(`model ${sc.model}`);
    if (sc.avoidance) add(`avoid ${sc.avoidance}`);
    const m = run.metrics;
    if (m) {
      const hits = (m.collisions || 0) + (m.terrain_collisions || 0) + (m.obstacle_collisions || 0);
      add(`${hits} collision${hits === 1 ? '' : 's'}`, hits ? 'bad' : 'good', `uav ${m.collisions}, terrain ${m.terrain_collisions}, obstacle ${m.obstacle_collisions}`);
      if (Number.isFinite(m.min_separation_m)) add(`min sep ${fixed(m.min_separation_m)} m`, m.min_separation_m < 2 * run.radiusMax ? 'bad' : '', Array.isArray(m.min_separation_pair) ? `${m.min_separation_pair.join(' - ')} at t = ${fixed(m.min_separation_time_s, 2)} s (continuous time)` : '');
      if (Number.isFinite(m.assembly_time_s)) add(`assembled ${fixed(m.assembly_time_s)} s`);
      if (m.completed === false) add('incomplete run', 'warn');
    }
    const dec = run.decimation;
    if (dec.every > 1) {
      const d = $('decimated');
      d.textContent = `decimated: 1 sample per ${dec.every} ticks (${dec.samples} of ${dec.ticks_in_run}, ${dec.reason}), interpolated between`;
      d.hidden = false;
    }
  }

  buildControls() {
    const run = this.run;
    // transport
    $('play').addEventListener('click', () => this.togglePlay());
    const sp = $('speed');
    for (const s of SPEEDS) {
      const o = document.createElement('option');
      o.value = String(s);
      o.textContent = `${s}x`;
      sp.appendChild(o);
    }
    sp.value = String(this.speed);
    sp.addEventListener('change', () => this.setSpeed(+sp.value));
    // cameras
    for (const b of document.querySelectorAll('[data-cam]')) b.addEventListener('click', () => this.setCamera(b.dataset.cam));
    const fol = $('follow');
    const none = document.createElement('option');
    none.value = '';
    none.textContent = '(selected UAV)';
    fol.appendChild(none);
    run.ids.forEach((id) => {
      const o = document.createElement('option');
      o.value = id;
      o.textContent = id;
      fol.appendChild(o);
    });
    fol.addEventListener('change', () => {
      if (fol.value) {
        this.select(fol.value);
        this.setCamera('chase');
      }
    });
    // display
    const tr = $('trail');
    tr.value = String(run.N > 100 ? 2 : 4);
    const setTrail = () => {
      const s = TRAILS[+tr.value];
      this.fleet.setTrailSeconds(s);
      $('trail-val').textContent = s === Infinity ? 'all' : s === 0 ? 'off' : `${s} s`;
      this.dirty = true;
    };
    tr.addEventListener('input', setTrail);
    setTrail();
    for (const cb of document.querySelectorAll('[data-layer]')) {
      const name = cb.dataset.layer;
      cb.checked = name === 'labels' ? this.labelsOn : this.layers[name].visible;
      cb.addEventListener('change', () => this.setLayers({ [name]: cb.checked }));
    }
    // selected UAV: a table built once, its cells rewritten each frame
    const info = $('info');
    info.textContent = '';
    this.infoEl = document.createElement('div');
    const head = document.createElement('div');
    head.className = 'id';
    this.infoSwatch = document.createElement('span');
    this.infoSwatch.className = 'swatch';
    this.infoId = document.createElement('span');
    head.append(this.infoSwatch, this.infoId);
    const table = document.createElement('table');
    this.cells = {};
    for (const [key, label] of [
      ['role', 'role'], ['phase', 'phase'], ['speed', 'speed'], ['alt', 'altitude z'], ['agl', 'above ground'],
      ['pitch', 'pitch'], ['yaw', 'yaw'], ['trend', 'trend f'], ['slot', 'slot error'], ['target', 'to target'],
      ['nearest', 'nearest'], ['pos', 'x, y'],
    ]) {
      const trow = table.insertRow();
      trow.insertCell().textContent = label;
      this.cells[key] = trow.insertCell();
      this.cells[key].dataset.key = key;
    }
    this.infoEl.append(head, table);
    this.infoEmpty = document.createElement('div');
    this.infoEmpty.className = 'dim';
    this.infoEmpty.textContent = 'nothing selected';
    info.append(this.infoEmpty, this.infoEl);
    this.infoEl.hidden = true;
  }

  buildLabels() {
    const box = $('labels');
    this.labelEls = [];
    if (this.run.N <= LABEL_MAX) {
      this.run.ids.forEach((id, i) => {
        const d = document.createElement('div');
        d.className = 'lbl';
        d.textContent = id;
        d.style.color = this.run.colors[i];
        box.appendChild(d);
        this.labelEls.push(d);
      });
    }
    this.staticLabelEls = this.statics.labels.map((l) => {
      const d = document.createElement('div');
      d.className = `lbl ${l.cls}`;
      d.textContent = l.text;
      box.appendChild(d);
      return { el: d, pos: new THREE.Vector3(...l.pos), dy: l.dy || 0 };
    });
    this.selLabel = document.createElement('div');
    this.selLabel.className = 'lbl';
    this.selRing = document.createElement('div');
    this.selRing.className = 'sel-ring';
    box.append(this.selRing, this.selLabel);
    this.selRing.hidden = this.selLabel.hidden = true;
  }

  buildPicking() {
    let down = null;
    this.canvas.addEventListener('pointerdown', (e) => (down = [e.clientX, e.clientY]));
    this.canvas.addEventListener('pointerup', (e) => {
      if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return;
      const r = this.canvas.getBoundingClientRect();
      const i = this.pick(e.clientX - r.left, e.clientY - r.top, 16);
      this.select(i >= 0 ? this.run.ids[i] : null);
      $('view3d').focus();
    });
  }

  // the UAV drawn nearest to canvas pixel (x, y), within r CSS pixels; -1 if none
  pick(x, y, r) {
    const cam = this.cams.camera;
    cam.updateMatrixWorld();
    const v = new THREE.Vector3();
    let best = -1, bd = r * r;
    for (let i = 0; i < this.run.N; i++) {
      const px = this.projectIndex(i, v, cam);
      if (!px) continue;
      const d = (px[0] - x) ** 2 + (px[1] - y) ** 2;
      if (d < bd) { bd = d; best = i; }
    }
    return best;
  }

  // canvas CSS pixel of UAV i now, or null when behind the camera or outside the canvas
  projectIndex(i, v = new THREE.Vector3(), cam = this.cams.camera) {
    const p = this.state.pos;
    v.set(p[i * 3], p[i * 3 + 1], p[i * 3 + 2]).project(cam);
    if (!(v.z >= -1 && v.z <= 1)) return null;
    const x = ((v.x + 1) / 2) * this.viewW, y = ((1 - v.y) / 2) * this.viewH;
    if (x < 0 || y < 0 || x > this.viewW || y > this.viewH) return null;
    return [x, y];
  }

  buildKeys() {
    window.addEventListener('keydown', (e) => {
      if (e.target && (e.target.tagName === 'INPUT' && e.target.type !== 'range' && e.target.type !== 'checkbox' || e.target.tagName === 'SELECT')) return;
      const run = this.run;
      let used = true;
      switch (e.key) {
        case ' ': this.togglePlay(); break;
        case 'ArrowRight': this.step(e.shiftKey ? 10 : 1, e.shiftKey); break;
        case 'ArrowLeft': this.step(e.shiftKey ? -10 : -1, e.shiftKey); break;
        case 'ArrowUp': this.setSpeed(SPEEDS[Math.min(SPEEDS.indexOf(this.speed) + 1, SPEEDS.length - 1)]); break;
        case 'ArrowDown': this.setSpeed(SPEEDS[Math.max(SPEEDS.indexOf(this.speed) - 1, 0)]); break;
        case 'Home': this.seek(run.tFirst); break;
        case 'End': this.seek(run.tLast); break;
        case 'o': case 'O': this.setCamera('overview'); break;
        case 'f': case 'F': this.setCamera('frame-all'); break;
        case 't': case 'T': this.setCamera('top'); break;
        case 'c': case 'C': this.setCamera('chase'); break;
        case 'Escape': this.select(null); break;
        default: used = false;
      }
      if (used) e.preventDefault();
    });
  }

  // one sample (or `n` seconds when bySeconds) forward or back
  step(n, bySeconds) {
    const run = this.run;
    this.pause();
    if (bySeconds) return this.seek(this.state.t + n);
    const st = this.state;
    const onSample = st.a === 0;
    let k = n > 0 ? st.k + 1 : onSample ? st.k - 1 : st.k;
    k = Math.min(Math.max(k, 0), run.M - 1);
    this.seek(run.t[k]);
  }

  togglePlay() {
    if (this.playing) this.pause();
    else this.play();
  }

  play() {
    if (this.state.t >= this.run.tLast) this.seek(this.run.tFirst);
    this.playing = true;
    this.lastTick = performance.now();
    $('play').innerHTML = '&#10074;&#10074;';
    this.dirty = true;
  }

  pause() {
    this.playing = false;
    if (this.software && this.renderScale !== 1) this.setRenderScale(1, Math.min(window.devicePixelRatio || 1, 2));
    $('play').innerHTML = '&#9654;';
    this.dirty = true;
  }

  setSpeed(s) {
    if (!SPEEDS.includes(s)) throw new Error(`speed must be one of ${SPEEDS.join(', ')}`);
    this.speed = s;
    $('speed').value = String(s);
    this.dirty = true;
  }

  seek(t) {
    this.state.set(+t);
    this.dirty = true;
    this.draw();
  }

  select(id) {
    const i = id === null || id === undefined ? -1 : this.run.idIndex.get(String(id));
    if (i === undefined) throw new Error(`no UAV with id ${JSON.stringify(id)}`);
    this.selected = i;
    this.charts.slot.setSelected(i);
    this.charts.sep.setSelected(i);
    this.timeline.setFocus(i);
    if (i < 0 && this.cams.mode === 'chase') this.setCamera('orbit');
    else if (i >= 0 && this.cams.mode === 'chase') this.cams.startChase(i, this.fleet.span[i]);
    $('follow').value = i >= 0 ? this.run.ids[i] : '';
    this.draw();
  }

  setCamera(mode) {
    const cams = this.cams;
    for (const b of document.querySelectorAll('[data-cam]')) b.classList.remove('on');
    const on = (m) => {
      const b = document.querySelector(`[data-cam="${m}"]`);
      if (b) b.classList.add('on');
    };
    const hint = $('camhint');
    if (mode === 'overview') {
      cams.setMode('orbit');
      cams.frameBox(this.statics.bounds);
      on('overview');
      hint.textContent = 'drag orbit \u00b7 right-drag pan \u00b7 wheel zoom';
    } else if (mode === 'frame-all') {
      cams.setMode('orbit');
      cams.frameBox(this.currentBox());
      on('frame-all');
      hint.textContent = 'drag orbit \u00b7 right-drag pan \u00b7 wheel zoom';
    } else if (mode === 'orbit') {
      cams.setMode('orbit');
      hint.textContent = 'drag orbit \u00b7 right-drag pan \u00b7 wheel zoom';
    } else if (mode === 'top') {
      cams.setMode('top');
      cams.topView(this.statics.bounds);
      on('top');
      hint.textContent = 'plan view, north up \u00b7 drag pan \u00b7 wheel zoom';
    } else if (mode === 'chase') {
      let i = this.selected;
      if (i < 0) i = Math.max(this.run.roles.indexOf('leader'), 0);
      if (this.selected !== i) this.select(this.run.ids[i]);
      cams.startChase(i, this.fleet.span[i]);
      on('chase');
      hint.textContent = `chasing ${this.run.ids[i]} \u00b7 drag to look around`;
    } else {
      throw new Error(`camera mode must be overview, frame-all, orbit, top or chase, not ${JSON.stringify(mode)}`);
    }
    this.dirty = true;
    this.draw();
  }

  // every UAV now, with a margin of a few wingspans
  currentBox() {
    const b = new THREE.Box3();
    const p = this.state.pos;
    const v = new THREE.Vector3();
    for (let i = 0; i < this.run.N; i++) b.expandByPoint(v.set(p[i * 3], p[i * 3 + 1], p[i * 3 + 2]));
    b.expandByScalar(Math.max(this.run.radiusMax * 6, 150));
    return b;
  }

  setLayers(obj) {
    for (const [name, on] of Object.entries(obj)) {
      if (name === 'labels') this.labelsOn = !!on;
      else if (this.layers[name]) this.layers[name].visible = !!on;
      else throw new Error(`no layer ${JSON.stringify(name)}; layers: ${[...Object.keys(this.layers), 'labels'].join(', ')}`);
      const cb = document.querySelector(`[data-layer="${name}"]`);
      if (cb) cb.checked = !!on;
    }
    this.dirty = true;
    this.draw();
  }

  // the information shown for the selected UAV (also the hook's selected())
  info() {
    const i = this.selected;
    if (i < 0) return null;
    const run = this.run, st = this.state;
    const [x, y, z] = st.worldPos(i);
    const ph = run.phaseNames[st.phase(i)] ?? String(st.phase(i));
    const f = st.trend(i);
    const j = st.nearest(i);
    const g = st.target;
    const dTarget = Math.hypot(st.pos[i * 3] - g[i * 3], st.pos[i * 3 + 1] - g[i * 3 + 1], st.pos[i * 3 + 2] - g[i * 3 + 2]);
    const inSlot = run.isWing[i] && this.fleet.slotPhase[st.phase(i)] === 1;
    const ground = terrainHeight(run, x, y);
    return {
      id: run.ids[i],
      index: i,
      role: run.roles[i],
      t_s: st.t,
      phase: ph,
      pos_m: [x, y, z],
      altitude_m: z,
      agl_m: ground === null ? null : z - ground,
      speed_mps: st.speed(i),
      pitch_rad: st.pitch[i],
      pitch_deg: st.pitch[i] * (180 / Math.PI),
      yaw_rad: st.yaw[i],
      yaw_deg: st.yaw[i] * (180 / Math.PI),
      trend: f,
      slot_error_m: inSlot ? dTarget : null,
      target_distance_m: dTarget,
      nearest_id: j >= 0 ? run.ids[j] : null,
      nearest_m: j >= 0 ? st.distance(i, j) : null,
    };
  }

  updateInfo() {
    const info = this.info();
    this.infoEl.hidden = !info;
    this.infoEmpty.hidden = !!info;
    if (!info) return;
    const c = this.cells;
    const set = (k, v) => {
      if (c[k].textContent !== v) c[k].textContent = v;
    };
    this.infoSwatch.style.background = this.run.colors[info.index];
    if (this.infoId.textContent !== info.id) this.infoId.textContent = info.id;
    set('role', `${info.role} #${info.index}`);
    set('phase', info.phase);
    c.phase.style.color = phaseColor(info.phase);
    set('speed', `${fixed(info.speed_mps)} m/s`);
    set('alt', `${fixed(info.altitude_m)} m`);
    set('agl', info.agl_m === null ? '-' : `${fixed(info.agl_m)} m`);
    set('pitch', angle(info.pitch_rad));
    set('yaw', angle(info.yaw_rad, true));
    const sym = (v) => (v > 0 ? '+1' : v < 0 ? '\u22121' : '0');
    const key = info.trend.join(',');
    if (c.trend.dataset.v !== key) {
      c.trend.dataset.v = key;
      c.trend.textContent = '';
      const box = document.createElement('span');
      box.className = 'trend';
      const names = ['f_l: speed', 'f_pitch: nose up(+)/down(-)', 'f_yaw: left(+)/right(-)'];
      info.trend.forEach((v, a) => {
        const s = document.createElement('span');
        s.className = v > 0 ? 'p' : v < 0 ? 'n' : '';
        s.textContent = sym(v);
        s.title = names[a];
        box.appendChild(s);
      });
      c.trend.appendChild(box);
    }
    set('slot', info.slot_error_m === null ? '-' : `${fixed(info.slot_error_m, 2)} m`);
    set('target', metres(info.target_distance_m));
    set('nearest', info.nearest_id === null ? 'alone' : `${info.nearest_id}  ${fixed(info.nearest_m)} m`);
    set('pos', `${fixed(info.pos_m[0], 0)}, ${fixed(info.pos_m[1], 0)}`);
  }

  // overlays: labels, the selection ring, scale bar, north arrow, clock
  updateOverlays() {
    const cam = this.cams.camera;
    const v = this.tmpVector || (this.tmpVector = new THREE.Vector3());
    const place = (el, px, dy = 0) => {
      if (!px) {
        if (!el.hidden) el.hidden = true;
        return;
      }
      if (el.hidden) el.hidden = false;
      el.style.transform = `translate(${px[0].toFixed(1)}px, ${(px[1] + dy).toFixed(1)}px) translate(-50%, -50%)`;
    };
    const showLabels = this.labelsOn;
    // id labels, skipping any that would land on one already placed (the selected UAV first)
    const placed = [];
    const free = (px) => px && placed.every((q) => Math.abs(q[0] - px[0]) > 44 || Math.abs(q[1] - px[1]) > 14);
    if (this.selected >= 0) {
      const px = this.projectIndex(this.selected, v, cam);
      if (px) placed.push([px[0], px[1] - 26]);
    }
    this.labelEls.forEach((el, i) => {
      let px = showLabels && i !== this.selected ? this.projectIndex(i, v, cam) : null;
      if (px) px = [px[0], px[1] - 16];
      if (!free(px)) px = null;
      if (px) placed.push(px);
      place(el, px);
    });
    for (const l of this.staticLabelEls) {
      v.copy(l.pos).project(cam);
      const ok = v.z >= -1 && v.z <= 1 && this.layers.route.visible && showLabels;
      place(l.el, ok ? [((v.x + 1) / 2) * this.viewW, ((1 - v.y) / 2) * this.viewH] : null, l.dy);
    }
    if (this.selected >= 0) {
      const px = this.projectIndex(this.selected, v, cam);
      // the ring finds the selection in a crowd; chasing it, the camera already does
      place(this.selRing, px && this.cams.mode !== 'chase' ? [px[0] + 17, px[1] + 17] : null);
      this.selRing.style.borderColor = this.run.colors[this.selected];
      if (this.selLabel.textContent !== this.run.ids[this.selected]) this.selLabel.textContent = this.run.ids[this.selected];
      this.selLabel.style.color = '#ffffff';
      place(this.selLabel, px, -26);
    } else {
      this.selRing.hidden = this.selLabel.hidden = true;
    }
    // scale bar: a round length near 110 px at the view's centre
    const mpp = this.cams.metresPerPixel();
    const want = mpp * 110;
    const p10 = Math.pow(10, Math.floor(Math.log10(want)));
    const len = [1, 2, 5, 10].map((m) => m * p10).filter((l) => l <= want).pop() || p10;
    $('scalebar').firstChild.style.width = `${(len / mpp).toFixed(1)}px`;
    $('scalebar').lastChild.textContent = len >= 1000 ? `${len / 1000} km` : `${len} m`;
    $('north-needle').setAttribute('transform', `rotate(${((this.cams.northAngle() * 180) / Math.PI).toFixed(1)})`);
    // clock, in trajectory.csv's t_s
    const run = this.run;
    const d = timeDecimals(run.dtMin);
    const clock = $('clock');
    const text = `t = ${this.state.t.toFixed(d)} s`;
    if (clock.dataset.t !== text) {
      clock.dataset.t = text;
      clock.textContent = text;
      const s = document.createElement('span');
      s.className = 'dim';
      s.textContent = ` / ${run.tLast.toFixed(d)}`;
      clock.appendChild(s);
    }
  }

  // draw one frame now, synchronously
  draw() {
    const st = this.state;
    this.cams.update(st);
    const cam = this.cams.camera;
    cam.updateMatrixWorld();
    this.fleet.update(st, cam, this.viewH, this.renderer.getPixelRatio());
    this.scaleWaypointMarkers(cam);
    const tm = this.statics.layers.targets.userData.markers;
    if (tm) tm.commit(this.viewH * this.renderer.getPixelRatio(), this.renderer.getPixelRatio());
    this.renderer.render(this.scene, cam);
    this.lastDrawCalls = this.renderer.info.render.calls;
    this.updateOverlays();
    this.updateInfo();
    this.timeline.draw(st);
    this.charts.slot.draw(st);
    this.charts.sep.draw(st);
    this.dirty = false;
    this.frames.push(performance.now());
  }

  scaleWaypointMarkers(cam) {
    const m = this.tmpMatrix || (this.tmpMatrix = new THREE.Matrix4());
    this.statics.layers.route.children.forEach((o) => {
      if (!o.isInstancedMesh || !o.userData.centres) return;
      o.userData.centres.forEach((c, j) => {
        const s = Math.max(o.userData.worldSize, o.userData.minPx * worldPerPixel(cam, this.viewH, c[0], c[1], c[2]));
        m.makeScale(s, s, s).setPosition(c[0], c[1], c[2]);
        o.setMatrixAt(j, m);
      });
      o.instanceMatrix.needsUpdate = true;
    });
  }

  // the animation loop: advance time when playing, draw when anything changed
  // Software WebGL is fill-bound: while playing, the drawing buffer shrinks (down to half
  // the pixels per axis) until frames come in under ~30 ms, and grows back when there is
  // room; paused, seeking or driven by the hook, the page always draws at full resolution.
  adaptResolution(now) {
    if (!this.software) return;
    const full = Math.min(window.devicePixelRatio || 1, 2);
    if (!this.playing) {
      if (this.renderScale !== 1) this.setRenderScale(1, full);
      this.frameMs = null;
      return;
    }
    const dt = now - this.lastTick;
    if (!(dt > 0 && dt < 500)) return;
    this.frameMs = this.frameMs == null ? dt : this.frameMs * 0.85 + dt * 0.15;
    if (now - (this.lastScaleChange || 0) < 400) return;
    let s = this.renderScale;
    if (this.frameMs > 30 && s > 0.5) s = Math.max(0.5, s - 0.125);
    else if (this.frameMs < 20 && s < 1) s = Math.min(1, s + 0.125);
    if (s !== this.renderScale) {
      this.setRenderScale(s, full);
      this.lastScaleChange = now;
    }
  }

  setRenderScale(s, full) {
    this.renderScale = s;
    this.renderer.setPixelRatio(full * s);
    this.renderer.setSize(Math.max(this.viewW, 1), Math.max(this.viewH, 1), false);
    this.dirty = true;
  }

  tick(now) {
    this.adaptResolution(now);
    if (this.playing) {
      const dt = Math.min((now - this.lastTick) / 1000, 0.25);
      let t = this.state.t + dt * this.speed;
      if (t >= this.run.tLast) {
        t = this.run.tLast;
        this.pause();
      }
      this.state.set(t);
      this.dirty = true;
    }
    this.lastTick = now;
    if (this.dirty) this.draw();
    // frames drawn over the last second
    while (this.frames.length && this.frames[0] < now - 1000) this.frames.shift();
    this.fps = this.frames.length;
    requestAnimationFrame((n) => this.tick(n));
  }
}

function showError(msg) {
  const el = $('error');
  el.textContent = `This replay could not be shown:\n${msg}`;
  el.hidden = false;
}

function boot() {
  mark('script_start');
  let run;
  try {
    run = loadData();
    mark('data_decoded');
  } catch (e) {
    showError(e.message);
    installHook(null, e.message);
    console.error(`uavsim viewer: ${e.message}`);
    return;
  }
  let app;
  try {
    app = new App(run, early || makeRenderer($('gl'), run.N <= 300));
    mark('scene_built');
  } catch (e) {
    showError(`${e.message}\n${e.stack || ''}`);
    installHook(null, e.message);
    console.error(e);
    return;
  }
  app.draw();
  mark('first_draw');
  app.stages = stages;
  installHook(app, null);
  requestAnimationFrame((n) => {
    app.lastTick = n;
    app.tick(n);
  });
}

// The template puts this script before the data: while the (possibly tens of MB of) data
// still streams in, the WebGL context is made, which on a software rasteriser takes most
// of a second. Multisampling needs the UAV count, so this early context has none; boot()
// makes its own when the run is small and the GPU real.
let early = null;
if (document.readyState === 'loading') {
  const canvas = $('gl');
  if (canvas) {
    try {
      const r = new THREE.WebGLRenderer({ canvas, antialias: false, alpha: false, powerPreference: 'high-performance' });
      const software = isSoftwareGL(r.getContext());
      if (software) early = { renderer: r, canvas, software };
      else r.dispose(), r.forceContextLoss();
    } catch {
      early = null;
    }
  }
  mark('early_context');
  document.addEventListener('DOMContentLoaded', boot);
} else {
  boot();
}
