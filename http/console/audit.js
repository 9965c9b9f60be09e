// The audit panel: who changed the memory and its tokens, newest first,
// with the token each change came with (its SHA-256 prefix), filtered by
// robot and age and paged back. Hidden unless GET /v1/audit answers (an
// admin's token, or a server that checks none).

import {$, api, query, report} from './api.js';

const PAGE = 50;

function when(unixMicros) {
  return new Date(unixMicros / 1000).toLocaleString();
}

export class AuditPanel {
  constructor() {
    $('audit-form').addEventListener('submit', (e) => {
      e.preventDefault();
      this.load().catch(report);
    });
    $('audit-more').addEventListener('click', () => this.page().catch(report));
    this.oldest = 0;
  }

  // The newest page under the filters, or the panel hidden when this token
  // may not read the trail.
  async load() {
    this.oldest = 0;
    $('audit').replaceChildren();
    try {
      await this.page();
    } catch (error) {
      if (error.status === 403) {
        $('audit-panel').hidden = true;
        return;
      }
      throw error;
    }
    $('audit-panel').hidden = false;
  }

  // The next page back, below the oldest entry shown.
  async page() {
    const since = $('audit-since').value;
    const listing = await api('GET', '/v1/audit' + query({
      robot: $('audit-robot').value.trim() || undefined,
      since: since || undefined,
      before: this.oldest || undefined,
      limit: PAGE}));
    const body = $('audit');
    for (const entry of listing.entries) {
      body.append(this.row(entry));
      this.oldest = entry.id;
    }
    $('audit-more').hidden = listing.entries.length < PAGE;
  }

  row(entry) {
    const row = document.createElement('tr');
    row.dataset.action = entry.action;
    let target = entry.target;
    if (entry.instance_id) target += ` #${entry.instance_id}`;
    if (entry.role) target += ` (${entry.role})`;
    for (const text of [when(entry.unix_micros), entry.robot_id, entry.token_id || '-',
                        entry.replica_id || '-', entry.action, target, entry.count,
                        entry.memory_version]) {
      row.insertCell().textContent = text;
    }
    return row;
  }
}
