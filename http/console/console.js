// The objmem console: what the fleet's memory holds, and a person's way to
// recognize, correct and teach. Plain ES modules over the server's JSON API
// (/v1/) and /metrics, one per panel; nothing is loaded from anywhere else.

import {$, clearMessage, forgetToken, onUnauthenticated, report, saveToken, token}
  from './api.js';
import {AuditPanel} from './audit.js';
import {InstanceBrowser} from './instances.js';
import {startLive} from './live.js';
import {loadOverview} from './overview.js';
import {PointView} from './point_view.js';
import {RecognizePanel} from './recognize.js';
import {ReviewPanel} from './review.js';
import {ScenePanel} from './scene.js';
import {TokensPanel} from './tokens.js';
import {TracksPanel} from './tracks.js';

function askForToken() {
  $('token-form').hidden = false;
  $('token-input').focus();
}

function wireToken(refresh) {
  $('token-forget').hidden = !token();
  $('token-form').addEventListener('submit', (e) => {
    e.preventDefault();
    saveToken($('token-input').value.trim());
    $('token-input').value = '';
    $('token-form').hidden = true;
    $('token-forget').hidden = false;
    clearMessage();
    refresh().catch(report);
  });
  $('token-forget').addEventListener('click', () => {
    forgetToken();
    location.reload();
  });
}

function start() {
  onUnauthenticated(askForToken);
  const view = new PointView($('instance-view'), $('view-caption'));
  let browser = null;
  const tokens = new TokensPanel();
  const audit = new AuditPanel();
  const refresh = async () => {
    await loadOverview((name) => browser.showCategory(name));
    await browser.load(true);
    await tokens.load();
    await audit.load();
    await review.load();
  };
  browser = new InstanceBrowser(view, refresh);
  const review = new ReviewPanel((id) => browser.show(id), refresh);
  new RecognizePanel(view, (id) => browser.show(id), refresh);
  new ScenePanel(refresh);
  new TracksPanel(refresh);
  wireToken(refresh);
  refresh().catch(report);
  startLive();
}

start();
