// bench.mjs --html FILE [--seconds S] [--width W] [--height H]
//
// Loads a `uavsim view` page in headless Chromium (software WebGL, as on CI) and prints one
// JSON line: load_ms (navigation start to window.uavsimViewer.ready, the page's own clock),
// fps while playing (requestAnimationFrame callbacks counted in the page over S seconds),
// draw_calls, the page size. A benchmark: it measures and asserts nothing.
import { launch } from './test/browser.mjs';
import fs from 'node:fs';
import path from 'node:path';
import os from 'node:os';

function args() {
  const a = { html: null, seconds: 5, width: 1400, height: 900 };
  const v = process.argv.slice(2);
  for (let i = 0; i < v.length; i++) {
    const k = v[i];
    if (k === '--html') a.html = v[++i];
    else if (k === '--seconds') a.seconds = +v[++i];
    else if (k === '--width') a.width = +v[++i];
    else if (k === '--height') a.height = +v[++i];
    else {
      console.error(`bench.mjs: unknown argument ${k}\nusage: node bench.mjs --html FILE [--seconds S] [--width W] [--height H]`);
      process.exit(2);
    }
  }
  if (!a.html || !fs.existsSync(a.html)) {
    console.error(`bench.mjs: --html FILE is required and must exist (got ${a.html})`);
    process.exit(2);
  }
  if (!(a.seconds > 0)) {
    console.error('bench.mjs: --seconds must be > 0');
    process.exit(2);
  }
  return a;
}

const a = args();
const { browser, page, close } = await launch({ width: a.width, height: a.height });
try {
  const wall0 = Date.now();
  await page.goto(`file://${path.resolve(a.html)}`, { timeout: 120000 });
  await page.waitForFunction('window.uavsimViewer && (window.uavsimViewer.ready || window.uavsimViewer.error)', { timeout: 120000, polling: 20 });
  const wallReady = Date.now() - wall0;
  const err = await page.evaluate(() => window.uavsimViewer.error);
  if (err) throw new Error(`the page reports: ${err}`);
  const r = await page.evaluate(async (seconds) => {
    const h = window.uavsimViewer;
    const load_ms = h.stats().load_ms;
    await h.setSpeed(1);
    await h.seek(h.t_range_s[0]);
    await h.play();
    // count animation frames in the page itself over `seconds`
    const n = await new Promise((resolve) => {
      let frames = 0;
      const t0 = performance.now();
      const step = (now) => {
        frames++;
        if (now - t0 >= seconds * 1000) resolve({ frames, ms: now - t0 });
        else requestAnimationFrame(step);
      };
      requestAnimationFrame(step);
    });
    const st = h.stats();
    await h.pause();
    return { load_ms, fps: (n.frames * 1000) / n.ms, frames: n.frames, draw_calls: st.draw_calls, uavs: st.n, samples: st.samples, render_scale: st.render_scale, software_gl: st.software_gl, load_stages: st.load_stages };
  }, a.seconds);
  const out = {
    html: a.html,
    html_mb: +(fs.statSync(a.html).size / 1e6).toFixed(1),
    uavs: r.uavs,
    samples: r.samples,
    load_ms: Math.round(r.load_ms),
    load_wall_ms: wallReady,
    fps: +r.fps.toFixed(1),
    frames: r.frames,
    seconds: a.seconds,
    draw_calls: r.draw_calls,
    render_scale_end: r.render_scale,
    software_gl: r.software_gl,
    viewport: [a.width, a.height],
    gpu_compositing: process.env.UAVSIM_GPU_COMPOSITING === '1',
    loadavg_1min: +os.loadavg()[0].toFixed(2),
    load_stages_ms: r.load_stages,
  };
  console.log(JSON.stringify(out));
} finally {
  await close();
}
