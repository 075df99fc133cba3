// hook.js: window.uavsimViewer, the page's scripting interface (tests drive the page
// through it). Times are trajectory.csv's t_s, positions its absolute frame (metres).
//
// Drawing: seek(), setCamera(), select(), setLayers() update the page and draw the frame
// synchronously before they return; each returns a Promise that resolves once that frame
// has been handed to the compositor (two animation frames later), so a screenshot taken
// after `await` shows it. Everything that reads state (time, positions, project,
// selected) is valid as soon as the call returns.

// the next `n` animation frames
function frames(n) {
  return new Promise((resolve) => {
    const step = () => (--n <= 0 ? resolve() : requestAnimationFrame(step));
    requestAnimationFrame(step);
  });
}

export function installHook(app, error) {
  if (!app) {
    window.uavsimViewer = { ready: false, error };
    return;
  }
  const run = app.run;
  const after = (fn) => (...args) => {
    fn(...args);
    return frames(2);
  };
  const hook = {
    ready: false,
    error: null,
    format: run.raw.format,
    ids: run.ids.slice(),
    t_range_s: [run.tFirst, run.tLast],
    decimation: { ...run.decimation },
    // current time, s (t_s)
    time: () => app.state.t,
    // go to time t_s (clamped into t_range_s)
    seek: after((t) => {
      if (!Number.isFinite(+t)) throw new Error(`seek: t must be a number of seconds, not ${JSON.stringify(t)}`);
      app.seek(+t);
    }),
    play: after(() => app.play()),
    pause: after(() => app.pause()),
    playing: () => app.playing,
    setSpeed: after((s) => app.setSpeed(+s)),
    speed: () => app.speed,
    // {id: [x_m, y_m, z_m]} now, absolute (origin_m added back), float64
    positions: () => {
      const out = {};
      for (let i = 0; i < run.N; i++) out[run.ids[i]] = app.state.worldPos(i);
      return out;
    },
    // [px, py]: CSS pixels from the canvas's top-left corner, or null when not on screen
    project: (id) => {
      const i = run.idIndex.get(String(id));
      if (i === undefined) throw new Error(`project: no UAV with id ${JSON.stringify(id)}`);
      return app.projectIndex(i);
    },
    // the canvas's rectangle in page CSS pixels (add project()'s result to its left, top)
    canvasRect: () => {
      const r = app.canvas.getBoundingClientRect();
      return { left: r.left, top: r.top, width: r.width, height: r.height };
    },
    // 'overview' | 'frame-all' | 'orbit' | 'top' | 'chase' (follows the selected UAV, else the leader)
    setCamera: after((mode) => app.setCamera(mode)),
    camera: () => app.cams.mode,
    // select a UAV by id (null clears); selected() is what the side panel shows
    select: after((id) => app.select(id)),
    selected: () => app.info(),
    // the side panel's text for the selection, as rendered
    selectedText: () => document.getElementById('info').innerText,
    // show or hide layers: aircraft, trails, slots, drops, spheres, targets, route, labels
    setLayers: after((obj) => app.setLayers(obj)),
    setTrailSeconds: after((s) => {
      app.fleet.setTrailSeconds(+s);
      app.seek(app.state.t);
    }),
    // the plot area of 'slot' (Fig. 8), 'separation' (Fig. 9) or 'timeline' in page CSS pixels,
    // with the times at its left and right edges
    chartRect: (name) => {
      const c = { slot: app.charts.slot, separation: app.charts.sep, timeline: app.timeline }[name];
      if (!c) throw new Error(`chartRect: name must be slot, separation or timeline, not ${JSON.stringify(name)}`);
      return c.rect();
    },
    sampleTimes: () => Array.from(run.t),
    stats: () => ({
      fps: app.fps,
      draw_calls: app.lastDrawCalls,
      load_ms: hook.load_ms,
      load_stages: app.stages,
      triangles: app.renderer.info.render.triangles,
      render_scale: app.renderScale,
      software_gl: app.software,
      n: run.N,
      samples: run.M,
    }),
    load_ms: null,
  };
  window.uavsimViewer = hook;
  // page.html?debug exposes the app object for profiling by hand (not an API)
  if (new URLSearchParams(location.search).has('debug')) hook._app = app;
  // ready once the first frame is on screen
  frames(1).then(() => {
    hook.load_ms = performance.now();
    hook.ready = true;
    document.documentElement.dataset.ready = 'true';
  });
}
