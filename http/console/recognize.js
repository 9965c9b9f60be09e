// The recognize panel: a dropped or picked file recognized, with Confirm,
// Correct (by the recognition's id) and Teach as new.

import {$, api, apiFrame, clearMessage, query, report, showMessage, wireFileDrop}
  from './api.js';

export class RecognizePanel {
  // view: the PointView; showInstance(id): a neighbour's instance;
  // changed(): called after the memory changed.
  constructor(view, showInstance, changed) {
    this.view = view;
    this.showInstance = showInstance;
    this.changed = changed;
    this.bytes = null;   // the file's bytes, to teach
    this.result = null;  // the last recognition, to correct
    this.wire();
  }

  async recognize(file) {
    clearMessage();
    $('recognize-error').hidden = true;
    $('recognition').hidden = true;
    this.result = null;
    const bytes = await file.arrayBuffer();
    let cloud;
    try {
      cloud = (await apiFrame('POST', '/v1/decode', bytes, 'application/octet-stream')).cloud;
    } catch (error) {
      $('recognize-error').textContent =
          `${file.name} is not a point cloud objmem can read: ${error.message}`;
      $('recognize-error').hidden = false;
      return;
    }
    this.bytes = bytes;
    this.view.show(cloud, `${file.name} · ${cloud.point_count} points`);
    const result = await api('POST', '/v1/recognize' + query({top_k: 5}), bytes,
                             'application/octet-stream');
    this.result = result;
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
      item.addEventListener('click', () => this.showInstance(neighbour.instance_id).catch(report));
      list.append(item);
    }
    $('recognition').hidden = false;
  }

  async correct(label) {
    const answer = await api('POST', '/v1/correct' + query({
      label, recognition_id: this.result.recognition_id}));
    showMessage(`Corrected to '${label}': stored as instance ${answer.instance_id}.`, true);
    $('recognize-result').textContent = label;
    await this.changed();
  }

  async teach(label) {
    const answer = await api('POST', '/v1/teach' + query({label}), this.bytes,
                             'application/octet-stream');
    showMessage(`Taught '${label}': stored as instance ${answer.instance_id}.`, true);
    await this.changed();
  }

  wire() {
    wireFileDrop($('drop-zone'), $('recognize-file'), (file) => this.recognize(file));
    $('confirm-button').addEventListener('click', () => {
      // As in the paper's protocol, a right answer changes nothing.
      showMessage(`Confirmed '${$('recognize-result').textContent}'; the memory is unchanged.`, true);
      $('recognition').hidden = true;
    });
    $('correct-form').addEventListener('submit', (e) => {
      e.preventDefault();
      this.correct($('correct-label').value.trim()).catch(report);
    });
    $('teach-form').addEventListener('submit', (e) => {
      e.preventDefault();
      this.teach($('teach-label').value.trim()).catch(report);
    });
  }
}
