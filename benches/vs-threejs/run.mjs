// lumen vs three.js: renders each shared glTF model with lumen (the
// `lumen` binary, default options: metallic-roughness, PBR Neutral, sRGB)
// and with three.js r170 (GLTFLoader, MeshStandardMaterial /
// MeshPhysicalMaterial) in headless Debian Chromium (WebGL 2 on
// SwiftShader), same file, camera, lights, ambient, exposure and tone
// mapping; prints model / PSNR / SSIM, writes out/NAME.png (lumen | three.js
// | 4 x |difference|) and ends with `mean SSIM X`.
//
//   node run.mjs [--lumen PATH] [--assets DIR] [--size WxH] [MODEL...]
import { spawnSync } from 'node:child_process';
import { createServer } from 'node:http';
import { readFileSync, writeFileSync, mkdirSync, existsSync, statSync, readdirSync } from 'node:fs';
import { dirname, join, resolve, extname, relative } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { PNG } from 'pngjs';

const here = dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const opt = (k, d) => { const i = args.indexOf(k); if (i < 0) return d; const v = args[i + 1]; args.splice(i, 2); return v; };
const lumen = resolve(opt('--lumen', join(here, '../../target/release/lumen')));
const assets = resolve(opt('--assets', join(here, '../../../shared/assets/gltf')));
const [W, H] = opt('--size', '480x360').split('x').map(Number);
const MODELS = args.length ? args : ['Avocado', 'Duck', 'NormalTangentTest', 'SpecularTest', 'Suzanne',
  'MetalRoughSpheresNoTextures', 'LightsPunctualLamp', 'BoxVertexColors', 'Cameras', 'ShadowsDirectional'];

function modelFile(name) {
  const dir = join(assets, name);
  for (const ext of ['.glb', '.gltf']) if (existsSync(join(dir, name + ext))) return join(dir, name + ext);
  if (!existsSync(dir)) return null;
  const any = readdirSync(dir).filter(f => /\.(gltf|glb)$/.test(f)).sort();
  return any.length ? join(dir, any[0]) : null;
}

// A static server for the page, three.js and the models (127.0.0.1 only).
const roots = { '/node_modules/': join(here, 'node_modules/'), '/assets/': assets + '/', '/': here + '/' };
const types = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript',
  '.gltf': 'model/gltf+json', '.glb': 'model/gltf-binary', '.bin': 'application/octet-stream',
  '.png': 'image/png', '.jpg': 'image/jpeg', '.jpeg': 'image/jpeg' };
const server = createServer((req, res) => {
  const url = decodeURIComponent(req.url.split('?')[0]);
  for (const [prefix, dir] of Object.entries(roots)) {
    if (!url.startsWith(prefix)) continue;
    const file = resolve(dir, url.slice(prefix.length));
    if (relative(dir, file).startsWith('..') || !existsSync(file) || !statSync(file).isFile()) break;
    res.writeHead(200, { 'content-type': types[extname(file)] || 'application/octet-stream' });
    res.end(readFileSync(file));
    return;
  }
  res.writeHead(404); res.end();
});
await new Promise(r => server.listen(0, '127.0.0.1', r));
const port = server.address().port;

const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium', headless: true,
  args: ['--headless=new', '--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
    '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'],
});
const page = await browser.newPage({ viewport: { width: W, height: H } });
page.on('console', m => { if (m.type() === 'error') console.error('  page:', m.text()); });

function luma(img) {
  const y = new Float64Array(W * H);
  for (let i = 0; i < W * H; i++) y[i] = 0.299 * img[4 * i] + 0.587 * img[4 * i + 1] + 0.114 * img[4 * i + 2];
  return y;
}
// SSIM (Wang et al. 2004) on luma, 8 x 8 windows with stride 4, C1 = (0.01 L)^2, C2 = (0.03 L)^2.
function ssim(a, b) {
  const ya = luma(a), yb = luma(b), C1 = (0.01 * 255) ** 2, C2 = (0.03 * 255) ** 2;
  let sum = 0, n = 0;
  for (let y0 = 0; y0 + 8 <= H; y0 += 4) for (let x0 = 0; x0 + 8 <= W; x0 += 4) {
    let ma = 0, mb = 0;
    for (let y = y0; y < y0 + 8; y++) for (let x = x0; x < x0 + 8; x++) { ma += ya[y * W + x]; mb += yb[y * W + x]; }
    ma /= 64; mb /= 64;
    let va = 0, vb = 0, cov = 0;
    for (let y = y0; y < y0 + 8; y++) for (let x = x0; x < x0 + 8; x++) {
      const da = ya[y * W + x] - ma, db = yb[y * W + x] - mb; va += da * da; vb += db * db; cov += da * db;
    }
    va /= 63; vb /= 63; cov /= 63;
    sum += ((2 * ma * mb + C1) * (2 * cov + C2)) / ((ma * ma + mb * mb + C1) * (va + vb + C2)); n++;
  }
  return sum / n;
}
function psnr(a, b) {
  let se = 0;
  for (let i = 0; i < W * H; i++) for (let k = 0; k < 3; k++) se += (a[4 * i + k] - b[4 * i + k]) ** 2;
  const mse = se / (3 * W * H);
  return mse === 0 ? Infinity : 10 * Math.log10(255 * 255 / mse);
}

mkdirSync(join(here, 'out'), { recursive: true });
console.log(`lumen ${lumen}\nthree.js ${JSON.parse(readFileSync(join(here, 'node_modules/three/package.json'))).version}, ${W}x${H}\n`);
console.log('| model | PSNR dB | SSIM |\n|---|---|---|');
const scores = [];
for (const name of MODELS) {
  const file = modelFile(name);
  if (!file) { console.log(`| ${name} | absent | |`); continue; }
  const lumenPng = join(here, 'out', `${name}-lumen.png`);
  const r = spawnSync(lumen, ['render', file, '-o', lumenPng, '--size', `${W}x${H}`, '--quiet'], { encoding: 'utf8' });
  if (r.status !== 0) { console.log(`| ${name} | lumen failed: ${(r.stderr || '').trim()} | |`); continue; }
  const rel = relative(assets, file).split('/').map(encodeURIComponent).join('/');
  await page.goto(`http://127.0.0.1:${port}/page.html?w=${W}&h=${H}&model=/assets/${rel}`);
  const url = await page.evaluate(() => window.done);
  const three = PNG.sync.read(Buffer.from(url.split(',')[1], 'base64'));
  const ours = PNG.sync.read(readFileSync(lumenPng));
  const s = ssim(ours.data, three.data), p = psnr(ours.data, three.data);
  scores.push(s);
  console.log(`| ${name} | ${p.toFixed(2)} | ${s.toFixed(4)} |`);
  const side = new PNG({ width: 3 * W, height: H });
  for (let y = 0; y < H; y++) for (let x = 0; x < W; x++) {
    const i = 4 * (y * W + x);
    for (let k = 0; k < 4; k++) {
      side.data[4 * (y * 3 * W + x) + k] = ours.data[i + k];
      side.data[4 * (y * 3 * W + W + x) + k] = three.data[i + k];
      side.data[4 * (y * 3 * W + 2 * W + x) + k] = k === 3 ? 255 : Math.min(255, 4 * Math.abs(ours.data[i + k] - three.data[i + k]));
    }
  }
  writeFileSync(join(here, 'out', `${name}.png`), PNG.sync.write(side));
}
await browser.close();
server.close();
console.log(`\nmean SSIM ${(scores.reduce((a, b) => a + b, 0) / Math.max(scores.length, 1)).toFixed(4)}`);
