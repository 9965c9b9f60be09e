// The tokens panel, an admin's only: the memory's bearer tokens with their
// robots, roles, last uses and own limits (blank: the server's flags); a new token's secret shown once; a
// two-click revoke. Hidden unless GET /v1/tokens answers (an admin's token).

import {$, api, query, report, showMessage} from './api.js';

function when(unixMicros) {
  return unixMicros ? new Date(unixMicros / 1000).toLocaleString() : 'never';
}

// A token's own limit, or the server's flag's where it sets none.
function limit(value) {
  if (value === undefined) return "server's";
  return value === 0 ? 'no limit' : String(value);
}

export class TokensPanel {
  constructor() {
    $('tokens-form').addEventListener('submit', (e) => {
      e.preventDefault();
      this.add().catch(report);
    });
  }

  // Shows the panel with the list when this token may manage tokens, and
  // hides it otherwise (a reader's, a teacher's, or an open server's).
  async load() {
    let listing = null;
    try {
      listing = await api('GET', '/v1/tokens');
    } catch (error) {
      if (error.status === 403 || error.code === 'FAILED_PRECONDITION') {
        $('tokens-panel').hidden = true;
        return;
      }
      throw error;
    }
    $('tokens-panel').hidden = false;
    const body = $('tokens');
    body.replaceChildren();
    for (const token of listing.tokens) body.append(this.row(token));
  }

  row(token) {
    const row = document.createElement('tr');
    row.dataset.robot = token.robot_id;
    for (const text of [token.robot_id, token.role, when(token.created_unix_micros),
                        when(token.last_used_unix_micros),
                        token.expires_unix_micros ? when(token.expires_unix_micros) : 'never',
                        limit(token.max_calls_in_flight), limit(token.max_calls_per_second),
                        token.sha256_prefix]) {
      row.insertCell().textContent = text;
    }
    const revoke = document.createElement('button');
    revoke.className = 'danger revoke';
    revoke.textContent = 'Revoke';
    revoke.addEventListener('click', () => this.revoke(token.robot_id, revoke).catch(report));
    row.insertCell().append(revoke);
    return row;
  }

  async add() {
    const days = Number($('tokens-days').value || 0);
    // A limit left blank is not sent (query drops it): the server's.
    const added = await api('POST', '/v1/tokens' + query({
      robot: $('tokens-robot').value.trim(), role: $('tokens-role').value,
      expires_in_seconds: Math.round(days * 86400),
      max_calls_in_flight: $('tokens-in-flight').value,
      max_calls_per_second: $('tokens-rate').value}));
    $('tokens-secret').textContent = added.token;
    $('tokens-new').hidden = false;
    $('tokens-robot').value = '';
    $('tokens-in-flight').value = '';
    $('tokens-rate').value = '';
    showMessage(`Added a ${added.role} token for ${added.robot_id}: copy its secret now, ` +
                'it is not shown again.', true);
    await this.load();
  }

  // A first click arms the button, a second within 4 s revokes.
  async revoke(robot, button) {
    if (!button.dataset.armed) {
      button.dataset.armed = 'yes';
      button.textContent = 'Really revoke?';
      setTimeout(() => { delete button.dataset.armed; button.textContent = 'Revoke'; }, 4000);
      return;
    }
    const revoked = await api('DELETE', `/v1/tokens/${encodeURIComponent(robot)}`);
    $('tokens-new').hidden = true;
    showMessage(`Revoked ${revoked.revoked_count} token(s) of ${robot}.`, true);
    await this.load();
  }
}
