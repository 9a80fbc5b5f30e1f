// Opens index.html in headless chromium (puppeteer-core, Debian's chromium, SwiftShader's
// WebGL2), draws the exported folder with the given camera and light, and writes the canvas as
// a binary PPM (8-bit RGB, top row first), optionally a PNG screenshot of the page too.
//
//   node render_page.mjs --data DIR --out IMAGE.ppm [--camera T,P[,D]] [--light T,P]
//       [--size WxH] [--background B] [--screenshot PAGE.png] [--chromium PATH]
//   node render_page.mjs --shots SHOTS.json   (an array of objects with those keys, drawn in
//                                             one browser; paths relative to the file)
//
// Serves this folder and DIR from a local http server (fetch() does not read file:// URLs).
// Exit status: 0 written, 1 error, 2 chromium or puppeteer-core missing (message says which).
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
let shots = [args];
if (args.shots) {
  const dir = path.dirname(path.resolve(args.shots));
  shots = JSON.parse(fs.readFileSync(args.shots, 'utf8')).map((s) => {
    const r = { ...s };
    for (const k of ['data', 'out', 'screenshot']) if (r[k]) r[k] = path.resolve(dir, r[k]);
    return r;
  });
}
if (!shots.every((s) => s.data && s.out)) {
  console.error('usage: node render_page.mjs --data DIR --out IMAGE.ppm [options]');
  process.exit(1);
}
const chromium = args.chromium || process.env.LVST_CHROMIUM ||
  ['/usr/bin/chromium', '/usr/bin/chromium-browser'].find((p) => fs.existsSync(p));
if (!chromium || !fs.existsSync(chromium)) {
  console.error('no chromium (scripts/setup.sh installs the Debian package chromium)');
  process.exit(2);
}
let puppeteer;
try {
  puppeteer = (await import('puppeteer-core')).default;
} catch {
  console.error('no puppeteer-core (scripts/setup.sh runs npm ci in samples/web)');
  process.exit(2);
}

const types = { '.html': 'text/html', '.js': 'text/javascript', '.json': 'application/json' };
const server = http.createServer((req, res) => {
  const url = decodeURIComponent(new URL(req.url, 'http://x').pathname);
  const m = url.match(/^\/data(\d+)\/(.*)$/);
  const file = m ? path.join(path.resolve(shots[Number(m[1])].data), m[2]) : path.join(here, url);
  fs.readFile(file, (err, body) => {
    if (err) { res.writeHead(404); res.end(); return; }
    res.writeHead(200, { 'Content-Type': types[path.extname(file)] || 'application/octet-stream' });
    res.end(body);
  });
});
await new Promise((r) => server.listen(0, '127.0.0.1', r));
const port = server.address().port;


let browser;
let rc = 0;
try {
  browser = await puppeteer.launch({
    executablePath: chromium,
    headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           '--ignore-gpu-blocklist', '--disable-gpu-driver-bug-workarounds'],
  });
  for (const [i, shot] of shots.entries()) {
    const query = new URLSearchParams({ data: `data${i}` });
    for (const k of ['camera', 'light', 'size', 'background', 'ambient', 'intensity'])
      if (shot[k] !== undefined) query.set(k, shot[k]);
    const page = await browser.newPage();
    const logs = [];
    page.on('console', (m) => logs.push(m.text()));
    page.on('pageerror', (e) => logs.push(String(e)));
    const [w, h] = (shot.size || '512x512').split('x').map(Number);
    await page.setViewport({ width: w + 40, height: h + 120, deviceScaleFactor: 1 });
    await page.goto(`http://127.0.0.1:${port}/index.html?${query}`, { waitUntil: 'load' });
    await page.waitForFunction('window.lvst && (window.lvst.ready || window.lvst.error)', { timeout: 20000 });
    const error = await page.evaluate('window.lvst.error');
    if (error) throw new Error(`the page failed: ${error}\n${logs.join('\n')}`);
    const rgb = await page.evaluate('window.lvst.render()');
    const header = Buffer.from(`P6\n${w} ${h}\n255\n`, 'ascii');
    fs.writeFileSync(shot.out, Buffer.concat([header, Buffer.from(rgb)]));
    if (shot.screenshot) await page.screenshot({ path: shot.screenshot });
    const format = await page.evaluate('window.lvst.view.layerFormat');
    const renderer = await page.evaluate(() => {
      const gl = document.createElement('canvas').getContext('webgl2');
      const ext = gl && gl.getExtension('WEBGL_debug_renderer_info');
      return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : 'unknown';
    });
    console.log(`render_page: ${w}x${h} written to ${shot.out} (${format} layers; ${renderer})`);
    await page.close();
  }
} catch (e) {
  console.error(String(e && e.stack || e));
  rc = 1;
} finally {
  if (browser) await browser.close();
  server.close();
}
process.exit(rc);
