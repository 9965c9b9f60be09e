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
// (camera frame: x right, y down, z forward). With `labels` (a 2D canvas
// over it), boxes set by setBoxes are drawn as lines with their labels.
export class PointView {
  constructor(canvas, caption, labels) {
    this.canvas = canvas;
    this.caption = caption;
    this.labels = labels || null;
    this.boxes = [];
    this.centre = [0, 0, 0];
    this.pointSize = 4;  // pixels (times the device's pixel ratio)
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
    this.linePositions = gl.createBuffer();
    this.lineColors = gl.createBuffer();
    this.lineCount = 0;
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

  // cloud: {xyz, rgb} as the API gives it: arrays, or typed arrays (apiFrame).
  show(cloud, caption) {
    this.caption.textContent = caption;
    if (!this.gl) return;
    const xyz = cloud.xyz;
    const n = Math.floor(xyz.length / 3);
    // A frame has hundreds of thousands of points: index, never slice.
    const seen = (i) => Number.isFinite(xyz[3 * i]) && Number.isFinite(xyz[3 * i + 1]) &&
        Number.isFinite(xyz[3 * i + 2]);
    const centre = [0, 0, 0];
    let finite = 0;
    for (let i = 0; i < n; ++i) {
      if (!seen(i)) continue;
      for (let k = 0; k < 3; ++k) centre[k] += xyz[3 * i + k];
      ++finite;
    }
    for (let k = 0; k < 3; ++k) centre[k] /= Math.max(1, finite);
    const positions = new Float32Array(3 * finite);
    const colors = new Float32Array(3 * finite);
    const coloured = cloud.rgb.length > 0;
    let radius = 1e-3;
    let j = 0;
    for (let i = 0; i < n; ++i) {
      if (!seen(i)) continue;
      let squared = 0;
      for (let k = 0; k < 3; ++k) {
        const value = xyz[3 * i + k] - centre[k];
        positions[3 * j + k] = value;
        squared += value * value;
        colors[3 * j + k] = coloured ? cloud.rgb[3 * i + k] / 255 : 0.8;
      }
      radius = Math.max(radius, Math.sqrt(squared));
      ++j;
    }
    const gl = this.gl;
    gl.bindBuffer(gl.ARRAY_BUFFER, this.positions);
    gl.bufferData(gl.ARRAY_BUFFER, positions, gl.STATIC_DRAW);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.colors);
    gl.bufferData(gl.ARRAY_BUFFER, colors, gl.STATIC_DRAW);
    // The median distance from the centre (of a sample): a frame's far
    // background would make its radius a poor zoom.
    const sample = [];
    for (let i = 0; i < finite; i += Math.max(1, Math.floor(finite / 2000))) {
      sample.push(Math.hypot(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]));
    }
    sample.sort((a, b) => a - b);
    this.spread = sample.length ? sample[Math.floor(sample.length / 2)] : radius;
    this.count = finite;
    this.radius = radius;
    this.centre = centre;
    this.boxes = [];
    this.lineCount = 0;
    this.yaw = 0;
    this.pitch = 0;
    this.distance = 2.6 * radius;
    this.draw();
  }

  // boxes: [{corners: 8 × [x, y, z] (corner k has bit 0 → +x, bit 1 → +y,
  // bit 2 → +z of the box), label, selected}], in the cloud's frame.
  setBoxes(boxes) {
    this.boxes = boxes;
    const edges = [[0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3], [4, 6], [5, 7],
                   [0, 4], [1, 5], [2, 6], [3, 7]];
    const positions = [];
    const colors = [];
    for (const box of boxes) {
      const color = box.selected ? [1, 0.35, 0.2] : [1, 0.85, 0.1];
      for (const [a, b] of edges) {
        for (const corner of [box.corners[a], box.corners[b]]) {
          for (let k = 0; k < 3; ++k) positions.push(corner[k] - this.centre[k]);
          colors.push(...color);
        }
      }
    }
    this.lineCount = positions.length / 3;
    if (this.gl) {
      const gl = this.gl;
      gl.bindBuffer(gl.ARRAY_BUFFER, this.linePositions);
      gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(positions), gl.STATIC_DRAW);
      gl.bindBuffer(gl.ARRAY_BUFFER, this.lineColors);
      gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(colors), gl.STATIC_DRAW);
    }
    this.draw();
  }

  // Each box's label above its highest corner, on the labels canvas.
  drawLabels(transform) {
    if (!this.labels) return;
    const context = this.labels.getContext('2d');
    context.clearRect(0, 0, this.labels.width, this.labels.height);
    context.font = '13px sans-serif';
    context.textAlign = 'center';
    for (const box of this.boxes) {
      let best = null;
      for (const corner of box.corners) {
        const p = [corner[0] - this.centre[0], corner[1] - this.centre[1],
                   corner[2] - this.centre[2], 1];
        const clip = [0, 1, 2, 3].map(
            (r) => transform[r] * p[0] + transform[4 + r] * p[1] +
                   transform[8 + r] * p[2] + transform[12 + r] * p[3]);
        if (clip[3] <= 0) continue;
        const x = (clip[0] / clip[3] + 1) / 2 * this.labels.width;
        const y = (1 - clip[1] / clip[3]) / 2 * this.labels.height;
        if (!best || y < best[1]) best = [x, y];
      }
      if (!best) continue;
      const text = box.label;
      const width = context.measureText(text).width + 8;
      context.fillStyle = box.selected ? '#ff5a33' : '#ffd91a';
      context.fillRect(best[0] - width / 2, best[1] - 20, width, 17);
      context.fillStyle = '#000';
      context.fillText(text, best[0], best[1] - 7);
    }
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
                 this.pointSize * (window.devicePixelRatio || 1));
    for (const [name, buffer] of [['position', this.positions], ['color', this.colors]]) {
      const location = gl.getAttribLocation(this.program, name);
      gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
      gl.enableVertexAttribArray(location);
      gl.vertexAttribPointer(location, 3, gl.FLOAT, false, 0, 0);
    }
    gl.drawArrays(gl.POINTS, 0, this.count);
    if (this.lineCount > 0) {
      for (const [name, buffer] of [['position', this.linePositions],
                                    ['color', this.lineColors]]) {
        const location = gl.getAttribLocation(this.program, name);
        gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
        gl.enableVertexAttribArray(location);
        gl.vertexAttribPointer(location, 3, gl.FLOAT, false, 0, 0);
      }
      gl.disable(gl.DEPTH_TEST);
      gl.drawArrays(gl.LINES, 0, this.lineCount);
    }
    this.drawLabels(transform);
  }
}
