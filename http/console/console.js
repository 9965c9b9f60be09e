// The objmem console: what the fleet's memory holds, and a person's way to
// recognize, correct and teach. Plain JavaScript over the server's JSON API
// (/v1/) and /metrics; nothing is loaded from anywhere else.
'use strict';

const TOKEN_KEY = 'objmem-token';  // sessionStorage: this tab only
const PAGE_SIZE = 50;
const LIVE_SECONDS = 3;

const $ = (id) => document.getElementById(id);

// ---------------------------------------------------------------- the API

class ApiError extends Error {
  constructor(status, code, message) {
    super(message);
    this.status = status;
    this.code = code;
  }
  toString() { return `${this.code}: ${this.message}`; }
}

function authHeaders() {
  const token = sessionStorage.getItem(TOKEN_KEY);
  return token ? {Authorization: `Bearer ${token}`} : {};
}

// One call of the JSON API: the parsed answer, or an ApiError. A 401 asks
// for a token.
async function api(method, path, body, contentType) {
  const headers = authHeaders();
  if (contentType) headers['Content-Type'] = contentType;
  const response = await fetch(path, {method, headers, body});
  const text = await response.text();
  let json = null;
  try { json = text ? JSON.parse(text) : null; } catch (e) { json = null; }
  if (!response.ok) {
    const error = json && json.error ? json.error
                                     : {code: `HTTP ${response.status}`, message: text};
    if (response.status === 401) askForToken();
    throw new ApiError(response.status, error.code, error.message);
  }
  return json;
}

function query(parameters) {
  const search = new URLSearchParams();
  for (const [name, value] of Object.entries(parameters)) {
    if (value !== undefined && value !== null && value !== '') search.set(name, value);
  }
  const text = search.toString();
  return text ? `?${text}` : '';
}

// ---------------------------------------------------------------- messages

function showMessage(text, ok) {
  const box = $('message');
  box.textContent = text;
  box.className = ok ? 'ok' : '';
  box.hidden = false;
}

function clearMessage() { $('message').hidden = true; }

function report(error) {
  showMessage(error instanceof ApiError ? error.toString() : String(error), false);
}

function askForToken() {
  $('token-form').hidden = false;
  $('token-input').focus();
}

// ---------------------------------------------------------------- overview

const overview = {categories: []};

async function loadOverview() {
  const [info, listing] = await Promise.all([
    api('GET', '/v1/info'), api('GET', '/v1/categories')]);
  $('server-line').textContent =
      `objmem ${info.server_version} · replica ${info.replica_id} · ` +
      `${info.storage} · memory version ${info.memory_version}`;
  $('totals').textContent =
      `${info.instance_count} instances in ${info.category_count} categories`;
  const config = $('config');
  config.replaceChildren();
  const rows = Object.entries(info.config).concat([
    ['max_points', info.max_points], ['max_message_bytes', info.max_message_bytes],
    ['descriptor_size', info.descriptor_size],
    ['recognition_cache_size', info.recognition_cache_size],
    ['recognition_cache_ttl_seconds', info.recognition_cache_ttl_seconds]]);
  for (const [name, value] of rows) {
    const row = config.insertRow();
    row.insertCell().textContent = name;
    row.insertCell().textContent = value === null ? 'none' : String(value);
  }
  overview.categories = listing.categories;
  const list = $('categories');
  list.replaceChildren();
  const robots = new Set();
  for (const category of listing.categories) {
    const item = document.createElement('li');
    item.dataset.name = category.name;
    item.dataset.count = category.instance_count;
    const name = document.createElement('span');
    name.className = 'name';
    name.textContent = category.name;
    const who = document.createElement('span');
    who.className = 'robots';
    who.textContent = category.robots.join(', ');
    const count = document.createElement('span');
    count.className = 'count';
    count.textContent = category.instance_count;
    item.append(name, who, count);
    item.addEventListener('click', () => {
      $('filter-category').value = category.name;
      loadInstances(true).catch(report);
    });
    list.append(item);
    category.robots.forEach((robot) => robots.add(robot));
  }
  fillSelect($('filter-category'), listing.categories.map((c) => c.name));
  fillSelect($('filter-robot'), [...robots].sort());
}

// Keeps the chosen value when it is still offered.
function fillSelect(select, values) {
  const chosen = select.value;
  select.replaceChildren(new Option('any', ''));
  for (const value of values) select.append(new Option(value, value));
  select.value = values.includes(chosen) ? chosen : '';
}

// ---------------------------------------------------------------- instances

const browser = {nextPage: ''};

async function loadInstances(reset) {
  if (reset) browser.nextPage = '';
  const page = await api('GET', '/v1/instances' + query({
    category: $('filter-category').value, robot: $('filter-robot').value,
    page_size: PAGE_SIZE, page_token: browser.nextPage}));
  const body = $('instances');
  if (reset) body.replaceChildren();
  for (const instance of page.instances) body.append(instanceRow(instance));
  browser.nextPage = page.next_page_token;
  $('instances-more').hidden = !browser.nextPage;
}

function instanceRow(instance) {
  const row = document.createElement('tr');
  row.dataset.id = instance.instance_id;
  const when = new Date(instance.created_unix_micros / 1000);
  for (const text of [instance.instance_id, instance.label, instance.robot_id,
                      instance.event, when.toLocaleString(), instance.point_count]) {
    row.insertCell().textContent = text;
  }
  const actions = row.insertCell();
  const view = document.createElement('button');
  view.className = 'secondary view';
  view.textContent = 'View';
  view.addEventListener('click', () => showInstance(instance.instance_id).catch(report));
  const remove = document.createElement('button');
  remove.className = 'danger delete';
  remove.textContent = 'Delete';
  remove.addEventListener('click', () => deleteInstance(instance, remove).catch(report));
  actions.append(view, ' ', remove);
  return row;
}

// A first click arms the button, a second within 4 s deletes.
async function deleteInstance(instance, button) {
  if (!button.dataset.armed) {
    button.dataset.armed = 'yes';
    button.textContent = 'Really delete?';
    setTimeout(() => { delete button.dataset.armed; button.textContent = 'Delete'; }, 4000);
    return;
  }
  await api('DELETE', `/v1/instances/${instance.instance_id}`);
  showMessage(`Deleted instance ${instance.instance_id} (${instance.label}).`, true);
  await refresh();
}

async function showInstance(id) {
  const instance = await api('GET', `/v1/instances/${id}`);
  view.show(instance.cloud,
            `instance ${instance.instance_id} · ${instance.label} · ` +
            `${instance.point_count} points · ${instance.event} by ${instance.robot_id}`);
}

// ---------------------------------------------------------------- 3D view

// Column-major 4×4 matrices, as WebGL takes them.
const mat4 = {
  multiply(a, b) {
    const out = new Float32Array(16);
    for (let c = 0; c < 4; ++c) {
      for (let r = 0; r < 4; ++r) {
        let sum = 0;
        for (let k = 0; k < 4; ++k) sum += a[k * 4 + r] * b[c * 4 + k];
        out[c * 4 + r] = sum;
      }
    }
    return out;
  },
  perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2);
    return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0,
                             0, 0, (far + near) / (near - far), -1,
                             0, 0, (2 * far * near) / (near - far), 0]);
  },
  translation(x, y, z) {
    return new Float32Array([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, y, z, 1]);
  },
  rotationX(a) {
    const c = Math.cos(a), s = Math.sin(a);
    return new Float32Array([1, 0, 0, 0, 0, c, s, 0, 0, -s, c, 0, 0, 0, 0, 1]);
  },
  rotationY(a) {
    const c = Math.cos(a), s = Math.sin(a);
    return new Float32Array([c, 0, -s, 0, 0, 1, 0, 0, s, 0, c, 0, 0, 0, 0, 1]);
  },
};

const VERTEX_SHADER = `
attribute vec3 position;
attribute vec3 color;
uniform mat4 transform;
uniform float size;
varying vec3 shade;
void main() {
  gl_Position = transform * vec4(position, 1.0);
  gl_PointSize = size;
  shade = color;
}`;

const FRAGMENT_SHADER = `
precision mediump float;
varying vec3 shade;
void main() { gl_FragColor = vec4(shade, 1.0); }`;

// A point cloud drawn with WebGL, coloured by its stored colours; orbit by
// dragging, zoom with the wheel. It starts from the sensor's viewpoint
// (camera frame: x right, y down, z forward).
class PointView {
  constructor(canvas, caption) {
    this.canvas = canvas;
    this.caption = caption;
    this.gl = canvas.getContext('webgl', {preserveDrawingBuffer: true});
    this.count = 0;
    this.yaw = 0;
    this.pitch = 0;
    this.distance = 1;
    if (!this.gl) {
      caption.textContent = 'WebGL is not available in this browser';
      return;
    }
    const gl = this.gl;
    this.program = gl.createProgram();
    for (const [type, source] of [[gl.VERTEX_SHADER, VERTEX_SHADER],
                                  [gl.FRAGMENT_SHADER, FRAGMENT_SHADER]]) {
      const shader = gl.createShader(type);
      gl.shaderSource(shader, source);
      gl.compileShader(shader);
      gl.attachShader(this.program, shader);
    }
    gl.linkProgram(this.program);
    this.positions = gl.createBuffer();
    this.colors = gl.createBuffer();
    this.listen();
    this.draw();
  }

  listen() {
    let last = null;
    this.canvas.addEventListener('pointerdown', (e) => {
      last = [e.clientX, e.clientY];
      this.canvas.setPointerCapture(e.pointerId);
    });
    this.canvas.addEventListener('pointermove', (e) => {
      if (!last) return;
      this.yaw += (e.clientX - last[0]) * 0.01;
      this.pitch = Math.max(-1.5, Math.min(1.5, this.pitch + (e.clientY - last[1]) * 0.01));
      last = [e.clientX, e.clientY];
      this.draw();
    });
    this.canvas.addEventListener('pointerup', () => { last = null; });
    this.canvas.addEventListener('wheel', (e) => {
      e.preventDefault();
      this.distance *= Math.exp(e.deltaY * 0.001);
      this.draw();
    }, {passive: false});
  }

  // cloud: {xyz: [...], rgb: [...]} as the API gives it.
  show(cloud, caption) {
    this.caption.textContent = caption;
    if (!this.gl) return;
    const n = Math.floor(cloud.xyz.length / 3);
    const centre = [0, 0, 0];
    let finite = 0;
    for (let i = 0; i < n; ++i) {
      const p = cloud.xyz.slice(3 * i, 3 * i + 3);
      if (!p.every(Number.isFinite)) continue;
      for (let k = 0; k < 3; ++k) centre[k] += p[k];
      ++finite;
    }
    for (let k = 0; k < 3; ++k) centre[k] /= Math.max(1, finite);
    const positions = new Float32Array(3 * finite);
    const colors = new Float32Array(3 * finite);
    let radius = 1e-3;
    let j = 0;
    for (let i = 0; i < n; ++i) {
      const p = cloud.xyz.slice(3 * i, 3 * i + 3);
      if (!p.every(Number.isFinite)) continue;
      let squared = 0;
      for (let k = 0; k < 3; ++k) {
        positions[3 * j + k] = p[k] - centre[k];
        squared += positions[3 * j + k] ** 2;
        colors[3 * j + k] = cloud.rgb.length ? cloud.rgb[3 * i + k] / 255 : 0.8;
      }
      radius = Math.max(radius, Math.sqrt(squared));
      ++j;
    }
    const gl = this.gl;
    gl.bindBuffer(gl.ARRAY_BUFFER, this.positions);
    gl.bufferData(gl.ARRAY_BUFFER, positions, gl.STATIC_DRAW);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.colors);
    gl.bufferData(gl.ARRAY_BUFFER, colors, gl.STATIC_DRAW);
    this.count = finite;
    this.radius = radius;
    this.yaw = 0;
    this.pitch = 0;
    this.distance = 2.6 * radius;
    this.draw();
  }

  draw() {
    const gl = this.gl;
    if (!gl) return;
    gl.viewport(0, 0, this.canvas.width, this.canvas.height);
    gl.clearColor(0.08, 0.1, 0.13, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    if (this.count === 0) return;
    gl.enable(gl.DEPTH_TEST);
    gl.useProgram(this.program);
    const projection = mat4.perspective(Math.PI / 4, this.canvas.width / this.canvas.height,
                                        this.distance / 100, this.distance * 10);
    // The sensor's frame turned into WebGL's (y up, looking down -z).
    let transform = mat4.multiply(mat4.rotationY(this.yaw), mat4.rotationX(Math.PI));
    transform = mat4.multiply(mat4.rotationX(this.pitch), transform);
    transform = mat4.multiply(mat4.translation(0, 0, -this.distance), transform);
    transform = mat4.multiply(projection, transform);
    gl.uniformMatrix4fv(gl.getUniformLocation(this.program, 'transform'), false, transform);
    gl.uniform1f(gl.getUniformLocation(this.program, 'size'),
                 4 * (window.devicePixelRatio || 1));
    for (const [name, buffer] of [['position', this.positions], ['color', this.colors]]) {
      const location = gl.getAttribLocation(this.program, name);
      gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
      gl.enableVertexAttribArray(location);
      gl.vertexAttribPointer(location, 3, gl.FLOAT, false, 0, 0);
    }
    gl.drawArrays(gl.POINTS, 0, this.count);
  }
}

let view = null;

// ---------------------------------------------------------------- recognize

const recognizing = {file: null, bytes: null, result: null};

async function recognizeFile(file) {
  clearMessage();
  $('recognize-error').hidden = true;
  $('recognition').hidden = true;
  recognizing.result = null;
  const bytes = await file.arrayBuffer();
  let cloud;
  try {
    cloud = await api('POST', '/v1/decode', bytes, 'application/octet-stream');
  } catch (error) {
    $('recognize-error').textContent =
        `${file.name} is not a point cloud objmem can read: ${error.message}`;
    $('recognize-error').hidden = false;
    return;
  }
  recognizing.file = file;
  recognizing.bytes = bytes;
  view.show(cloud, `${file.name} · ${cloud.point_count} points`);
  const result = await api('POST', '/v1/recognize' + query({top_k: 5}), bytes,
                           'application/octet-stream');
  recognizing.result = result;
  $('recognize-result').textContent = result.known ? result.label : 'unknown';
  $('recognize-distance').textContent = result.distance.toFixed(4);
  $('recognize-id').textContent = `recognition ${result.recognition_id}`;
  const list = $('neighbours');
  list.replaceChildren();
  for (const neighbour of result.neighbours) {
    const item = document.createElement('li');
    item.dataset.id = neighbour.instance_id;
    item.textContent =
        `${neighbour.label} · instance ${neighbour.instance_id} · ${neighbour.distance.toFixed(4)}`;
    item.addEventListener('click', () => showInstance(neighbour.instance_id).catch(report));
    list.append(item);
  }
  $('recognition').hidden = false;
}

async function correctRecognition(label) {
  const result = recognizing.result;
  const answer = await api('POST', '/v1/correct' + query({
    label, recognition_id: result.recognition_id}));
  showMessage(`Corrected to '${label}': stored as instance ${answer.instance_id}.`, true);
  $('recognize-result').textContent = label;
  await refresh();
}

async function teachView(label) {
  const answer = await api('POST', '/v1/teach' + query({label}), recognizing.bytes,
                           'application/octet-stream');
  showMessage(`Taught '${label}': stored as instance ${answer.instance_id}.`, true);
  await refresh();
}

function wireRecognize() {
  const input = $('recognize-file');
  input.addEventListener('change', () => {
    if (input.files.length) recognizeFile(input.files[0]).catch(report);
    input.value = '';
  });
  const zone = $('drop-zone');
  zone.addEventListener('dragover', (e) => { e.preventDefault(); zone.classList.add('over'); });
  zone.addEventListener('dragleave', () => zone.classList.remove('over'));
  zone.addEventListener('drop', (e) => {
    e.preventDefault();
    zone.classList.remove('over');
    if (e.dataTransfer.files.length) recognizeFile(e.dataTransfer.files[0]).catch(report);
  });
  $('confirm-button').addEventListener('click', () => {
    // As in the paper's protocol, a right answer changes nothing.
    showMessage(`Confirmed '${$('recognize-result').textContent}'; the memory is unchanged.`, true);
    $('recognition').hidden = true;
  });
  $('correct-form').addEventListener('submit', (e) => {
    e.preventDefault();
    correctRecognition($('correct-label').value.trim()).catch(report);
  });
  $('teach-form').addEventListener('submit', (e) => {
    e.preventDefault();
    teachView($('teach-label').value.trim()).catch(report);
  });
}

// ---------------------------------------------------------------- live

// Prometheus text → {name: [{labels, value}]} for the series the panel uses.
function parseMetrics(text) {
  const series = {};
  for (const line of text.split('\n')) {
    const match = /^(\w+)(?:\{([^}]*)\})? (\S+)$/.exec(line);
    if (!match) continue;
    const labels = {};
    for (const pair of (match[2] || '').matchAll(/(\w+)="([^"]*)"/g)) labels[pair[1]] = pair[2];
    (series[match[1]] = series[match[1]] || []).push({labels, value: Number(match[3])});
  }
  return series;
}

// Per RPC: its count and cumulative latency buckets [[le, count], ...].
function latencyByRpc(series) {
  const rpcs = {};
  for (const {labels, value} of series.objmem_request_seconds_bucket || []) {
    const rpc = (rpcs[labels.rpc] = rpcs[labels.rpc] || {buckets: [], count: 0});
    rpc.buckets.push([labels.le === '+Inf' ? Infinity : Number(labels.le), value]);
  }
  for (const {labels, value} of series.objmem_request_seconds_count || []) {
    if (rpcs[labels.rpc]) rpcs[labels.rpc].count = value;
  }
  return rpcs;
}

// histogram_quantile over the calls between two scrapes.
function quantile(q, buckets) {
  const total = buckets[buckets.length - 1][1];
  if (total <= 0) return null;
  const rank = q * total;
  let lower = 0, below = 0;
  for (const [le, count] of buckets) {
    if (count >= rank) {
      if (le === Infinity) return lower;
      return lower + (le - lower) * ((rank - below) / Math.max(1e-9, count - below));
    }
    lower = le;
    below = count;
  }
  return lower;
}

const live = {previous: null, at: 0};

async function refreshLive() {
  const response = await fetch('/metrics', {headers: authHeaders()});
  if (!response.ok) return;
  const now = performance.now();
  const rpcs = latencyByRpc(parseMetrics(await response.text()));
  const body = $('live');
  body.replaceChildren();
  for (const [name, rpc] of Object.entries(rpcs)) {
    const before = live.previous && live.previous[name];
    const seconds = (now - live.at) / 1000;
    const recent = before ? rpc.buckets.map(([le, c], i) => [le, c - before.buckets[i][1]])
                        : rpc.buckets;
    const calls = recent[recent.length - 1][1];
    if (rpc.count === 0) continue;
    const row = body.insertRow();
    row.dataset.rpc = name;
    const ms = (q) => {
      const value = calls > 0 ? quantile(q, recent) : null;
      return value === null ? '—' : (value * 1000).toFixed(2);
    };
    const cells = [name, before ? (calls / seconds).toFixed(1) : '—',
                   ms(0.5), ms(0.95), ms(0.99), rpc.count];
    cells.forEach((text, i) => {
      const cell = row.insertCell();
      cell.textContent = text;
      if (i > 0) cell.className = 'number';
    });
  }
  live.previous = rpcs;
  live.at = now;
}

// ---------------------------------------------------------------- start

async function refresh() {
  await loadOverview();
  await loadInstances(true);
}

function wireToken() {
  const saved = sessionStorage.getItem(TOKEN_KEY);
  $('token-forget').hidden = !saved;
  $('token-form').addEventListener('submit', (e) => {
    e.preventDefault();
    sessionStorage.setItem(TOKEN_KEY, $('token-input').value.trim());
    $('token-input').value = '';
    $('token-form').hidden = true;
    $('token-forget').hidden = false;
    clearMessage();
    refresh().catch(report);
  });
  $('token-forget').addEventListener('click', () => {
    sessionStorage.removeItem(TOKEN_KEY);
    location.reload();
  });
}

function start() {
  view = new PointView($('instance-view'), $('view-caption'));
  wireToken();
  wireRecognize();
  $('filter-category').addEventListener('change', () => loadInstances(true).catch(report));
  $('filter-robot').addEventListener('change', () => loadInstances(true).catch(report));
  $('instances-more').addEventListener('click', () => loadInstances(false).catch(report));
  refresh().catch(report);
  refreshLive().catch(() => {});
  setInterval(() => refreshLive().catch(() => {}), LIVE_SECONDS * 1000);
}

document.addEventListener('DOMContentLoaded', start);
