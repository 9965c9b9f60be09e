// The scene panel: a whole frame dropped or picked, its table found and
// every object on it recognized (POST /v1/recognize-scene, sent once and
// answered with its frame in binary); the frame drawn with each object's
// box and label. Clicking an object shows its
// recognition with Confirm, Correct (by its recognition id) and Teach as
// new (which stores that object's points).

import {$, api, apiFrame, clearMessage, query, report, showMessage, wireFileDrop}
  from './api.js';
import {PointView} from './point_view.js';

// The 8 corners of an oriented box (centre, quaternion x y z w, extents).
export function corners(box) {
  const [x, y, z, w] = box.orientation;
  const r = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
             [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
             [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]];
  const out = [];
  for (let k = 0; k < 8; ++k) {
    const s = [k & 1 ? 0.5 : -0.5, k & 2 ? 0.5 : -0.5, k & 4 ? 0.5 : -0.5];
    out.push([0, 1, 2].map((row) => box.center[row] +
        r[row][0] * s[0] * box.extents[0] + r[row][1] * s[1] * box.extents[1] +
        r[row][2] * s[2] * box.extents[2]));
  }
  return out;
}

export class ScenePanel {
  // changed(): called after the memory changed.
  constructor(changed) {
    this.changed = changed;
    this.view = new PointView($('scene-view'), $('scene-caption'), $('scene-labels'));
    this.view.pointSize = 1.5;
    this.cloud = null;     // the decoded frame
    this.scene = null;     // the last answer
    this.selected = -1;
    this.wire();
  }

  label(object) { return object.known ? object.label : 'unknown'; }

  async recognize(file) {
    clearMessage();
    $('scene-error').hidden = true;
    $('scene-selection').hidden = true;
    $('scene-objects').replaceChildren();
    this.scene = null;
    this.selected = -1;
    const started = performance.now();
    const bytes = await file.arrayBuffer();
    try {
      ({cloud: this.cloud, answer: this.scene} = await apiFrame(
          'POST', '/v1/recognize-scene' + query({top_k: 3, include_points: true}), bytes,
          'application/octet-stream'));
    } catch (error) {
      $('scene-error').textContent = `${file.name}: ${error}`;
      $('scene-error').hidden = false;
      return;
    }
    const scene = this.scene;
    const table = scene.plane
        ? `table of ${scene.plane.inlier_count} points` : 'no table';
    this.view.show(this.cloud, `${file.name} · ${table} · ${scene.objects.length} objects`);
    this.view.distance = 2.2 * this.view.spread;
    // From the file picked to the frame drawn (the browser test reads it).
    document.body.dataset.sceneShownMs = (performance.now() - started).toFixed(0);
    $('scene-reason').textContent = scene.reason;
    $('scene-reason').hidden = !scene.reason;
    const list = $('scene-objects');
    scene.objects.forEach((object, index) => {
      const item = document.createElement('li');
      item.dataset.index = index;
      item.dataset.label = this.label(object);
      const size = object.box.extents.map((e) => (100 * e).toFixed(0)).join(' × ');
      item.textContent = `${this.label(object)} · ${object.distance.toFixed(4)} · ` +
          `${object.point_count} points · ${size} cm`;
      item.addEventListener('click', () => this.select(index));
      list.append(item);
    });
    if (scene.objects_not_recognized > 0) {
      const item = document.createElement('li');
      item.className = 'subtle';
      item.textContent = `${scene.objects_not_recognized} more objects not recognized`;
      list.append(item);
    }
    this.drawBoxes();
  }

  drawBoxes() {
    this.view.setBoxes(this.scene.objects.map((object, index) => ({
      corners: corners(object.box),
      label: this.label(object),
      selected: index === this.selected,
    })));
  }

  select(index) {
    this.selected = index;
    const object = this.scene.objects[index];
    $('scene-result').textContent = this.label(object);
    $('scene-distance').textContent = object.distance.toFixed(4);
    $('scene-id').textContent = `recognition ${object.recognition_id}`;
    for (const item of $('scene-objects').children) {
      item.classList.toggle('selected', Number(item.dataset.index) === index);
    }
    $('scene-selection').hidden = false;
    this.drawBoxes();
  }

  // The selected object's points, as the API's JSON cloud.
  selectedPoints() {
    const object = this.scene.objects[this.selected];
    const xyz = [];
    const rgb = [];
    for (const i of object.point_indices) {
      xyz.push(...this.cloud.xyz.slice(3 * i, 3 * i + 3));
      if (this.cloud.rgb.length) rgb.push(...this.cloud.rgb.slice(3 * i, 3 * i + 3));
    }
    return JSON.stringify(rgb.length ? {xyz, rgb} : {xyz});
  }

  async correct(label) {
    const object = this.scene.objects[this.selected];
    const answer = await api('POST', '/v1/correct' + query({
      label, recognition_id: object.recognition_id}));
    showMessage(`Corrected to '${label}': stored as instance ${answer.instance_id}.`, true);
    object.known = true;
    object.label = label;
    this.select(this.selected);
    await this.changed();
  }

  async teach(label) {
    const object = this.scene.objects[this.selected];
    const answer = await api('POST', '/v1/teach' + query({label}), this.selectedPoints(),
                             'application/json');
    showMessage(`Taught '${label}' from the scene: stored as instance ${answer.instance_id}.`,
                true);
    object.known = true;
    object.label = label;
    this.select(this.selected);
    await this.changed();
  }

  wire() {
    wireFileDrop($('scene-drop-zone'), $('scene-file'), (file) => this.recognize(file));
    $('scene-confirm').addEventListener('click', () => {
      showMessage(`Confirmed '${$('scene-result').textContent}'; the memory is unchanged.`,
                  true);
      $('scene-selection').hidden = true;
    });
    $('scene-correct-form').addEventListener('submit', (e) => {
      e.preventDefault();
      this.correct($('scene-correct-label').value.trim()).catch(report);
    });
    $('scene-teach-form').addEventListener('submit', (e) => {
      e.preventDefault();
      this.teach($('scene-teach-label').value.trim()).catch(report);
    });
  }
}
