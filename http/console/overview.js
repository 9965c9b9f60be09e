// The overview panel: the server, its configuration, the categories with
// their counts and the robots that taught them.

import {$, api} from './api.js';

// Keeps the chosen value when it is still offered.
function fillSelect(select, values) {
  const chosen = select.value;
  select.replaceChildren(new Option('any', ''));
  for (const value of values) select.append(new Option(value, value));
  select.value = values.includes(chosen) ? chosen : '';
}

// Fills the panel; a click on a category calls chooseCategory(name).
export async function loadOverview(chooseCategory) {
  const [info, listing] = await Promise.all([
    api('GET', '/v1/info'), api('GET', '/v1/categories')]);
  $('server-line').textContent =
      `objmem ${info.server_version} · replica ${info.replica_id} · ` +
      `${info.storage} · memory version ${info.memory_version} · auth ${info.auth}`;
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
    item.addEventListener('click', () => chooseCategory(category.name));
    list.append(item);
    category.robots.forEach((robot) => robots.add(robot));
  }
  fillSelect($('filter-category'), listing.categories.map((c) => c.name));
  fillSelect($('filter-robot'), [...robots].sort());
}
