// The review page: the fleet's least certain answers, one at a time, most
// useful first, with the view in 3D and its nearest instances. Confirm,
// Correct to a category and Skip each take one click or key (c, Enter in
// the category field, s); each goes through POST /v1/review/{id}, which
// teaches the view once (a confirm or correct) under the reviewer's token.

import {$, api, query, report, showMessage} from './api.js';
import {PointView} from './point_view.js';

function when(unixMicros) {
  return new Date(unixMicros / 1000).toLocaleString();
}

export class ReviewPanel {
  // showInstance(id): shows a stored instance in the main 3D view;
  // changed(): called after an answer taught something.
  constructor(showInstance, changed) {
    this.showInstance = showInstance;
    this.changed = changed;
    this.entry = null;
    this.view = new PointView($('review-view'), $('review-caption'));
    $('review-confirm').addEventListener('click', () => this.answer('confirm').catch(report));
    $('review-skip').addEventListener('click', () => this.answer('skip').catch(report));
    $('review-correct-form').addEventListener('submit', (e) => {
      e.preventDefault();
      this.answer('correct', $('review-label').value.trim()).catch(report);
    });
    document.addEventListener('keydown', (e) => {
      if (!this.entry || e.target.tagName === 'INPUT' || e.ctrlKey || e.metaKey ||
          e.altKey) {
        return;
      }
      if (e.key === 'c') this.answer('confirm').catch(report);
      if (e.key === 's') this.answer('skip').catch(report);
    });
  }

  // The most useful pending entry, or word that none waits.
  async load() {
    const listing = await api('GET', '/v1/review' + query({limit: 100}));
    $('review-count').textContent = listing.entries.length === 100 ?
        '100 or more waiting' : `${listing.entries.length} waiting`;
    const next = listing.entries[0];
    $('review-empty').hidden = Boolean(next);
    this.entry = null;
    if (!next) {
      $('review-entry').hidden = true;
      return;
    }
    const entry = await api('GET', `/v1/review/${next.entry_id}`);
    this.entry = entry;
    const answer = entry.label || 'unknown';
    $('review-answer').textContent = answer;
    $('review-answer').dataset.entry = entry.entry_id;
    $('review-why').textContent =
        `${entry.reason}, usefulness ${entry.usefulness.toFixed(3)} · ` +
        `${entry.robot_id}, ${when(entry.unix_micros)}`;
    $('review-confirm').disabled = !entry.label;
    $('review-label').value = '';
    const list = $('review-neighbours');
    list.replaceChildren();
    for (const neighbour of entry.neighbours) {
      const item = document.createElement('li');
      const view = document.createElement('button');
      view.className = 'secondary';
      view.textContent = `${neighbour.label} · ${neighbour.distance.toFixed(4)}`;
      view.title = `show instance ${neighbour.instance_id}`;
      view.addEventListener('click',
                            () => this.showInstance(neighbour.instance_id).catch(report));
      item.append(view);
      list.append(item);
    }
    this.view.show(entry.cloud, `entry ${entry.entry_id} · ${entry.point_count} points`);
    // Shown once filled, so that what is on screen is the entry answered.
    $('review-entry').hidden = false;
  }

  async answer(action, label) {
    if (!this.entry) return;
    const id = this.entry.entry_id;
    this.entry = null;  // one answer per entry, however fast the keys
    let answered;
    try {
      answered = await api('POST', `/v1/review/${id}` +
                           query({action, label: label || undefined}));
    } catch (error) {
      await this.load();  // another reviewer's answer came first, say
      throw error;
    }
    showMessage(action === 'skip' ? `Skipped entry ${id}.` :
                `Entry ${id}: taught as instance ${answered.instance_id}.`, true);
    // A taught view changes the memory's panels, this one among them.
    await (action === 'skip' ? this.load() : this.changed());
  }
}
