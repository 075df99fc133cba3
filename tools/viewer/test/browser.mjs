// browser.mjs: headless Debian Chromium through puppeteer-core, set up the same way for
// the tests and the benchmark. Software WebGL 2 (SwiftShader), a fresh profile, no
// background traffic, and every request that is not file: or data: aborted and recorded.
import puppeteer from 'puppeteer-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

export const CHROMIUM = process.env.UAVSIM_CHROMIUM || '/usr/bin/chromium';

export async function launch({ width = 1400, height = 900 } = {}) {
  if (!fs.existsSync(CHROMIUM)) throw new Error(`no browser at ${CHROMIUM} (set UAVSIM_CHROMIUM, or apt-get install chromium)`);
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'uavsim-viewer-chromium-'));
  const args = [
    '--use-angle=swiftshader',
    '--enable-unsafe-swiftshader',
    '--disable-background-networking',
    '--disable-component-update',
    '--disable-sync',
    '--no-first-run',
    '--disable-quic',
    '--disable-default-apps',
    '--disable-extensions',
    '--mute-audio',
    // Composite in software, as Chrome does on a machine without a usable GPU. WebGL still
    // runs (SwiftShader); GPU compositing emulated on the CPU would add ~40 ms to every frame.
    // UAVSIM_GPU_COMPOSITING=1 keeps it on.
    ...(process.env.UAVSIM_GPU_COMPOSITING === '1' ? [] : ['--disable-gpu-compositing']),
    `--window-size=${width},${height}`,
  ];
  if (typeof process.getuid === 'function' && process.getuid() === 0) args.push('--no-sandbox');
  if (process.env.UAVSIM_CHROMIUM_FLAGS) args.push(...process.env.UAVSIM_CHROMIUM_FLAGS.split(/\s+/).filter(Boolean));
  const browser = await puppeteer.launch({ executablePath: CHROMIUM, headless: true, userDataDir: profile, args, protocolTimeout: 300000 });
  const page = await browser.newPage();
  await page.setViewport({ width, height, deviceScaleFactor: 1 });
  const blocked = [];
  const problems = [];
  await page.setRequestInterception(true);
  page.on('request', (req) => {
    const url = req.url();
    if (url.startsWith('file:') || url.startsWith('data:')) req.continue();
    else {
      blocked.push(url);
      req.abort('blockedbyclient');
    }
  });
  page.on('console', (m) => {
    if (m.type() === 'error') problems.push(`console.error: ${m.text()}`);
  });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('requestfailed', (req) => {
    const url = req.url();
    if (url.startsWith('file:')) problems.push(`failed to load ${url}: ${req.failure() && req.failure().errorText}`);
  });
  const close = async () => {
    await browser.close().catch(() => {});
    fs.rmSync(profile, { recursive: true, force: true });
  };
  return { browser, page, blocked, problems, close };
}
