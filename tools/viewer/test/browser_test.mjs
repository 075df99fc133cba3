// browser_test.mjs --html FILE --run RUN_DIR --artifacts DIR
//
// Opens a `uavsim view` page in headless Chromium with the network off and checks that
// what the page shows matches the run's own files (trajectory.csv, run_scene.json):
//   - no console errors or page errors; no request other than file: and data: attempted
//   - the hook becomes ready; its ids and t_range_s are the run's
//   - after seek(t), at sample times and between them, every UAV's position equals
//     trajectory.csv linearly interpolated, within 0.5 m
//   - a screenshot at t differs from one at t + 30 s
//   - at each UAV's projected pixel the aircraft is drawn (the neighbourhood changes when
//     the aircraft layer is hidden)
//   - clicking the charts and the timeline seeks to the time under the pointer
//   - select(id) and a click on the aircraft show that UAV, with the CSV's phase and speed
//   - keyboard: End, Home, space
// Screenshots go to the artifacts folder. Prints one line per check, then
// "N passed, M failed"; exits 1 on any failure, 2 on bad arguments.
import fs from 'node:fs';
import path from 'node:path';
import { launch } from './browser.mjs';
import { decodePng } from './png.mjs';

function parseArgs() {
  const a = { html: null, run: null, artifacts: null };
  const v = process.argv.slice(2);
  for (let i = 0; i < v.length; i++) {
    const k = v[i].replace(/^--/, '');
    if (!(k in a) || i + 1 >= v.length) usage(`unknown or incomplete argument ${v[i]}`);
    a[k] = v[++i];
  }
  if (!a.html || !a.run || !a.artifacts) usage('--html, --run and --artifacts are all required');
  if (!fs.existsSync(a.html)) usage(`--html ${a.html}: no such file`);
  for (const f of ['trajectory.csv', 'run_scene.json']) if (!fs.existsSync(path.join(a.run, f))) usage(`--run ${a.run}: no ${f} in it`);
  fs.mkdirSync(a.artifacts, { recursive: true });
  return a;
}

function usage(msg) {
  console.error(`browser_test.mjs: ${msg}\nusage: node browser_test.mjs --html FILE --run RUN_DIR --artifacts DIR`);
  process.exit(2);
}

// trajectory.csv -> per UAV (scene order): t, x, y, z, speed, phase arrays
function readRun(dir) {
  const scene = JSON.parse(fs.readFileSync(path.join(dir, 'run_scene.json'), 'utf8'));
  const ids = scene.uavs.map((u) => String(u.id));
  const index = new Map(ids.map((id, i) => [id, i]));
  const text = fs.readFileSync(path.join(dir, 'trajectory.csv'), 'utf8');
  const lines = text.split('\n');
  const head = lines[0].trim().split(',');
  const col = (name) => {
    const c = head.indexOf(name);
    if (c < 0) throw new Error(`trajectory.csv has no column ${name} (header: ${lines[0]})`);
    return c;
  };
  const C = { t: col('t_s'), uav: col('uav'), x: col('x_m'), y: col('y_m'), z: col('z_m'), v: col('speed_mps'), ph: col('phase'), fl: col('f_l'), fp: col('f_pitch'), fy: col('f_yaw') };
  const per = ids.map(() => ({ t: [], x: [], y: [], z: [], v: [], ph: [], f: [] }));
  for (let l = 1; l < lines.length; l++) {
    if (!lines[l]) continue;
    const c = lines[l].split(',');
    // the uav column is the scene index today, the id later: accept both
    let i = index.get(c[C.uav]);
    if (i === undefined) i = Number(c[C.uav]);
    if (!(i >= 0 && i < ids.length)) throw new Error(`trajectory.csv line ${l + 1}: uav ${c[C.uav]} is neither an id nor an index of run_scene.json`);
    const p = per[i];
    p.t.push(+c[C.t]); p.x.push(+c[C.x]); p.y.push(+c[C.y]); p.z.push(+c[C.z]); p.v.push(+c[C.v]); p.ph.push(c[C.ph]);
    p.f.push([+c[C.fl], +c[C.fp], +c[C.fy]].join(','));
  }
  return { scene, ids, per };
}

// the value of series `s` at time t, linear between the rows listed in `rows` (row indices into s)
function interp(s, key, rows, t) {
  const T = s.t;
  let lo = 0, hi = rows.length - 1;
  if (t <= T[rows[0]]) return s[key][rows[0]];
  if (t >= T[rows[hi]]) return s[key][rows[hi]];
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (T[rows[mid]] <= t) lo = mid; else hi = mid;
  }
  const a = rows[lo], b = rows[hi];
  const f = (t - T[a]) / (T[b] - T[a]);
  return s[key][a] * (1 - f) + s[key][b] * f;
}

// index into rows of the last row at or before t
function rowBefore(s, rows, t) {
  let k = 0;
  while (k + 1 < rows.length && s.t[rows[k + 1]] <= t) k++;
  return rows[k];
}

const results = [];
function check(name, ok, detail = '') {
  results.push({ name, ok });
  console.log(`${ok ? 'ok  ' : 'FAIL'} - ${name}${detail ? `: ${detail}` : ''}`);
  return ok;
}

async function screenshot(page, file) {
  const buf = await page.screenshot({ path: file, type: 'png' });
  return decodePng(Buffer.from(buf));
}

// pixels of the canvas region that differ by more than `tol` in any channel
function diffCount(a, b, rect, tol = 24) {
  let n = 0;
  for (let y = Math.max(0, Math.floor(rect.top)); y < Math.min(a.height, rect.top + rect.height); y++) {
    for (let x = Math.max(0, Math.floor(rect.left)); x < Math.min(a.width, rect.left + rect.width); x++) {
      const o = (y * a.width + x) * 4;
      if (Math.abs(a.data[o] - b.data[o]) > tol || Math.abs(a.data[o + 1] - b.data[o + 1]) > tol || Math.abs(a.data[o + 2] - b.data[o + 2]) > tol) n++;
    }
  }
  return n;
}

async function main() {
  const args = parseArgs();
  const run = readRun(args.run);
  const art = (f) => path.join(args.artifacts, f);
  const { page, blocked, problems, close } = await launch({ width: 1400, height: 900 });
  try {
    const url = `file://${path.resolve(args.html)}`;
    await page.goto(url, { timeout: 180000 });
    let ready = true;
    try {
      await page.waitForFunction('window.uavsimViewer && (window.uavsimViewer.ready || window.uavsimViewer.error)', { timeout: 180000, polling: 50 });
    } catch {
      ready = false;
    }
    const err = ready ? await page.evaluate(() => window.uavsimViewer.error) : 'timed out';
    if (!check('hook ready', ready && !err, err ? `the page reports: ${err}` : '')) throw new Error('stop');
    await page.evaluate(() => window.uavsimViewer.setCamera('overview'));
    await screenshot(page, art('overview.png'));

    // ids and time range
    const hook = await page.evaluate(() => ({ ids: uavsimViewer.ids, t: uavsimViewer.t_range_s, dec: uavsimViewer.decimation, samples: uavsimViewer.sampleTimes() }));
    check('ids are run_scene.json\'s, in scene order', JSON.stringify(hook.ids) === JSON.stringify(run.ids), `page ${JSON.stringify(hook.ids.slice(0, 8))}, run ${JSON.stringify(run.ids.slice(0, 8))}`);
    const s0 = run.per[0];
    const tFirst = s0.t[0], tLast = s0.t[s0.t.length - 1];
    check('t_range_s is trajectory.csv\'s first and last t_s', Math.abs(hook.t[0] - tFirst) < 1e-9 && Math.abs(hook.t[1] - tLast) < 1e-9, `page ${hook.t}, csv [${tFirst}, ${tLast}]`);

    // the rows the page kept (all of them unless the packer decimated)
    const want = new Set(hook.samples);
    const rows = [];
    s0.t.forEach((t, r) => want.has(t) && rows.push(r));
    check('every page sample time is a trajectory.csv t_s', rows.length === hook.samples.length, `${hook.samples.length - rows.length} page sample times not in the CSV`);

    // positions at sample times and between them
    const dt = rows.length > 1 ? s0.t[rows[1]] - s0.t[rows[0]] : 1;
    const times = [tFirst, tLast];
    for (const f of [0.1, 0.3, 0.5, 0.7, 0.9]) {
      const r = rows[Math.floor(f * (rows.length - 2))];
      times.push(s0.t[r], s0.t[r] + 0.37 * dt, s0.t[r] + 0.5 * dt);
    }
    let worst = { d: 0 };
    for (const t of times) {
      const pos = await page.evaluate(async (tt) => {
        await uavsimViewer.seek(tt);
        return { t: uavsimViewer.time(), p: uavsimViewer.positions() };
      }, t);
      if (Math.abs(pos.t - t) > 1e-9) check(`time() after seek(${t})`, false, `time() = ${pos.t}`);
      run.ids.forEach((id, i) => {
        const s = run.per[i];
        const p = pos.p[id];
        if (!p) { worst = { d: Infinity, id, t }; return; }
        const d = Math.hypot(p[0] - interp(s, 'x', rows, t), p[1] - interp(s, 'y', rows, t), p[2] - interp(s, 'z', rows, t));
        if (!(d <= worst.d)) worst = { d, id, t, p, csv: [interp(s, 'x', rows, t), interp(s, 'y', rows, t), interp(s, 'z', rows, t)] };
      });
    }
    check(`positions() equal trajectory.csv interpolated at ${times.length} times x ${run.ids.length} UAVs (within 0.5 m)`, worst.d <= 0.5,
      `worst ${worst.d.toFixed(4)} m${worst.id ? ` (${worst.id} at t = ${worst.t}: page ${JSON.stringify(worst.p)}, csv ${JSON.stringify(worst.csv)})` : ''}`);

    // a screenshot at t differs from one at t + 30 s (same camera: frame all at t)
    const tA = Math.min(tFirst + 0.25 * (tLast - tFirst), Math.max(tFirst, tLast - 30));
    const tB = Math.min(tA + 30, tLast);
    await page.evaluate(async (t) => { await uavsimViewer.seek(t); await uavsimViewer.setCamera('overview'); }, tA);
    const canvas = await page.evaluate(() => uavsimViewer.canvasRect());
    const imgA = await screenshot(page, art(`t_${tA.toFixed(1)}.png`));
    await page.evaluate((t) => uavsimViewer.seek(t), tB);
    const imgB = await screenshot(page, art(`t_${tB.toFixed(1)}.png`));
    const nDiff = diffCount(imgA, imgB, canvas);
    check(`3-D view at t = ${tA.toFixed(1)} s differs from t = ${tB.toFixed(1)} s`, tB > tA && nDiff > 200, `${nDiff} pixels differ`);

    // each UAV is drawn where project() says: compare with the aircraft layer hidden
    for (const [t, cam] of [[tA, 'frame-all'], [tA, 'top'], [tB, 'chase']]) {
      await page.evaluate(async (tt, c) => { await uavsimViewer.select(null); await uavsimViewer.seek(tt); await uavsimViewer.setCamera(c); await uavsimViewer.setLayers({ labels: false }); }, t, cam);
      const px = await page.evaluate(() => Object.fromEntries(uavsimViewer.ids.map((id) => [id, uavsimViewer.project(id)])));
      const on = await screenshot(page, art(`aircraft_${cam}.png`));
      await page.evaluate(() => uavsimViewer.setLayers({ aircraft: false }));
      const off = await screenshot(page, art(`aircraft_${cam}_hidden.png`));
      await page.evaluate(() => uavsimViewer.setLayers({ aircraft: true, labels: true }));
      const missing = [];
      let shown = 0;
      for (const id of run.ids) {
        const p = px[id];
        if (!p) continue;
        shown++;
        const r = { left: canvas.left + p[0] - 3, top: canvas.top + p[1] - 3, width: 7, height: 7 };
        if (diffCount(on, off, r) === 0) missing.push(`${id} at (${p[0].toFixed(0)}, ${p[1].toFixed(0)})`);
      }
      const wantAll = cam !== 'chase';
      check(`${cam} camera: every UAV on screen is drawn at its projected pixel`, missing.length === 0 && (!wantAll || shown === run.ids.length) && shown > 0,
        `${shown} of ${run.ids.length} on screen${missing.length ? `; nothing drawn near ${missing.slice(0, 5).join(', ')}` : ''}`);
    }
    await page.evaluate(() => uavsimViewer.setCamera('overview'));

    // clicking the charts and the timeline seeks to the time under the pointer
    for (const [name, f] of [['separation', 0.3], ['slot', 0.7], ['timeline', 0.55]]) {
      const r = await page.evaluate((n) => uavsimViewer.chartRect(n), name);
      await page.evaluate((t) => uavsimViewer.seek(t), tFirst);
      await page.mouse.click(r.left + f * r.width, r.top + r.height / 2);
      const t = await page.evaluate(() => uavsimViewer.time());
      const expect = r.t0_s + f * (r.t1_s - r.t0_s);
      const tol = (2 * (r.t1_s - r.t0_s)) / r.width;
      check(`clicking the ${name} chart at ${Math.round(f * 100)} % seeks there`, Math.abs(t - expect) <= tol, `time ${t.toFixed(3)} s, expected ${expect.toFixed(3)} s +- ${tol.toFixed(3)}`);
    }
    await screenshot(page, art('after_chart_click.png'));

    // select(id) shows that UAV, with the CSV's phase and speed
    const tSel = s0.t[rows[Math.floor(rows.length * 0.4)]] + 0.5 * dt;
    for (const i of [0, run.ids.length - 1, Math.floor(run.ids.length / 2)]) {
      const id = run.ids[i];
      const info = await page.evaluate(async (tt, x) => {
        await uavsimViewer.seek(tt);
        await uavsimViewer.select(x);
        return { sel: uavsimViewer.selected(), text: uavsimViewer.selectedText() };
      }, tSel, id);
      const s = run.per[i];
      const v = interp(s, 'v', rows, tSel);
      const ph = s.ph[rowBefore(s, rows, tSel)];
      const ok = info.sel && info.sel.id === id && info.text.includes(id) && Math.abs(info.sel.speed_mps - v) < 0.5 && info.sel.phase === ph && info.text.includes(ph);
      check(`select(${id}) shows ${id}, phase and speed as in trajectory.csv`, ok, info.sel ? `shown id ${info.sel.id}, phase ${info.sel.phase} (csv ${ph}), speed ${info.sel.speed_mps?.toFixed(2)} (csv ${v.toFixed(2)})` : 'nothing selected');
    }
    await screenshot(page, art('selected.png'));

    // between two samples, the discrete state shown (phase, trend f) is the earlier row's:
    // checked where it changes between the two rows, so the later row would be wrong
    for (const [key, label] of [['ph', 'phase'], ['f', 'trend f']]) {
      let found = null;
      for (let i = 0; i < run.ids.length && !found; i++) {
        const s = run.per[i];
        for (let j = 0; j + 1 < rows.length; j++) {
          if (s[key][rows[j]] !== s[key][rows[j + 1]]) { found = { i, a: rows[j], b: rows[j + 1] }; break; }
        }
      }
      if (!found) {
        check(`${label} between samples is the earlier row's`, true, 'skipped: it never changes in this run');
        continue;
      }
      const s = run.per[found.i];
      const t = 0.5 * (s.t[found.a] + s.t[found.b]);
      const sel = await page.evaluate(async (tt, x) => {
        await uavsimViewer.seek(tt);
        await uavsimViewer.select(x);
        return uavsimViewer.selected();
      }, t, run.ids[found.i]);
      const shown = key === 'ph' ? sel.phase : sel.trend.join(',');
      check(`${label} between samples is the earlier row's (${run.ids[found.i]} at t = ${t})`, shown === s[key][found.a], `shown ${shown}, rows ${s[key][found.a]} then ${s[key][found.b]}`);
    }

    // clicking an aircraft selects it (one well apart from the others on screen)
    await page.evaluate(async (tt) => { await uavsimViewer.select(null); await uavsimViewer.seek(tt); await uavsimViewer.setCamera('frame-all'); }, tSel);
    const px = await page.evaluate(() => Object.fromEntries(uavsimViewer.ids.map((id) => [id, uavsimViewer.project(id)])));
    const apart = run.ids.filter((id) => px[id] && run.ids.every((o) => o === id || !px[o] || Math.hypot(px[o][0] - px[id][0], px[o][1] - px[id][1]) > 40));
    if (check('some aircraft is far enough from the others to be clicked', apart.length > 0, `${apart.length} of ${run.ids.length}`)) {
      const id = apart[apart.length - 1];
      await page.mouse.click(canvas.left + px[id][0], canvas.top + px[id][1]);
      const sel = await page.evaluate(() => uavsimViewer.selected());
      check(`clicking ${id} in the 3-D view selects it`, sel && sel.id === id, `selected ${sel ? sel.id : 'nothing'}`);
      await screenshot(page, art('clicked.png'));
    }

    // keyboard
    await page.evaluate(() => document.getElementById('view3d').focus());
    await page.keyboard.press('End');
    const tEnd = await page.evaluate(() => uavsimViewer.time());
    await page.keyboard.press('Home');
    const tHome = await page.evaluate(() => uavsimViewer.time());
    await page.keyboard.press('Space');
    const playing = await page.evaluate(() => uavsimViewer.playing());
    await page.keyboard.press('Space');
    const paused = await page.evaluate(() => !uavsimViewer.playing());
    check('keys End, Home and space', tEnd === tLast && tHome === tFirst && playing && paused, `End -> ${tEnd}, Home -> ${tHome}, space -> playing ${playing}, space -> paused ${paused}`);

    await page.evaluate(async () => { await uavsimViewer.setCamera('overview'); await uavsimViewer.seek(uavsimViewer.t_range_s[1] * 0.5); });
    await screenshot(page, art('final.png'));
  } catch (e) {
    if (e.message !== 'stop') check('test ran to the end', false, e.stack || e.message);
  } finally {
    check('no request other than file: and data: was attempted', blocked.length === 0, blocked.slice(0, 5).join(', '));
    check('no console errors or page errors', problems.length === 0, problems.slice(0, 5).join(' | '));
    await close();
  }
  const failed = results.filter((r) => !r.ok).length;
  console.log(`${results.length - failed} passed, ${failed} failed`);
  console.log(`screenshots in ${args.artifacts}`);
  process.exit(failed ? 1 : 0);
}

main();
