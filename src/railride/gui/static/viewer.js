// The offline viewer: summary.json as a tree, the PNG plots, one channel of
// timeseries.nc at a time as an interactive chart (drag to zoom, double-click to reset).
/* global uPlot */
import { padded } from './plots.js';

const $ = (id) => document.getElementById(id);
const COLOURS = ['#1f5fbf', '#e07b00', '#1a7f37', '#8e44ad', '#c62828', '#7a7f8a'];
let chart = null;

function tree(value, key) {
  if (value !== null && typeof value === 'object') {
    const d = document.createElement('details');
    const entries = Array.isArray(value) ? value.map((v, i) => [i, v]) : Object.entries(value);
    d.innerHTML = `<summary><span class="k">${key}</span> ${Array.isArray(value) ? `[${value.length}]` : `{${entries.length}}`}</summary>`;
    d.open = key === 'summary' || key === 'results';
    for (const [k, v] of entries) d.appendChild(tree(v, k));
    return d;
  }
  const div = document.createElement('div');
  div.innerHTML = `<span class="k">${key}</span>: ${typeof value === 'number' ? Number(value.toPrecision(6)) : JSON.stringify(value)}`;
  return div;
}

async function show(name) {
  const reply = await fetch(`/api/series?name=${encodeURIComponent(name)}`);
  const data = await reply.json();
  if (!reply.ok) { $('error').textContent = data.error; $('error').hidden = false; return; }
  $('error').hidden = true;
  if (chart) chart.destroy();
  const el = $('chart');
  chart = new uPlot({
    title: `${data.name}${data.units ? ` (${data.units})` : ''}`, width: Math.max(el.clientWidth - 10, 400), height: 320,
    scales: { x: { time: false }, y: { range: padded(1e-9) } },
    series: [{ label: data.x_label }, ...data.series.map((s, i) => ({ label: s.label, stroke: COLOURS[i % COLOURS.length], width: 1.2, points: { show: false } }))],
    axes: [{ label: `${data.x_label}${data.x_units ? ` (${data.x_units})` : ''}` }, { label: data.units, size: 60 }],
  }, [data.x, ...data.series.map((s) => s.values)], el);
  window.railrideViewer = { channel: name, points: data.x.length, series: data.series.length };
}

async function main() {
  const run = await (await fetch('/api/run')).json();
  $('title').textContent = `railride · ${run.name}`;
  $('folder').textContent = run.folder;
  $('summary').appendChild(tree(run.summary, 'summary'));
  $('images').innerHTML = run.images.map((n) => `<figure><a href="/files/${n}" target="_blank"><img src="/files/${n}" alt="${n}" loading="lazy"></a><figcaption>${n}</figcaption></figure>`).join('');
  $('channels').innerHTML = run.channels.map((c) => `<option value="${c.name}">${c.name}${c.units ? ` (${c.units})` : ''} — ${c.dims.join(' × ')}</option>`).join('');
  $('channels').onchange = () => show($('channels').value);
  if (run.channels.length) await show(run.channels[0].name);
}
main();
