// The README's before/after contact sheet: each shared model rendered by
// `lumen render` with `--material-model phong` (rows 1 and 3) and with the
// default metallic-roughness path (rows 2 and 4), 5 models a row, 200x150
// each, written to docs/pbr-vs-phong.png.
//
//   node contact-sheet.mjs [--lumen PATH] [--assets DIR]
import { spawnSync } from 'node:child_process';
import { readFileSync, writeFileSync, mkdirSync, existsSync, readdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { PNG } from 'pngjs';

const here = dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const opt = (k, d) => { const i = args.indexOf(k); return i < 0 ? d : args[i + 1]; };
const lumen = resolve(opt('--lumen', join(here, '../../target/release/lumen')));
const assets = resolve(opt('--assets', join(here, '../../../shared/assets/gltf')));
const MODELS = ['Avocado', 'Duck', 'NormalTangentTest', 'SpecularTest', 'Suzanne',
  'MetalRoughSpheresNoTextures', 'LightsPunctualLamp', 'BoxVertexColors', 'Cameras', 'ShadowsDirectional'];
const [W, H, COLS] = [200, 150, 5];
mkdirSync(join(here, 'out'), { recursive: true });
const sheet = new PNG({ width: COLS * W, height: 4 * H });
MODELS.forEach((name, k) => {
  const dir = join(assets, name);
  const file = readdirSync(dir).filter(f => /\.(gltf|glb)$/.test(f)).sort()[0];
  ['phong', 'pbr'].forEach((model, m) => {
    const out = join(here, 'out', `${name}-${model}.png`);
    const r = spawnSync(lumen, ['render', join(dir, file), '-o', out, '--size', `${W}x${H}`, '--ssaa', '2',
      '--material-model', model, '--quiet']);
    if (r.status !== 0) throw new Error(`${name}: ${r.stderr}`);
    const img = PNG.sync.read(readFileSync(out));
    const x0 = (k % COLS) * W, y0 = (Math.floor(k / COLS) * 2 + m) * H;
    for (let y = 0; y < H; y++) img.data.copy(sheet.data, 4 * ((y0 + y) * COLS * W + x0), 4 * y * W, 4 * (y + 1) * W);
  });
});
const dest = join(here, '../../docs/pbr-vs-phong.png');
writeFileSync(dest, PNG.sync.write(sheet));
console.log(dest);
