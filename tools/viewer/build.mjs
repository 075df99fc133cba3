// build.mjs OUT_DIR: bundle the viewer for `uavsim view`.
//
// Writes three files the C++ packer inlines into one HTML page:
//   OUT_DIR/viewer.js      src/main.js + its modules + three.js + OrbitControls, one minified
//                          classic script (IIFE), no imports left, nothing fetched at run time
//   OUT_DIR/viewer.css     src/viewer.css, copied
//   OUT_DIR/template.html  src/index.html, copied; it holds the three placeholder lines
//                          <!--UAVSIM_CSS-->, <!--UAVSIM_DATA-->, <!--UAVSIM_JS-->
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const outDir = process.argv[2];
if (!outDir || process.argv.length > 3) {
  console.error('usage: node build.mjs OUT_DIR');
  process.exit(2);
}

// node_modules comes from `npm ci --prefix tools/viewer` (tools/setup-deps runs it)
for (const pkg of ['esbuild', 'three']) {
  if (!fs.existsSync(path.join(here, 'node_modules', pkg, 'package.json'))) {
    console.error(`build.mjs: ${pkg} is missing from ${path.join(here, 'node_modules')}; run tools/setup-deps (or npm ci --prefix tools/viewer)`);
    process.exit(2);
  }
}
const esbuild = await import('esbuild');

// the template must keep each placeholder exactly once, on a line of its own: the packer replaces lines
const template = fs.readFileSync(path.join(here, 'src', 'index.html'), 'utf8');
for (const ph of ['<!--UAVSIM_CSS-->', '<!--UAVSIM_DATA-->', '<!--UAVSIM_JS-->']) {
  const lines = template.split('\n').filter((l) => l.includes(ph));
  if (lines.length !== 1 || lines[0].trim() !== ph) {
    console.error(`build.mjs: src/index.html must hold ${ph} exactly once, alone on its line`);
    process.exit(1);
  }
}

fs.mkdirSync(outDir, { recursive: true });
const result = await esbuild.build({
  entryPoints: [path.join(here, 'src', 'main.js')],
  bundle: true,
  format: 'iife',
  minify: true,
  target: ['chrome110', 'firefox115'],
  legalComments: 'eof', // three.js's MIT licence line stays in the bundle
  write: false,
  logLevel: 'warning',
});
let js = result.outputFiles[0].text;
// the bundle is inlined in a <script> element: a literal "</script" would end it early
js = js.replace(/<\/script/gi, '<\\/script');
fs.writeFileSync(path.join(outDir, 'viewer.js'), js);
fs.copyFileSync(path.join(here, 'src', 'viewer.css'), path.join(outDir, 'viewer.css'));
fs.writeFileSync(path.join(outDir, 'template.html'), template);
console.log(`viewer assets in ${outDir}: viewer.js ${(js.length / 1024).toFixed(0)} KiB, viewer.css, template.html`);
