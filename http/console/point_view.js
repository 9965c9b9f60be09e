// The 3D view: a point cloud drawn with WebGL in its stored colours.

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
export class PointView {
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
