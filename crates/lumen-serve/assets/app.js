// lumen serve's page: the state, the controls bound to it, the socket that
// sends the state and receives frames, the view (orbit, light handles) and
// the scanline plot. Plain JavaScript, no build step, no dependencies.
'use strict';

const $ = (id) => document.getElementById(id);

// ---------------------------------------------------------------- the state

const TESSELLATION = {
  sphere: ['slices', 'stacks'], icosphere: ['level'], plane: ['n'], cube: [],
  cylinder: ['slices'], torus: ['major_segments', 'minor_segments'],
};
const TESSELLATION_RANGE = {
  slices: [3, 1024], stacks: [2, 1024], level: [0, 7], n: [1, 1024],
  major_segments: [3, 1024], minor_segments: [3, 1024],
};
const TERMS = ['ambient', 'diffuse', 'specular', 'emission', 'normals', 'depth'];
const SIZES = ['320x200', '640x400', '800x500', '960x540', '1280x720', '1920x1080'];
const TRACED_SIZES = ['160x100', '320x200', '480x300', '640x400'];

function defaultMaterial() {
  return { ambient: [0.75, 0.1, 0.08], diffuse: [0.75, 0.1, 0.08], specular: [0.8, 0.8, 0.8],
    emission: [0, 0, 0], shininess: 30 };
}

function defaultLight(position) {
  return { kind: 'point', space: 'world', position, direction: [0, -1, 0],
    ambient: [0, 0, 0], diffuse: [1, 1, 1], specular: [1, 1, 1],
    attenuation: [1, 0, 0], cutoff: 30, exponent: 0 };
}

function defaultState() {
  return {
    model: { kind: 'shape', shape: 'sphere', slices: 32, stacks: 16, level: 3, n: 8,
      major_segments: 48, minor_segments: 24 },
    camera: { target: [0, 0, 0], yaw: 0, pitch: 10, distance: 4, fovy: 40, near: 0.1, far: 100 },
    light_model: { preset: 'opengl', ambient: [0.2, 0.2, 0.2], local_viewer: false,
      two_sided: false, specular: 'blinn-phong' },
    lights: [defaultLight([-3, 3, 3])],
    materials: [{ front: defaultMaterial(), back: defaultMaterial() }],
    render: { width: 640, height: 400, shading: 'phong', ssaa: 1,
      background: [0.02, 0.02, 0.03], encoding: 'linear' },
    frame: { format: 'png', quality: 85 },
    // The traced renderer: raster|trace, shadows, recursion depth.
    tracer: { renderer: 'raster', shadows: false, depth: 5 },
  };
}

let state = defaultState();
let objectNames = ['sphere'];
const ui = { light: 0, object: 0, side: 'front', shading: 'phong', scanline: 200,
  tracedSize: '320x200', rasterSize: null };

// ------------------------------------------------------------- the controls

const controls = [];

function element(tag, attrs = {}, parent = null) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'text') e.textContent = v; else e.setAttribute(k, v);
  }
  if (parent) parent.appendChild(e);
  return e;
}

function fieldset(title) {
  const f = element('fieldset', {}, $('panel'));
  element('legend', { text: title }, f);
  return f;
}

function refresh() {
  for (const c of controls) {
    try { c.refresh(); c.enable(true); } catch (_) { c.enable(false); }
  }
}

// A slider with a number field showing (and taking) its value.
function slider(parent, id, label, [min, max, step], get, set) {
  const row = element('div', { class: 'row' }, parent);
  element('label', { for: id, text: label }, row);
  const range = element('input', { type: 'range', id, min, max, step }, row);
  const field = element('input', { type: 'number', id: `${id}-value`, step }, row);
  const apply = (v) => { if (Number.isFinite(v)) { set(v); changed(); } };
  range.addEventListener('input', () => { field.value = range.value; apply(parseFloat(range.value)); });
  field.addEventListener('change', () => { range.value = field.value; apply(parseFloat(field.value)); });
  controls.push({
    refresh() { const v = get(); range.value = v; field.value = +v.toFixed(4); },
    enable(on) { range.disabled = field.disabled = !on; },
  });
}

// An RGB colour as three number fields and a swatch (linear values).
function colour(parent, id, label, max, get, set) {
  const row = element('div', { class: 'color' }, parent);
  element('label', { text: label }, row);
  const fields = ['r', 'g', 'b'].map((c, i) => {
    const f = element('input', { type: 'number', id: `${id}-${c}`, min: 0, max, step: 0.05, title: c }, row);
    f.addEventListener('input', () => {
      const v = parseFloat(f.value);
      if (!Number.isFinite(v)) return;
      const rgb = get().slice(); rgb[i] = v; set(rgb); changed();
    });
    return f;
  });
  const swatch = element('span', { class: 'swatch' }, row);
  controls.push({
    refresh() {
      const rgb = get();
      fields.forEach((f, i) => { f.value = +rgb[i].toFixed(4); });
      const s = rgb.map((v) => Math.round(255 * Math.min(1, Math.max(0, v)) ** (1 / 2.2)));
      swatch.style.background = `rgb(${s.join(',')})`;
    },
    enable(on) { fields.forEach((f) => { f.disabled = !on; }); },
  });
}

function choice(parent, id, label, options, get, set) {
  const row = element('div', { class: 'row wide' }, parent);
  element('label', { for: id, text: label }, row);
  const sel = element('select', { id }, row);
  for (const o of options) {
    const [value, text] = Array.isArray(o) ? o : [o, o];
    element('option', { value, text }, sel);
  }
  sel.addEventListener('change', () => { set(sel.value); refresh(); changed(); });
  controls.push({ refresh() { sel.value = get(); }, enable(on) { sel.disabled = !on; } });
  return sel;
}

function toggle(parent, id, label, get, set) {
  const row = element('div', { class: 'row wide' }, parent);
  element('label', { for: id, text: label }, row);
  const box = element('input', { type: 'checkbox', id }, row);
  box.addEventListener('change', () => { set(box.checked); refresh(); changed(); });
  controls.push({ refresh() { box.checked = get(); }, enable(on) { box.disabled = !on; } });
  return box;
}

function xyz(parent, id, label, range, get, set) {
  ['x', 'y', 'z'].forEach((c, i) => slider(parent, `${id}-${c}`, `${label} ${c}`, range,
    () => get()[i], (v) => { const p = get().slice(); p[i] = v; set(p); }));
}

const light = () => { const l = state.lights[ui.light]; if (!l) throw new Error('no light'); return l; };
const pair = () => { const m = state.materials[ui.object]; if (!m) throw new Error('no material'); return m; };
const side = () => pair()[ui.side];
const isTerm = (s) => TERMS.includes(s);

function buildPanel() {
  // The illumination model.
  let f = fieldset('Light model');
  choice(f, 'preset', 'Model', [['opengl', 'OpenGL'], ['textbook', 'textbook']],
    () => state.light_model.preset, (v) => {
      // The presets' own viewer and specular term; both stay editable.
      state.light_model.preset = v;
      state.light_model.local_viewer = v === 'textbook';
      state.light_model.specular = v === 'textbook' ? 'phong' : 'blinn-phong';
    });
  colour(f, 'global-ambient', 'Global ambient', 1, () => state.light_model.ambient,
    (v) => { state.light_model.ambient = v; });
  choice(f, 'specular-model', 'Specular', [['phong', 'Phong (r.v)^a'], ['blinn-phong', 'Blinn-Phong (n.h)^b']],
    () => state.light_model.specular, (v) => { state.light_model.specular = v; });
  choice(f, 'viewer', 'Viewer', [['local', 'local'], ['infinite', 'infinite']],
    () => (state.light_model.local_viewer ? 'local' : 'infinite'),
    (v) => { state.light_model.local_viewer = v === 'local'; });
  toggle(f, 'two-sided', 'Two-sided', () => state.light_model.two_sided,
    (v) => { state.light_model.two_sided = v; });

  // Shading and the render.
  f = fieldset('Shading');
  choice(f, 'shading', 'Shading', [['flat', 'flat (centroid)'], ['flat-provoking', 'flat (provoking vertex)'],
    ['gouraud', 'Gouraud'], ['phong', 'Phong']],
  () => (isTerm(state.render.shading) ? ui.shading : state.render.shading),
  (v) => { ui.shading = v; if (!isTerm(state.render.shading)) state.render.shading = v; });
  choice(f, 'term', 'View', [['full', 'full colour'], ...TERMS],
    () => (isTerm(state.render.shading) ? state.render.shading : 'full'),
    (v) => { state.render.shading = v === 'full' ? ui.shading : v; });
  choice(f, 'size', 'Size', SIZES, () => `${state.render.width}x${state.render.height}`, (v) => {
    const [w, h] = v.split('x').map(Number);
    state.render.width = w; state.render.height = h;
  });
  choice(f, 'ssaa', 'SSAA', [['1', 'off'], ['2', '2x2'], ['3', '3x3'], ['4', '4x4']],
    () => String(state.render.ssaa), (v) => { state.render.ssaa = Number(v); });
  choice(f, 'encoding', 'Output', [['linear', 'linear (as OpenGL)'], ['srgb', 'sRGB']],
    () => state.render.encoding, (v) => { state.render.encoding = v; });
  colour(f, 'background', 'Background', 1, () => state.render.background,
    (v) => { state.render.background = v; });
  choice(f, 'format', 'Frames as', [['raw', 'raw RGBA (lossless)'], ['png', 'PNG (lossless)'], ['jpeg', 'JPEG']],
    () => state.frame.format, (v) => { state.frame.format = v; });
  slider(f, 'quality', 'JPEG quality', [1, 100, 1], () => state.frame.quality,
    (v) => { state.frame.quality = Math.round(v); });

  // Lights.
  f = fieldset('Lights');
  const tabs = element('div', { class: 'tabs', id: 'light-tabs' }, f);
  controls.push({
    refresh() {
      tabs.replaceChildren();
      state.lights.forEach((_, i) => {
        const b = element('button', { type: 'button', text: `light ${i + 1}`, class: i === ui.light ? 'on' : '' }, tabs);
        b.addEventListener('click', () => { ui.light = i; refresh(); drawOverlay(); });
      });
      const add = element('button', { type: 'button', id: 'light-add', text: '+ add' }, tabs);
      add.disabled = state.lights.length >= 8;
      add.addEventListener('click', () => {
        const t = state.camera.target;
        state.lights.push(defaultLight([t[0] + 3, t[1] + 3, t[2] + 3]));
        ui.light = state.lights.length - 1; refresh(); changed();
      });
      const remove = element('button', { type: 'button', id: 'light-remove', text: 'remove' }, tabs);
      remove.disabled = state.lights.length === 0;
      remove.addEventListener('click', () => {
        state.lights.splice(ui.light, 1);
        ui.light = Math.max(0, Math.min(ui.light, state.lights.length - 1)); refresh(); changed();
      });
    },
    enable() {},
  });
  choice(f, 'light-kind', 'Type', [['distant', 'distant (w = 0)'], ['point', 'point (w = 1)'], ['spot', 'spot']],
    () => light().kind, (v) => { light().kind = v; });
  choice(f, 'light-space', 'Space', [['world', 'world'], ['eye', 'eye (moves with the camera)']],
    () => light().space, (v) => { light().space = v; });
  xyz(f, 'light-pos', 'position', [-20, 20, 0.01], () => light().position, (v) => { light().position = v; });
  colour(f, 'light-ambient', 'Ambient L_a', 4, () => light().ambient, (v) => { light().ambient = v; });
  colour(f, 'light-diffuse', 'Diffuse L_d', 4, () => light().diffuse, (v) => { light().diffuse = v; });
  colour(f, 'light-specular', 'Specular L_s', 4, () => light().specular, (v) => { light().specular = v; });
  const att = (i) => () => light().attenuation[i];
  const setAtt = (i) => (v) => { light().attenuation[i] = v; };
  slider(f, 'light-att-a', 'constant a', [0, 4, 0.01], att(0), setAtt(0));
  slider(f, 'light-att-b', 'linear b', [0, 2, 0.005], att(1), setAtt(1));
  slider(f, 'light-att-c', 'quadratic c', [0, 1, 0.002], att(2), setAtt(2));
  xyz(f, 'light-dir', 'spot axis', [-1, 1, 0.01], () => light().direction, (v) => { light().direction = v; });
  slider(f, 'light-cutoff', 'spot cutoff', [0, 90, 0.5], () => light().cutoff, (v) => { light().cutoff = v; });
  slider(f, 'light-exponent', 'spot exponent', [0, 128, 0.5], () => light().exponent, (v) => { light().exponent = v; });

  // Materials.
  f = fieldset('Material');
  const objects = choice(f, 'object', 'Object', [], () => String(ui.object), (v) => { ui.object = Number(v); });
  controls.push({
    refresh() {
      objects.replaceChildren();
      state.materials.forEach((_, i) => element('option', { value: i, text: objectNames[i] || `object ${i + 1}` }, objects));
      objects.value = String(ui.object);
    },
    enable() {},
  });
  choice(f, 'side', 'Side', [['front', 'front'], ['back', 'back (two-sided lighting)']],
    () => ui.side, (v) => { ui.side = v; });
  toggle(f, 'own-material', "Model's own", () => state.materials[ui.object] === null, (v) => {
    state.materials[ui.object] = v ? null : { front: defaultMaterial(), back: defaultMaterial() };
  });
  for (const [key, label] of [['ambient', 'Ambient k_a'], ['diffuse', 'Diffuse k_d'],
    ['specular', 'Specular k_s'], ['emission', 'Emission']]) {
    colour(f, `mat-${key}`, label, 1, () => side()[key], (v) => { side()[key] = v; });
  }
  slider(f, 'mat-shininess', 'shininess', [0, 128, 0.5], () => side().shininess, (v) => { side().shininess = v; });

  // The camera (also by mouse on the view).
  f = fieldset('Camera');
  const cam = state.camera;
  slider(f, 'cam-yaw', 'yaw', [-180, 180, 0.5], () => state.camera.yaw, (v) => { state.camera.yaw = v; });
  slider(f, 'cam-pitch', 'pitch', [-89, 89, 0.5], () => state.camera.pitch, (v) => { state.camera.pitch = v; });
  slider(f, 'cam-distance', 'distance', [0.1, 100, 0.01], () => state.camera.distance,
    (v) => { state.camera.distance = Math.max(0.01, v); });
  slider(f, 'cam-fovy', 'field of view', [5, 120, 0.5], () => state.camera.fovy, (v) => { state.camera.fovy = v; });
  void cam;

  // The traced renderer (lumen-trace through the facade): shadows, mirror
  // and refracted rays. Traced frames are small (the server traces at most
  // 640x400 samples) so that dragging stays interactive: switching the
  // tracer on moves to the traced size, switching it off restores the
  // rasterizer's size.
  f = fieldset('Ray tracer');
  choice(f, 'renderer', 'Renderer', [['raster', 'rasterizer'], ['trace', 'ray tracer (Whitted)']],
    () => state.tracer.renderer, (v) => {
      if (v === state.tracer.renderer) return;
      state.tracer.renderer = v;
      if (v === 'trace') {
        ui.rasterSize = [state.render.width, state.render.height, state.render.ssaa];
        const [w, h] = ui.tracedSize.split('x').map(Number);
        state.render.width = w; state.render.height = h; state.render.ssaa = 1;
      } else if (ui.rasterSize) {
        [state.render.width, state.render.height, state.render.ssaa] = ui.rasterSize;
      }
    });
  choice(f, 'traced-size', 'Traced size', TRACED_SIZES, () => ui.tracedSize, (v) => {
    ui.tracedSize = v;
    if (state.tracer.renderer === 'trace') {
      const [w, h] = v.split('x').map(Number);
      state.render.width = w; state.render.height = h;
    }
  });
  toggle(f, 'shadows', 'Shadows', () => state.tracer.shadows, (v) => { state.tracer.shadows = v; });
  slider(f, 'trace-depth', 'depth (mirror, glass)', [0, 16, 1], () => state.tracer.depth,
    (v) => { state.tracer.depth = Math.round(v); });
}

// The model picker and the tessellation of built-in shapes (header).
function modelValue() {
  const m = state.model;
  return m.kind === 'shape' ? `shape:${m.shape}` : m.kind === 'file' ? `file:${m.path}` : 'argument';
}

function fillModels(files, argument) {
  const sel = $('model');
  sel.replaceChildren();
  const shapes = element('optgroup', { label: 'Built-in shapes' }, sel);
  for (const s of Object.keys(TESSELLATION)) element('option', { value: `shape:${s}`, text: s }, shapes);
  if (argument) {
    const g = element('optgroup', { label: 'Command line' }, sel);
    element('option', { value: 'argument', text: argument }, g);
  }
  if (files.length) {
    const g = element('optgroup', { label: 'Under --root' }, sel);
    for (const f of files) element('option', { value: `file:${f}`, text: f }, g);
  }
  sel.value = modelValue();
}

async function openModel(value) {
  const shapeDefaults = defaultState().model;
  const old = state.model.kind === 'shape' ? state.model : shapeDefaults;
  const model = value.startsWith('shape:') ? { ...old, shape: value.slice(6) }
    : value.startsWith('file:') ? { kind: 'file', path: value.slice(5) } : { kind: 'argument' };
  try {
    const reply = await request({ type: 'open', model, state });
    state = reply.state;
    objectNames = reply.objects;
    ui.object = 0; ui.light = 0;
    if (!isTerm(state.render.shading)) ui.shading = state.render.shading;
    refresh(); changed();
  } catch (e) {
    showError(e.message);
    $('model').value = modelValue();
  }
}

function refreshTessellation() {
  const box = $('tess');
  box.replaceChildren();
  const m = state.model;
  if (m.kind !== 'shape') return;
  for (const key of TESSELLATION[m.shape]) {
    const [min, max] = TESSELLATION_RANGE[key];
    const l = element('label', { text: `${key} ` }, box);
    const f = element('input', { type: 'number', id: `tess-${key}`, min, max, step: 1, value: m[key] }, l);
    f.addEventListener('change', () => {
      const v = Math.round(parseFloat(f.value));
      if (Number.isFinite(v)) { m[key] = v; changed(); }
    });
  }
}

// --------------------------------------------------------------- the socket

let ws = null;
let nextId = 1;
let inFlight = 0; // the id of the state being rendered, 0 when none
let pending = false; // the state changed while one was in flight
let sentId = 0;
let shownId = 0;
const waiting = new Map();
const fps = [];

function connect() {
  ws = new WebSocket(`${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`);
  ws.binaryType = 'arraybuffer';
  ws.onopen = async () => {
    setStatus('connected');
    inFlight = 0;
    try {
      const list = await request({ type: 'list' });
      fillModels(list.files, list.argument);
      if (list.argument && !location.hash && shownId === 0) { await openModel('argument'); return; }
    } catch (e) { showError(e.message); }
    sendState();
  };
  ws.onmessage = (ev) => (typeof ev.data === 'string' ? onText(JSON.parse(ev.data)) : onFrame(ev.data));
  ws.onclose = () => { setStatus('disconnected; reconnecting...'); setTimeout(connect, 1000); };
}

function request(msg) {
  return new Promise((resolve, reject) => {
    const id = nextId++;
    waiting.set(id, { resolve, reject });
    ws.send(JSON.stringify({ ...msg, id }));
  });
}

// Latest state wins: at most one state is in flight; changes made meanwhile
// are sent, as one state, when its frame arrives.
function sendState() {
  if (!ws || ws.readyState !== WebSocket.OPEN || inFlight) { pending = true; return; }
  pending = false;
  inFlight = nextId++;
  sentId = inFlight;
  ws.send(JSON.stringify({ type: 'state', id: inFlight, state }));
}

function settled(id) {
  if (id === inFlight) { inFlight = 0; if (pending) sendState(); }
}

function onText(msg) {
  const w = waiting.get(msg.id);
  if (w) waiting.delete(msg.id);
  if (msg.type === 'error') {
    showError(msg.message);
    if (w) w.reject(new Error(msg.message));
    settled(msg.id);
  } else if (w) {
    w.resolve(msg);
  }
}

async function onFrame(buffer) {
  const n = new DataView(buffer).getUint32(0, true);
  const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, n)));
  const bytes = new Uint8Array(buffer, 4 + n);
  const canvas = $('frame');
  const ctx = canvas.getContext('2d', { willReadFrequently: true });
  if (canvas.width !== header.width || canvas.height !== header.height) {
    canvas.width = $('overlay').width = $('plot').width = header.width;
    canvas.height = $('overlay').height = header.height;
    $('scanline').max = header.height - 1;
  }
  if (header.format === 'raw') {
    ctx.putImageData(new ImageData(new Uint8ClampedArray(bytes), header.width, header.height), 0, 0);
  } else {
    const type = header.format === 'png' ? 'image/png' : 'image/jpeg';
    const bitmap = await createImageBitmap(new Blob([bytes], { type }),
      { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
    ctx.drawImage(bitmap, 0, 0);
    bitmap.close();
  }
  shownId = header.id;
  if (header.id === sentId) hideError();
  const now = performance.now();
  fps.push(now);
  while (fps.length && fps[0] < now - 1000) fps.shift();
  setStatus(`frame ${header.id} · ${header.width}x${header.height} · ${header.triangles.toLocaleString()} triangles · `
    + `render ${header.render_ms.toFixed(1)} ms · encode ${header.encode_ms.toFixed(1)} ms · `
    + `server ${header.server_ms.toFixed(1)} ms · ${fps.length} fps`);
  drawOverlay();
  drawPlot();
  settled(header.id);
}

function changed() {
  refreshTessellation();
  history.replaceState(null, '', `#${encodeURIComponent(JSON.stringify(state))}`);
  sendState();
  drawOverlay();
}

function setStatus(text) { $('status').textContent = text; }
function showError(text) { const e = $('error'); e.textContent = text; e.hidden = false; }
function hideError() { $('error').hidden = true; }

// ----------------------------------------------- the view: orbit and lights

const sub = (a, b) => a.map((v, i) => v - b[i]);
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => { const l = Math.hypot(...a) || 1; return a.map((v) => v / l); };

// The camera as gluLookAt builds it: eye, side s, up u, forward f.
function basis() {
  const c = state.camera;
  const y = (c.yaw * Math.PI) / 180;
  const p = (c.pitch * Math.PI) / 180;
  const eye = [c.target[0] + c.distance * Math.cos(p) * Math.sin(y), c.target[1] + c.distance * Math.sin(p),
    c.target[2] + c.distance * Math.cos(p) * Math.cos(y)];
  const f = norm(sub(c.target, eye));
  const s = norm(cross(f, [0, 1, 0]));
  return { eye, f, s, u: cross(s, f) };
}

// A world point to pixels (gluPerspective), with its depth along the view.
function project(point) {
  const { eye, f, s, u } = basis();
  const d = sub(point, eye);
  const z = dot(d, f);
  if (z <= 1e-6) return null;
  const W = $('frame').width; const H = $('frame').height;
  const k = 1 / Math.tan((state.camera.fovy * Math.PI) / 360);
  return { x: ((k * (H / W) * dot(d, s)) / z + 1) * 0.5 * W, y: (1 - (k * dot(d, u)) / z) * 0.5 * H, z };
}

function drawOverlay() {
  const o = $('overlay');
  const g = o.getContext('2d');
  g.clearRect(0, 0, o.width, o.height);
  g.strokeStyle = 'rgba(232,163,61,0.35)';
  g.beginPath(); g.moveTo(0, ui.scanline + 0.5); g.lineTo(o.width, ui.scanline + 0.5); g.stroke();
  state.lights.forEach((l, i) => {
    if (l.kind === 'distant' || l.space !== 'world') return;
    const p = project(l.position);
    if (!p) return;
    g.lineWidth = i === ui.light ? 2.5 : 1.5;
    g.strokeStyle = i === ui.light ? '#e8a33d' : 'rgba(255,255,255,0.7)';
    g.beginPath(); g.arc(p.x, p.y, 8, 0, 2 * Math.PI); g.stroke();
    g.fillStyle = g.strokeStyle; g.font = '11px system-ui'; g.fillText(String(i + 1), p.x + 10, p.y - 8);
    if (l.kind === 'spot') {
      const q = project(l.position.map((v, k) => v + norm(l.direction)[k]));
      if (q) { g.beginPath(); g.moveTo(p.x, p.y); g.lineTo(q.x, q.y); g.stroke(); }
    }
  });
}

function lightAt(x, y) {
  let best = -1; let bestD = 12;
  state.lights.forEach((l, i) => {
    if (l.kind === 'distant' || l.space !== 'world') return;
    const p = project(l.position);
    if (p && Math.hypot(p.x - x, p.y - y) < bestD) { best = i; bestD = Math.hypot(p.x - x, p.y - y); }
  });
  return best;
}

function bindView() {
  const o = $('overlay');
  let drag = null;
  o.addEventListener('pointerdown', (e) => {
    const i = lightAt(e.offsetX, e.offsetY);
    drag = { x: e.clientX, y: e.clientY, light: i };
    if (i >= 0) { ui.light = i; refresh(); }
    try { o.setPointerCapture(e.pointerId); } catch (_) { /* synthetic pointers */ }
    o.classList.add('dragging');
  });
  o.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x; const dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.light >= 0) {
      // Move the light in the plane through it parallel to the screen.
      const l = state.lights[drag.light];
      const p = project(l.position);
      if (!p) return;
      const { s, u } = basis();
      const perPixel = (2 * p.z * Math.tan((state.camera.fovy * Math.PI) / 360)) / $('frame').height;
      l.position = l.position.map((v, k) => v + (s[k] * dx - u[k] * dy) * perPixel);
    } else {
      state.camera.yaw -= dx * 0.4;
      state.camera.pitch = Math.max(-89, Math.min(89, state.camera.pitch + dy * 0.4));
    }
    refresh(); changed();
  });
  const end = () => { drag = null; o.classList.remove('dragging'); };
  o.addEventListener('pointerup', end);
  o.addEventListener('pointercancel', end);
  o.addEventListener('wheel', (e) => {
    e.preventDefault();
    state.camera.distance = Math.max(0.01, Math.min(1e5, state.camera.distance * Math.exp(e.deltaY * 0.001)));
    refresh(); changed();
  }, { passive: false });
}

// --------------------------------------------------------- the scanline plot

function drawPlot() {
  const frame = $('frame');
  const plot = $('plot');
  const g = plot.getContext('2d');
  const y = Math.min(ui.scanline, frame.height - 1);
  const row = frame.getContext('2d', { willReadFrequently: true }).getImageData(0, y, frame.width, 1).data;
  const H = plot.height;
  g.clearRect(0, 0, plot.width, H);
  g.strokeStyle = '#2c313b';
  for (const v of [0, 64, 128, 192, 255]) {
    const py = H - 4 - (v / 255) * (H - 8);
    g.beginPath(); g.moveTo(0, py); g.lineTo(plot.width, py); g.stroke();
  }
  ['#ff5a4f', '#57d163', '#5a8dff'].forEach((c, k) => {
    g.strokeStyle = c; g.lineWidth = 1; g.beginPath();
    for (let x = 0; x < frame.width; x++) {
      const py = H - 4 - (row[4 * x + k] / 255) * (H - 8);
      if (x === 0) g.moveTo(x, py); else g.lineTo(x, py);
    }
    g.stroke();
  });
  g.fillStyle = '#8a91a0'; g.font = '11px system-ui';
  g.fillText(`row ${y}: 0 to 255 per channel`, 6, 12);
}

// ------------------------------------------------------------------ start

async function exportToml() {
  const reply = await request({ type: 'export', state });
  return reply.toml;
}

function bindHeader() {
  $('model').addEventListener('change', (e) => openModel(e.target.value));
  $('export').addEventListener('click', async () => {
    try {
      const url = URL.createObjectURL(new Blob([await exportToml()], { type: 'application/toml' }));
      const a = element('a', { href: url, download: 'lumen-scene.toml' }, document.body);
      a.click(); a.remove(); URL.revokeObjectURL(url);
    } catch (e) { showError(e.message); }
  });
  $('link').addEventListener('click', () => navigator.clipboard.writeText(location.href)
    .then(() => setStatus('link copied'), () => showError(location.href)));
  $('scanline').addEventListener('input', (e) => {
    ui.scanline = Number(e.target.value); $('scanline-value').textContent = e.target.value;
    drawOverlay(); drawPlot();
  });
}

function loadFromUrl() {
  if (!location.hash || location.hash.length < 2) return;
  try {
    state = JSON.parse(decodeURIComponent(location.hash.slice(1)));
    state.tracer = { ...defaultState().tracer, ...(state.tracer || {}) };
    objectNames = state.materials.map((_, i) => `object ${i + 1}`);
    if (!isTerm(state.render.shading)) ui.shading = state.render.shading;
  } catch (e) {
    showError(`the link's state could not be read (${e.message}); starting afresh`);
    state = defaultState();
  }
}

// The test hook: the browser test drives the page through it.
window.lumen = {
  get state() { return state; },
  set state(s) { state = s; refresh(); changed(); },
  changed() { refresh(); changed(); },
  idle: () => inFlight === 0 && !pending && shownId === sentId && sentId > 0,
  shownId: () => shownId,
  project,
  exportToml,
};

loadFromUrl();
buildPanel();
bindHeader();
bindView();
refresh();
refreshTessellation();
connect();
