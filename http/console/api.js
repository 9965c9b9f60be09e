// The JSON API (/v1/) as the console's panels call it, and the page's small
// shared helpers. The token lives in sessionStorage: this tab only.

const TOKEN_KEY = 'objmem-token';

export const $ = (id) => document.getElementById(id);

export class ApiError extends Error {
  constructor(status, code, message) {
    super(message);
    this.status = status;
    this.code = code;
  }
  toString() { return `${this.code}: ${this.message}`; }
}

export function token() { return sessionStorage.getItem(TOKEN_KEY); }
export function saveToken(value) { sessionStorage.setItem(TOKEN_KEY, value); }
export function forgetToken() { sessionStorage.removeItem(TOKEN_KEY); }

// Every request names its client: a page of another origin cannot add
// this header without a CORS preflight, so the server takes a POST that
// carries it as the console's own (http/cross_site_guard.h).
export function authHeaders() {
  const saved = token();
  const headers = {'X-Objmem-Client': 'console'};
  if (saved) headers.Authorization = `Bearer ${saved}`;
  return headers;
}

let unauthenticated = () => {};
// What to do when the API answers 401 (the page asks for a token).
export function onUnauthenticated(handler) { unauthenticated = handler; }

// The ApiError of a refused call, from its body's text.
function refusal(response, text) {
  let json = null;
  try { json = text ? JSON.parse(text) : null; } catch (e) { json = null; }
  const error = json && json.error ? json.error
                                   : {code: `HTTP ${response.status}`, message: text};
  if (response.status === 401) unauthenticated();
  return new ApiError(response.status, error.code, error.message);
}

// One call of the JSON API: the parsed answer, or an ApiError.
export async function api(method, path, body, contentType) {
  const headers = authHeaders();
  if (contentType) headers['Content-Type'] = contentType;
  const response = await fetch(path, {method, headers, body});
  const text = await response.text();
  if (!response.ok) throw refusal(response, text);
  return text ? JSON.parse(text) : null;
}

const FRAME_TYPE = 'application/x-objmem-frame';

// A call that answers with the frame it is about, in binary (the server's
// FrameBody: no JSON numbers to parse): {cloud: {xyz: Float32Array, rgb:
// Uint8Array, width, height, point_count}, answer}, or an ApiError.
export async function apiFrame(method, path, body, contentType) {
  const headers = authHeaders();
  headers.Accept = FRAME_TYPE;
  if (contentType) headers['Content-Type'] = contentType;
  const response = await fetch(path, {method, headers, body});
  if (!response.ok) throw refusal(response, await response.text());
  const buffer = await response.arrayBuffer();
  const decoder = new TextDecoder();
  if (buffer.byteLength < 24 || decoder.decode(new Uint8Array(buffer, 0, 4)) !== 'OMF1') {
    throw new ApiError(response.status, 'BAD_FRAME', 'the answer is not an objmem frame');
  }
  const [points, width, height, rgbBytes, answerBytes] = new Uint32Array(buffer, 4, 5);
  const rgbAt = 24 + 12 * points;
  return {
    cloud: {xyz: new Float32Array(buffer, 24, 3 * points),
            rgb: new Uint8Array(buffer, rgbAt, rgbBytes), width, height, point_count: points},
    answer: JSON.parse(decoder.decode(new Uint8Array(buffer, rgbAt + rgbBytes, answerBytes))),
  };
}

export function query(parameters) {
  const search = new URLSearchParams();
  for (const [name, value] of Object.entries(parameters)) {
    if (value !== undefined && value !== null && value !== '') search.set(name, value);
  }
  const text = search.toString();
  return text ? `?${text}` : '';
}

// The message line under the header.
export function showMessage(text, ok) {
  const box = $('message');
  box.textContent = text;
  box.className = ok ? 'ok' : '';
  box.hidden = false;
}

export function clearMessage() { $('message').hidden = true; }

// An ApiError reads "CODE: message"; anything else as itself.
export function report(error) { showMessage(String(error), false); }

// A file picked with `input` or dropped on `zone`, handed to `take(file)`;
// with `input.multiple`, every file, to `take(files)` (an array). Its
// promise's errors are reported.
export function wireFileDrop(zone, input, take) {
  const hand = (files) => {
    if (!files.length) return;
    take(input.multiple ? [...files] : files[0]).catch(report);
  };
  input.addEventListener('change', () => {
    hand(input.files);
    input.value = '';
  });
  zone.addEventListener('dragover', (e) => { e.preventDefault(); zone.classList.add('over'); });
  zone.addEventListener('dragleave', () => zone.classList.remove('over'));
  zone.addEventListener('drop', (e) => {
    e.preventDefault();
    zone.classList.remove('over');
    hand(e.dataTransfer.files);
  });
}
