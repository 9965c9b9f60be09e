// The instance browser: stored instances by category and robot, with their
// provenance (a track's views: where they were seen), a view of each, and a
// two-click delete.

import {$, api, query, report, showMessage} from './api.js';

const PAGE_SIZE = 50;

// Where a track's view was seen: "track #7 of arm-2's desk, frame at 12.500 s".
function trackOrigin(track) {
  return `track #${track.track_id} of ${track.robot_id}'s ${track.session}, ` +
         `frame at ${track.stamp.toFixed(3)} s`;
}

export class InstanceBrowser {
  // view: the PointView; changed(): called after a delete.
  constructor(view, changed) {
    this.view = view;
    this.changed = changed;
    this.nextPage = '';
    $('filter-category').addEventListener('change', () => this.load(true).catch(report));
    $('filter-robot').addEventListener('change', () => this.load(true).catch(report));
    $('instances-more').addEventListener('click', () => this.load(false).catch(report));
  }

  // The first page (reset) or the next one.
  async load(reset) {
    if (reset) this.nextPage = '';
    const page = await api('GET', '/v1/instances' + query({
      category: $('filter-category').value, robot: $('filter-robot').value,
      page_size: PAGE_SIZE, page_token: this.nextPage}));
    const body = $('instances');
    if (reset) body.replaceChildren();
    for (const instance of page.instances) body.append(this.row(instance));
    this.nextPage = page.next_page_token;
    $('instances-more').hidden = !this.nextPage;
  }

  showCategory(name) {
    $('filter-category').value = name;
    this.load(true).catch(report);
  }

  async show(id) {
    const instance = await api('GET', `/v1/instances/${id}`);
    this.view.show(instance.cloud,
                   `instance ${instance.instance_id} · ${instance.label} · ` +
                   `${instance.point_count} points · ${instance.event} by ${instance.robot_id}` +
                   (instance.track ? ` · ${trackOrigin(instance.track)}` : ''));
  }

  row(instance) {
    const row = document.createElement('tr');
    row.dataset.id = instance.instance_id;
    const when = new Date(instance.created_unix_micros / 1000);
    const how = instance.track ? `${instance.event} · ${trackOrigin(instance.track)}`
                               : instance.event;
    for (const text of [instance.instance_id, instance.label, instance.robot_id,
                        how, when.toLocaleString(), instance.point_count]) {
      row.insertCell().textContent = text;
    }
    const actions = row.insertCell();
    const view = document.createElement('button');
    view.className = 'secondary view';
    view.textContent = 'View';
    view.addEventListener('click', () => this.show(instance.instance_id).catch(report));
    const remove = document.createElement('button');
    remove.className = 'danger delete';
    remove.textContent = 'Delete';
    remove.addEventListener('click', () => this.remove(instance, remove).catch(report));
    actions.append(view, ' ', remove);
    return row;
  }

  // A first click arms the button, a second within 4 s deletes.
  async remove(instance, button) {
    if (!button.dataset.armed) {
      button.dataset.armed = 'yes';
      button.textContent = 'Really delete?';
      setTimeout(() => { delete button.dataset.armed; button.textContent = 'Delete'; }, 4000);
      return;
    }
    await api('DELETE', `/v1/instances/${instance.instance_id}`);
    showMessage(`Deleted instance ${instance.instance_id} (${instance.label}).`, true);
    await this.changed();
  }
}
