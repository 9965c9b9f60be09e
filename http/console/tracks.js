// The tracks panel: frames dropped or picked (several at once, in name
// order) run through one tracking session (POST /v1/track, a frame at a
// time, each sent once and answered with its frame in binary); the latest
// frame drawn with each track's box and "#ID LABEL CONFIDENCE". Clicking a
// track teaches it (POST /v1/correct by session and track id: its views,
// unlike one another, in one write). Below, where each category was last
// seen by any robot's tracks (GET /v1/sightings), kept fresh.

import {$, api, apiFrame, clearMessage, query, report, showMessage, wireFileDrop}
  from './api.js';
import {PointView} from './point_view.js';
import {corners} from './scene.js';

const SIGHTINGS_SECONDS = 3;

export class TracksPanel {
  // changed(): called after the memory changed.
  constructor(changed) {
    this.changed = changed;
    this.view = new PointView($('tracks-view'), $('tracks-caption'), $('tracks-labels'));
    this.view.pointSize = 1.5;
    this.frame = null;      // the latest answer
    this.selected = null;   // a track id
    this.wire();
    this.sightings().catch(() => {});
    setInterval(() => this.sightings().catch(() => {}), SIGHTINGS_SECONDS * 1000);
  }

  session() { return $('tracks-session').value.trim() || 'console'; }

  trackName(track) {
    return `#${track.track_id} ${track.fused_label || '?'} ${track.confidence.toFixed(2)}`;
  }

  async run(files) {
    clearMessage();
    $('tracks-error').hidden = true;
    const ordered = [...files].sort((a, b) => a.name.localeCompare(b.name));
    for (const file of ordered) {
      let frame;
      try {
        frame = await apiFrame('POST', '/v1/track' + query({session: this.session(), top_k: 3}),
                               await file.arrayBuffer(), 'application/octet-stream');
      } catch (error) {
        $('tracks-error').textContent = `${file.name}: ${error}`;
        $('tracks-error').hidden = false;
        return;
      }
      this.show(file.name, frame);
    }
    await this.sightings();
  }

  show(name, {cloud, answer}) {
    this.frame = answer;
    this.view.show(cloud, `${name} · session ${answer.session}, frame ${answer.frame} · ` +
                          `${answer.objects.length} tracks`);
    this.view.distance = 2.2 * this.view.spread;
    const list = $('tracks-list');
    list.replaceChildren();
    for (const track of answer.objects) {
      const item = document.createElement('li');
      item.dataset.trackId = track.track_id;
      item.dataset.label = track.fused_label;
      item.dataset.state = track.track_state;
      item.textContent = `${this.trackName(track)} · ${track.track_state} · ` +
          `${track.frames_seen} frames · this frame: ${track.known ? track.label : 'unknown'}`;
      item.addEventListener('click', () => this.select(track.track_id));
      list.append(item);
    }
    for (const ended of answer.ended) {
      const item = document.createElement('li');
      item.className = 'subtle';
      item.textContent = `#${ended} ended`;
      list.append(item);
    }
    if (answer.objects.some((t) => t.track_id === this.selected)) {
      this.select(this.selected);
    } else {
      this.selected = null;
      $('tracks-selection').hidden = true;
      this.drawBoxes();
    }
  }

  drawBoxes() {
    // The frame is drawn in the camera's frame: so are the boxes.
    this.view.setBoxes(this.frame.objects.map((track) => ({
      corners: corners(track.camera.box),
      label: this.trackName(track),
      selected: track.track_id === this.selected,
    })));
  }

  select(trackId) {
    this.selected = trackId;
    const track = this.frame.objects.find((t) => t.track_id === trackId);
    $('tracks-selected').textContent = this.trackName(track);
    for (const item of $('tracks-list').children) {
      item.classList.toggle('selected', Number(item.dataset.trackId) === trackId);
    }
    $('tracks-selection').hidden = false;
    this.drawBoxes();
  }

  async teach(label) {
    const trackId = this.selected;
    const answer = await api('POST', '/v1/correct' + query({
      label, session: this.session(), track_id: trackId}));
    const views = answer.instance_ids ? answer.instance_ids.length : 1;
    showMessage(`Taught track #${trackId} as '${label}': ${views} views stored.`, true);
    await this.changed();
  }

  async sightings() {
    const answer = await api('GET', '/v1/sightings' + query({limit: 50}));
    const body = $('sightings');
    body.replaceChildren();
    for (const seen of answer.sightings) {
      const row = body.insertRow();
      row.dataset.label = seen.label;
      row.dataset.trackId = seen.track_id;
      const where = seen.position.map((v) => v.toFixed(3)).join(' ');
      const cells = [seen.label, seen.confidence.toFixed(2), `${where} (${seen.frame || '—'})`,
                     `${seen.robot} · ${seen.session} #${seen.track_id}`,
                     new Date(seen.last_seen * 1000).toLocaleString()];
      cells.forEach((text, i) => {
        const cell = row.insertCell();
        cell.textContent = text;
        if (i === 1) cell.className = 'number';
      });
    }
    $('sightings-empty').hidden = answer.sightings.length > 0;
  }

  wire() {
    wireFileDrop($('tracks-drop-zone'), $('tracks-file'), (files) => this.run(files));
    $('tracks-teach-form').addEventListener('submit', (e) => {
      e.preventDefault();
      this.teach($('tracks-teach-label').value.trim()).catch(report);
    });
  }
}
