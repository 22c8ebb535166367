// Renders glTF files with three.js in headless Chromium and writes each image's linear
// radiance as raw float32 RGBA, rows top first, alpha the mesh's coverage.
//
//   node render.mjs JOB.json
//
// JOB.json: {"npm": build/npm/node_modules, "chromium": executable, "size": pixels,
// "lights": [{"point": bool, "position": [x,y,z] (direction towards a directional light),
// "color": [r,g,b] (colour times intensity)}], "cases": [{"gltf": file, "out": {"extension":
// file, "stock": file}}]} (either model may be left out); the files relative to
// JOB.json's directory.
// The page and the files are served from 127.0.0.1 by a static server in this process.
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

const jobFile = path.resolve(process.argv[2]);
const job = JSON.parse(fs.readFileSync(jobFile, 'utf8'));
const jobDir = path.dirname(jobFile);
const here = path.dirname(fileURLToPath(import.meta.url));
const puppeteer = createRequire(path.join(job.npm, 'noop.js'))('puppeteer-core');

// URL prefix -> directory served under it.
const roots = { '/page/': here, '/three/': path.join(job.npm, 'three'), '/files/': jobDir };
const types = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript',
                '.json': 'application/json', '.gltf': 'model/gltf+json', '.glb': 'model/gltf-binary',
                '.bin': 'application/octet-stream', '.png': 'image/png' };
const server = http.createServer((req, res) => {
  const url = decodeURIComponent(new URL(req.url, 'http://127.0.0.1').pathname);
  for (const [prefix, dir] of Object.entries(roots)) {
    if (!url.startsWith(prefix)) continue;
    const file = path.resolve(dir, url.slice(prefix.length));
    if (!file.startsWith(dir + path.sep) || !fs.existsSync(file) || !fs.statSync(file).isFile()) break;
    res.writeHead(200, { 'Content-Type': types[path.extname(file)] ?? 'application/octet-stream' });
    fs.createReadStream(file).pipe(res);
    return;
  }
  res.writeHead(404).end();
});
await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
const origin = `http://127.0.0.1:${server.address().port}`;

const t0 = Date.now();
const browser = await puppeteer.launch({
  executablePath: job.chromium,
  headless: true,  // --headless=new
  timeout: 90000,  // a start on a loaded 2-core machine takes several seconds
  // WebGL2 through ANGLE on SwiftShader: no GPU needed. No sandbox: the tests run as root.
  args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--no-sandbox',
         '--disable-dev-shm-usage'],
});
let failed = false;
try {
  const page = await browser.newPage();
  page.on('console', (m) => {
    if (m.type() === 'error' || m.type() === 'warn') console.error(`page ${m.type()}: ${m.text()}`);
  });
  // An error in the page (engine.js refusing a three.js whose chunks changed) ends the run.
  const pageError = new Promise((resolve, reject) => page.on('pageerror', reject));
  const race = (p) => Promise.race([p, pageError]);
  await race(page.goto(`${origin}/page/engine.html`));
  await race(page.waitForFunction('window.renderCase !== undefined'));
  console.log(`Chromium and the page ready in ${Date.now() - t0} ms`);
  for (const c of job.cases) {
    const t = Date.now();
    const images = await race(page.evaluate(
        (url, models, size, lights) => window.renderCase(url, models, size, lights),
        `${origin}/files/${c.gltf}`, Object.keys(c.out), job.size, job.lights));
    for (const [model, file] of Object.entries(c.out))
      fs.writeFileSync(path.resolve(jobDir, file), Buffer.from(images[model], 'base64'));
    console.log(`rendered ${c.gltf} (${Object.keys(c.out).join(', ')}) in ${Date.now() - t} ms`);
  }
} catch (e) {
  console.error(`render.mjs: ${e.stack ?? e}`);
  failed = true;
} finally {
  await browser.close();
  server.close();
}
process.exit(failed ? 1 : 0);
