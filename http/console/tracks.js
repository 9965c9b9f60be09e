// The tracks panel: frames dropped or picked (several at once, in name
// order) run through one tracking session (POST /v1/track, a frame at a
// time, each sent once and answered with its frame in binary), or a
// robot's live session watched (the sessions open on the replica, GET
// /v1/sessions; its latest frame with its points, GET /v1/sessions/frame,
// asked for every WATCH_MS and sent only when newer); the latest frame
// drawn with each track's box and "#ID LABEL CONFIDENCE". Clicking a track
// teaches it (POST /v1/correct by robot, session and track id: its views,
// unlike one another, in one write). Below, where each category was last
// seen by any robot's tracks (GET /v1/sightings), kept fresh.

import {$, api, apiFrame, clearMessage, query, report, showMessage, wireFileDrop}
  from './api.js';
import {PointView} from './point_view.js';
import {corners} from './scene.js';

const SIGHTINGS_SECONDS = 3;
const WATCH_MS = 400;

export class TracksPanel {
  // changed(): called after the memory changed.
  constructor(changed) {
    this.changed = changed;
    this.view = new PointView($('tracks-view'), $('tracks-caption'), $('tracks-labels'));
    this.view.pointSize = 1.5;
    this.frame = null;      // the latest answer
    this.selected = null;   // a track id
    this.watched = null;    // {robot, session, frame}: a robot's live session
    this.wire();
    this.refresh();
    setInterval(() => this.refresh(), SIGHTINGS_SECONDS * 1000);
    setInterval(() => this.watch().catch(() => {}), WATCH_MS);
  }

  refresh() {
    this.sightings().catch(() => {});
    this.sessions().catch(() => {});
  }

  session() {
    return this.watched ? this.watched.session : ($('tracks-session').value.trim() || 'console');
  }

  // The robots' open sessions in the watch list, the selection kept.
  async sessions() {
    const answer = await api('GET', '/v1/sessions');
    const select = $('tracks-watch');
    const chosen = select.value;
    const options = [new Option('(no session)', '')];
    for (const s of answer.sessions) {
      const value = JSON.stringify([s.robot_id, s.session]);
      options.push(new Option(`${s.robot_id} · ${s.session} (${s.frames} frames)`, value));
    }
    if (chosen && !options.some((o) => o.value === chosen)) {
      options.push(new Option(`${JSON.parse(chosen).join(' · ')} (ended)`, chosen));
    }
    select.replaceChildren(...options);
    select.value = chosen;
  }

  // The watched session's frame, when a newer one is there.
  async watch() {
    const watched = this.watched;
    if (!watched || this.watching) return;
    this.watching = true;
    try {
      const frame = await apiFrame('GET', '/v1/sessions/frame' + query({
        robot: watched.robot, session: watched.session, points: true,
        after_frame: watched.frame}));
      if (watched !== this.watched || !frame.answer.latest) return;
      // A frame answered before the watch began has no points kept: the
      // robot's next one will.
      if (frame.cloud.point_count === 0) {
        $('tracks-caption').textContent =
            `${watched.robot} · ${watched.session}: waiting for its next frame`;
        return;
      }
      watched.frame = frame.answer.latest.frame;
      this.show(`${watched.robot}'s camera`, {cloud: frame.cloud, answer: frame.answer.latest});
    } catch (error) {
      $('tracks-error').textContent = `watching ${watched.robot} · ${watched.session}: ${error}`;
      $('tracks-error').hidden = false;
    } finally {
      this.watching = false;
    }
  }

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
      label, session: this.session(), track_id: trackId,
      robot: this.watched ? this.watched.robot : undefined}));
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
    wireFileDrop($('tracks-drop-zone'), $('tracks-file'), (files) => {
      $('tracks-watch').value = '';
      this.watched = null;
      this.run(files);
    });
    $('tracks-watch').addEventListener('change', () => {
      const value = $('tracks-watch').value;
      $('tracks-error').hidden = true;
      if (!value) {
        this.watched = null;
        return;
      }
      const [robot, session] = JSON.parse(value);
      this.watched = {robot, session, frame: undefined};
    });
    $('tracks-teach-form').addEventListener('submit', (e) => {
      e.preventDefault();
      this.teach($('tracks-teach-label').value.trim()).catch(report);
    });
  }
}
