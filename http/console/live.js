// The live panel: requests per second and p50/p95/p99 latency by RPC, from
// Prometheus's /metrics between two scrapes.

import {$, authHeaders} from './api.js';

const LIVE_SECONDS = 3;

// Prometheus text → {name: [{labels, value}]} for the series the panel uses.
function parseMetrics(text) {
  const series = {};
  for (const line of text.split('\n')) {
    const match = /^(\w+)(?:\{([^}]*)\})? (\S+)$/.exec(line);
    if (!match) continue;
    const labels = {};
    for (const pair of (match[2] || '').matchAll(/(\w+)="([^"]*)"/g)) labels[pair[1]] = pair[2];
    (series[match[1]] = series[match[1]] || []).push({labels, value: Number(match[3])});
  }
  return series;
}

// Per RPC: its count and cumulative latency buckets [[le, count], ...].
function latencyByRpc(series) {
  const rpcs = {};
  for (const {labels, value} of series.objmem_request_seconds_bucket || []) {
    const rpc = (rpcs[labels.rpc] = rpcs[labels.rpc] || {buckets: [], count: 0});
    rpc.buckets.push([labels.le === '+Inf' ? Infinity : Number(labels.le), value]);
  }
  for (const {labels, value} of series.objmem_request_seconds_count || []) {
    if (rpcs[labels.rpc]) rpcs[labels.rpc].count = value;
  }
  return rpcs;
}

// histogram_quantile over the calls between two scrapes.
function quantile(q, buckets) {
  const total = buckets[buckets.length - 1][1];
  if (total <= 0) return null;
  const rank = q * total;
  let lower = 0, below = 0;
  for (const [le, count] of buckets) {
    if (count >= rank) {
      if (le === Infinity) return lower;
      return lower + (le - lower) * ((rank - below) / Math.max(1e-9, count - below));
    }
    lower = le;
    below = count;
  }
  return lower;
}

let previous = null;  // the last scrape, by RPC
let previousAt = 0;

async function refresh() {
  const response = await fetch('/metrics', {headers: authHeaders()});
  if (!response.ok) return;
  const now = performance.now();
  const rpcs = latencyByRpc(parseMetrics(await response.text()));
  const body = $('live');
  body.replaceChildren();
  for (const [name, rpc] of Object.entries(rpcs)) {
    const before = previous && previous[name];
    const seconds = (now - previousAt) / 1000;
    const recent = before ? rpc.buckets.map(([le, c], i) => [le, c - before.buckets[i][1]])
                        : rpc.buckets;
    const calls = recent[recent.length - 1][1];
    if (rpc.count === 0) continue;
    const row = body.insertRow();
    row.dataset.rpc = name;
    const ms = (q) => {
      const value = calls > 0 ? quantile(q, recent) : null;
      return value === null ? '—' : (value * 1000).toFixed(2);
    };
    const cells = [name, before ? (calls / seconds).toFixed(1) : '—',
                   ms(0.5), ms(0.95), ms(0.99), rpc.count];
    cells.forEach((text, i) => {
      const cell = row.insertCell();
      cell.textContent = text;
      if (i > 0) cell.className = 'number';
    });
  }
  previous = rpcs;
  previousAt = now;
}

// Scrapes now and every LIVE_SECONDS; a failed scrape leaves the table.
export function startLive() {
  refresh().catch(() => {});
  setInterval(() => refresh().catch(() => {}), LIVE_SECONDS * 1000);
}
