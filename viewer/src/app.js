// ces-view's page (docs/debugging.md, "Looking at a run: ces-view"). The data: window.CES_RUN
// (inline: header, every cycle's time, the whole run decimated, the events) and detail chunks
// (chunks/cNNNNN.js, each calling cesChunk(k, rows)) loaded by script tags when the slider
// reaches them: the page works from file:// with no server and no network.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import './style.css';
import {mapView, poseComponent} from './map_view.js';

const R = window.CES_RUN;
const H = R.header;
const W = H.world || null;
const state = {cycle: 0, chunks: new Map(), waiting: new Map(), filters: new Set(), drawn: -1};
const el = (tag, attrs = {}, ...kids) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const k of kids) e.append(k);
  return e;
};
const fmt = (v, d = 1) => (v === null || v === undefined || !Number.isFinite(v) ? '–' : v.toFixed(d));
const COLORS = ['#1f77b4', '#ff7f0e', '#2ca02c', '#9467bd', '#8c564b', '#e377c2', '#17becf', '#bcbd22'];
// A log's trace (ces-mcl) is drawn on its map; the simulator's in its corridor.
const view = H.robot === 'log' && H.map ? mapView(R, el, fmt) : null;

// ---- chunks ----
window.cesChunk = (k, rows) => {
  state.chunks.set(k, rows);
  const cbs = state.waiting.get(k) || [];
  state.waiting.delete(k);
  for (const [ok] of cbs) ok(rows);
};
function chunk(k) {
  if (state.chunks.has(k)) return Promise.resolve(state.chunks.get(k));
  return new Promise((ok, fail) => {
    if (state.waiting.has(k)) return state.waiting.get(k).push([ok, fail]);
    state.waiting.set(k, [[ok, fail]]);
    const s = document.createElement('script');
    s.src = `chunks/c${String(k).padStart(5, '0')}.js`;
    s.onerror = () => {
      const cbs = state.waiting.get(k) || [];
      state.waiting.delete(k);
      for (const [, no] of cbs) no(new Error(`${s.src} could not be loaded (is the page's chunks/ folder beside index.html?)`));
    };
    document.head.append(s);
  });
}
function cycleAt(t) { // the last cycle that starts at or before t
  let lo = 0, hi = R.t.length - 1;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (R.t[mid] <= t) lo = mid; else hi = mid - 1;
  }
  return lo;
}

// ---- layout ----
const app = document.getElementById('app');
const duration = R.t.length ? R.t[R.t.length - 1] : 0;
app.append(el('header', {},
  el('h1', {text: `${H.program} — ${R.file}`}),
  el('span', {class: 'meta', text: `robot ${H.robot}, seed ${H.seed}${W ? `, world ${W.name}` : ''}${H.run ? `, log ${H.run.log}, ${H.run.mode}` : ''}, ${R.cycles} cycles, ${fmt(duration / 60, 1)} min ${view ? 'of the log' : 'simulated'}, trace format v${H.version}`})));
const slider = el('input', {type: 'range', min: 0, max: Math.max(0, R.cycles - 1), value: 0, step: 1, id: 'slider', 'aria-label': 'time'});
const clock = el('span', {id: 'clock'});
const prev = el('button', {title: 'previous cycle (←)', text: '◀'});
const next = el('button', {title: 'next cycle (→)', text: '▶'});
const play = el('button', {title: 'play / pause', text: 'Play'});
app.append(el('div', {id: 'controls'}, prev, slider, next, play, clock));
const main = el('main');
app.append(main);

const corridor = el('canvas', {id: 'corridor', height: 220});
const legend = el('div', {class: 'legend'});
for (const [c, label] of [['#111', 'true pose'], ['#888', 'odometry'], ['#d62728', 'estimate'], ['#1f77b4', `particles (${R.position.join(', ')})`], ['#e0a040', 'people']])
  legend.append(el('span', {}, el('i', {style: `background:${c}`}), label));
const detail = el('div', {id: 'detail'});
if (view) main.append(el('div', {class: 'panel'}, el('h2', {text: view.title}), view.canvas, view.legend, detail));
else main.append(el('div', {class: 'panel'}, el('h2', {text: 'The corridor at this time'}), corridor, legend, detail));

const grid = el('div', {class: 'grid'});
main.append(grid);
const varsPanel = el('div', {class: 'panel', id: 'vars'}, el('h2', {text: 'Watched variables: the distribution now (left), mean ± sd over the run (right)'}));
const side = el('div');
grid.append(varsPanel, side);

// ---- the whole-run charts ----
const charts = [];
const TICKS = new Set(['collision', 'kidnap', 'restart']); // red ticks at the charts' bottom
function cursorHook(u) { // the current time as a vertical line; events as ticks
  const ctx = u.ctx;
  const x = Math.round(u.valToPos(R.t[state.cycle] ?? 0, 'x', true));
  ctx.save();
  ctx.strokeStyle = '#d62728';
  ctx.lineWidth = 1.5 * devicePixelRatio;
  ctx.beginPath();
  ctx.moveTo(x, u.bbox.top);
  ctx.lineTo(x, u.bbox.top + u.bbox.height);
  ctx.stroke();
  ctx.fillStyle = '#c62828';
  for (const [, kind, t] of R.events) {
    if (!TICKS.has(kind)) continue;
    const ex = u.valToPos(t, 'x', true);
    ctx.fillRect(ex - devicePixelRatio, u.bbox.top + u.bbox.height - 6 * devicePixelRatio, 2 * devicePixelRatio, 6 * devicePixelRatio);
  }
  ctx.restore();
}
function runChart(target, title, series, data, height = 150) {
  const u = new uPlot({
    width: 400, height, title,
    scales: {x: {time: false}},
    axes: [{label: 's'}, {}],
    legend: {live: false},
    cursor: {drag: {x: false, y: false}},
    series: [{label: 't'}, ...series.map((x) => ({points: {show: false}, ...x}))],
    bands: series.some((s) => s.band) ? [{series: [series.findIndex((s) => s.band === 'hi') + 1, series.findIndex((s) => s.band === 'lo') + 1], fill: 'rgba(31,119,180,0.18)'}] : [],
    hooks: {draw: [cursorHook]},
  }, data, target);
  u.over.addEventListener('click', () => {
    if (u.cursor.left >= 0) setCycle(cycleAt(u.posToVal(u.cursor.left, 'x')));
  });
  charts.push({u, target});
  return u;
}
function sizeCharts() {
  for (const {u, target} of charts) u.setSize({width: Math.max(200, target.clientWidth), height: u.height});
  for (const v of hists.values()) v.u.setSize({width: Math.max(200, v.box.clientWidth), height: v.u.height});
}

// ---- watched variables ----
const hists = new Map();
const truthOf = (name) => {
  if (R.run.estimates[name]) return R.run.estimates[name].truth;
  const k = {x: 0, y: 1, theta: 2}[view ? name.replace(/^.*\./, '') : name];
  return k === undefined ? null : R.run.pose[k];
};
for (const [name, v] of Object.entries(R.run.vars)) {
  const box = el('div', {class: 'hist'});
  const run = el('div', {class: 'run'});
  const stats = el('div', {class: 'stats'});
  varsPanel.append(el('div', {class: 'var', 'data-var': name}, el('h3', {text: `${name} (${v.kind})`}), box, run, stats));
  const truth = truthOf(name);
  const series = [
    {label: 'mean', stroke: '#1f77b4', width: 1.5, spanGaps: false},
    {label: 'mean + sd', stroke: 'rgba(31,119,180,0.35)', band: 'hi'},
    {label: 'mean - sd', stroke: 'rgba(31,119,180,0.35)', band: 'lo'},
  ];
  const data = [R.run.t, v.mean, v.hi, v.lo];
  if (truth) { series.push({label: 'truth', stroke: '#111', dash: [4, 3]}); data.push(truth); }
  if (v.kind !== 'vector') runChart(run, '', series, data);
  const u = new uPlot({
    width: 300, height: 150, scales: {x: {time: false}}, legend: {show: false},
    cursor: {show: false}, axes: [{}, {size: 50}],
    series: [{}, {label: 'weight', points: {show: false}, fill: 'rgba(31,119,180,0.5)', stroke: '#1f77b4', paths: uPlot.paths.bars({size: [0.95, 60]})}],
    hooks: {draw: [(uu) => {
      const d = hists.get(name);
      if (!d || d.truth === null || d.truth === undefined) return;
      const x = uu.valToPos(d.truth, 'x', true);
      uu.ctx.save();
      uu.ctx.strokeStyle = '#111';
      uu.ctx.setLineDash([4, 3]);
      uu.ctx.beginPath();
      uu.ctx.moveTo(x, uu.bbox.top);
      uu.ctx.lineTo(x, uu.bbox.top + uu.bbox.height);
      uu.ctx.stroke();
      uu.ctx.restore();
    }]},
  }, [[0], [0]], box);
  hists.set(name, {u, box, stats, kind: v.kind, truth: null});
}
if (!hists.size) varsPanel.append(el('p', {class: 'note', text: 'The program marked no variable (ces::watch, docs/trace-format.md).'}));

function histogram(p) {
  if (p.kind === 'vector') { // the mean per component
    return [p.mean.map((_, i) => i), p.mean];
  }
  const s = p.samples, w = p.weights;
  if (!s.length) return [[0], [0]];
  let lo = Math.min(...s), hi = Math.max(...s);
  if (p.kind === 'int') {
    const xs = [], ys = [];
    for (let v = Math.floor(lo); v <= Math.ceil(hi); ++v) { xs.push(v); ys.push(0); }
    s.forEach((v, i) => { ys[Math.round(v) - xs[0]] += w[i]; });
    return [xs, ys];
  }
  if (hi - lo < 1e-9 * Math.max(1, Math.abs(lo))) { lo -= 0.5; hi += 0.5; }
  const bins = 24, width = (hi - lo) / bins;
  const xs = Array.from({length: bins}, (_, i) => lo + (i + 0.5) * width);
  const ys = new Array(bins).fill(0);
  s.forEach((v, i) => { ys[Math.min(bins - 1, Math.floor((v - lo) / width))] += w[i]; });
  return [xs, ys];
}

// ---- side: events, training, core events ----
const kinds = new Map();
for (const e of R.events) kinds.set(e[1], (kinds.get(e[1]) || 0) + 1);
const filters = el('div', {id: 'filters'});
for (const [k, n] of [...kinds].sort()) {
  const box = el('input', {type: 'checkbox', 'data-kind': k});
  box.checked = true;
  state.filters.add(k);
  box.addEventListener('change', () => { box.checked ? state.filters.add(k) : state.filters.delete(k); listEvents(); });
  filters.append(el('label', {}, box, ` ${k} (${n})`));
}
const eventList = el('ol', {id: 'events'});
const coreTotals = Object.entries(R.run.core).map(([k, s]) => `${k}: ${fmt(s.reduce((a, v) => a + (v || 0), 0) * R.run.per, 0)}`).join(', ');
side.append(el('div', {class: 'panel'}, el('h2', {text: 'Events'}), kinds.size ? filters : el('p', {class: 'note', text: 'No events in this run.'}), eventList,
  el('p', {class: 'note', text: `Counted per cycle, not listed: ${coreTotals || 'none'} (chart below).`})));
const MAX_LISTED = 2000;
function describe(d) {
  return Object.entries(d).map(([k, v]) => `${k} ${Array.isArray(v) ? v.map((x) => fmt(x, 1)).join(', ') : typeof v === 'number' ? fmt(v, Number.isInteger(v) ? 0 : 2) : v}`).join('; ');
}
function listEvents() {
  eventList.replaceChildren();
  let shown = 0, hidden = 0;
  for (const [c, kind, t, d] of R.events) {
    if (!state.filters.has(kind)) continue;
    if (shown >= MAX_LISTED) { ++hidden; continue; }
    ++shown;
    const a = el('a', {href: `#cycle=${c}`, class: 'event-link', 'data-cycle': c, 'data-kind': kind},
      el('span', {class: `kind kind-${kind}`, text: kind}), ` t = ${fmt(t, 1)} s, cycle ${c}${Object.keys(d).length ? ': ' + describe(d) : ''}`);
    a.addEventListener('click', (ev) => { ev.preventDefault(); setCycle(c); });
    eventList.append(el('li', {'data-cycle': c}, a));
  }
  if (hidden) eventList.append(el('li', {class: 'note', text: `${hidden} more (untick a kind to see them)`}));
}
listEvents();

if (view) {
  const errorBox = el('div');
  side.prepend(el('div', {class: 'panel'}, el('h2', {text: 'Position error over the run (m): estimate to the log\'s pose'}), errorBox));
  runChart(errorBox, '', [{label: 'error', stroke: '#d62728', width: 1.5}, {label: 'max per point', stroke: 'rgba(214,39,40,0.35)'}],
    [R.run.t, R.run.error, R.run.errorMax], 160);
}
const lossBox = el('div');
side.append(el('div', {class: 'panel'}, el('h2', {text: 'Training losses per net (mean per cycle)'}), lossBox));
const nets = Object.keys(R.run.losses);
if (nets.length)
  runChart(lossBox, '', nets.map((n, i) => ({label: n, stroke: COLORS[i % COLORS.length], spanGaps: true})), [R.run.t, ...nets.map((n) => R.run.losses[n])], 200);
else lossBox.append(el('p', {class: 'note', text: 'No net was trained in this run (not a --train run).'}));
const coreBox = el('div');
side.append(el('div', {class: 'panel'}, el('h2', {text: 'Core events per cycle'}), coreBox));
runChart(coreBox, '', Object.keys(R.run.core).map((k, i) => ({label: k, stroke: COLORS[(i + 3) % COLORS.length]})), [R.run.t, ...Object.values(R.run.core)], 140);

// ---- the corridor ----
const bounds = (() => {
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  const add = (x, y) => { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); };
  if (W) for (const line of W.walls) for (const [x, y] of line) add(x, y);
  for (let i = 0; i < R.run.pose[0].length; ++i) if (R.run.pose[0][i] !== null) add(R.run.pose[0][i], R.run.pose[1][i]);
  if (!Number.isFinite(x0)) { x0 = 0; x1 = 1; y0 = 0; y1 = 1; }
  return {x0: x0 - 30, x1: x1 + 30, y0: y0 - 30, y1: y1 + 30};
})();
function drawCorridor(row) {
  const dpr = devicePixelRatio || 1;
  const cssW = corridor.clientWidth || 900;
  const s = cssW / (bounds.y1 - bounds.y0); // px per cm: y runs left to right, x bottom to top
  const cssH = Math.ceil((bounds.x1 - bounds.x0) * s);
  corridor.style.height = `${cssH}px`;
  corridor.width = Math.round(cssW * dpr);
  corridor.height = Math.round(cssH * dpr);
  const g = corridor.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, cssW, cssH);
  const X = (x, y) => (y - bounds.y0) * s, Y = (x) => (bounds.x1 - x) * s;
  const dot = (x, y, r, fill, stroke) => {
    g.beginPath();
    g.arc(X(x, y), Y(x), r, 0, 2 * Math.PI);
    if (fill) { g.fillStyle = fill; g.fill(); }
    if (stroke) { g.strokeStyle = stroke; g.stroke(); }
  };
  if (W) {
    g.strokeStyle = '#333';
    g.lineWidth = 2;
    for (const line of W.walls) {
      g.beginPath();
      line.forEach(([x, y], i) => (i ? g.lineTo(X(x, y), Y(x)) : g.moveTo(X(x, y), Y(x))));
      g.stroke();
    }
    g.lineWidth = 1;
    g.setLineDash([3, 3]);
    dot(W.home[0], W.home[1], W.home_radius * s, null, '#6a4c93');
    g.setLineDash([]);
    g.font = '12px system-ui, sans-serif';
    for (const [label, p, c] of [['home', W.home, '#6a4c93'], ['A', W.a, '#2e7d32'], ['B', W.b, '#2e7d32']]) {
      dot(p[0], p[1], 4, c);
      g.fillStyle = c;
      g.fillText(label, X(p[0], p[1]) + 6, Y(p[0]) - 6);
    }
  }
  if (!row) return;
  for (const [x, y] of row.people || []) dot(x, y, (W ? W.person_radius : 22) * s, 'rgba(224,160,64,0.6)', '#b07020');
  const [px, py] = R.position;
  const sx = row.probs[px], sy = row.probs[py];
  let particles = 0;
  if (sx && sy && sx.kind !== 'vector' && sy.kind !== 'vector') {
    // x and y are separate distributions: their subsamples paired by index, a draw from the
    // product of the two marginals (the program keeps no joint).
    const n = Math.min(sx.samples.length, sy.samples.length);
    const top = Math.max(...sx.weights.slice(0, n).map((w, i) => w * sy.weights[i]));
    for (let i = 0; i < n; ++i) {
      g.globalAlpha = 0.25 + 0.75 * (sx.weights[i] * sy.weights[i]) / top;
      dot(sx.samples[i], sy.samples[i], 3, '#1f77b4');
      ++particles;
    }
    g.globalAlpha = 1;
  }
  corridor.dataset.particles = particles;
  const robot = (p, stroke, fill) => {
    const r = (W ? W.robot_radius : 26) * s;
    dot(p[0], p[1], r, fill, stroke);
    g.beginPath();
    g.moveTo(X(p[0], p[1]), Y(p[0]));
    g.lineTo(X(p[0], p[1]) + Math.sin(p[2]) * r * 1.6, Y(p[0]) - Math.cos(p[2]) * r * 1.6);
    g.strokeStyle = stroke;
    g.stroke();
  };
  g.lineWidth = 1.5;
  if (row.odom_pose) robot(row.odom_pose, '#999', null);
  if (row.pose) robot(row.pose, '#111', 'rgba(0,0,0,0.08)');
  const ex = row.estimates && row.estimates[px], ey = row.estimates && row.estimates[py];
  const est = ex && ey ? [ex[0], ey[0]] : sx && sy ? [sx.mean, sy.mean] : null;
  if (est) {
    g.strokeStyle = '#d62728';
    g.lineWidth = 2;
    const cx = X(est[0], est[1]), cy = Y(est[0]);
    g.beginPath();
    g.moveTo(cx - 6, cy - 6); g.lineTo(cx + 6, cy + 6);
    g.moveTo(cx - 6, cy + 6); g.lineTo(cx + 6, cy - 6);
    g.stroke();
  }
  const err = est && row.pose ? Math.hypot(est[0] - row.pose[0], est[1] - row.pose[1]) : null;
  detail.textContent = `true pose (${fmt(row.pose?.[0])}, ${fmt(row.pose?.[1])}) cm, heading ${fmt(row.pose?.[2], 2)} rad` +
    (est ? `; estimate (${fmt(est[0])}, ${fmt(est[1])}) cm, error ${fmt(err)} cm` : '') +
    `; at home ${row.at_home ? 'yes' : 'no'}; camera gesture ${row.gesture}; collisions so far ${row.collisions}, deliveries ${row.deliveries}` +
    (row.events.length ? `; this cycle: ${row.events.map((e) => e.kind + (e.count > 1 ? ` ×${e.count}` : '')).join(', ')}` : '');
}

function drawDetail(row) {
  if (view) view.draw(row, detail); else drawCorridor(row);
  for (const [name, d] of hists) {
    const p = row.probs[name] || (view ? poseComponent(row, name) : null);
    if (!p) { d.stats.textContent = 'not watched at this cycle'; d.truth = null; d.u.setData([[], []]); continue; }
    const e = row.estimates && row.estimates[name];
    d.truth = e ? e[1] : p.truth !== undefined ? p.truth : p.kind === 'vector' ? null : ({x: row.pose?.[0], y: row.pose?.[1], theta: row.pose?.[2]})[name] ?? null;
    d.u.setData(histogram(p));
    d.stats.textContent = p.kind === 'vector'
      ? `n ${p.n}, ESS ${fmt(p.ess, 0)}, dim ${p.dim}`
      : `mean ${fmt(p.mean, 3)}, sd ${fmt(p.sd, 3)}, ESS ${fmt(p.ess, 0)} of ${p.n}, ${p.samples.length} of the samples shown` + (d.truth !== null ? `, truth ${fmt(d.truth, 3)}` : '');
  }
  for (const li of eventList.querySelectorAll('li.current')) li.classList.remove('current');
  for (const li of eventList.querySelectorAll(`li[data-cycle="${row.cycle}"]`)) li.classList.add('current');
  state.drawn = row.cycle;
}

// ---- time ----
let frame = 0;
function setCycle(c) {
  c = Math.max(0, Math.min(R.cycles - 1, Math.round(c)));
  state.cycle = c;
  slider.value = String(c);
  clock.textContent = `t = ${fmt(R.t[c] ?? 0, 1)} s, cycle ${c} of ${R.cycles}`;
  cancelAnimationFrame(frame);
  frame = requestAnimationFrame(() => { for (const {u} of charts) u.redraw(false, false); });
  const k = Math.floor(c / R.chunk);
  return chunk(k).then((rows) => {
    if (state.cycle === c) drawDetail(rows[c - k * R.chunk]);
    if (k + 1 < R.chunks) chunk(k + 1).catch(() => {});
  }, (e) => { detail.replaceChildren(el('span', {class: 'error', text: e.message})); throw e; });
}
slider.addEventListener('input', () => setCycle(Number(slider.value)));
prev.addEventListener('click', () => setCycle(state.cycle - 1));
next.addEventListener('click', () => setCycle(state.cycle + 1));
let timer = null;
play.addEventListener('click', () => {
  if (timer) { clearInterval(timer); timer = null; play.textContent = 'Play'; return; }
  play.textContent = 'Pause';
  timer = setInterval(() => { if (state.cycle + 1 >= R.cycles) play.click(); else setCycle(state.cycle + 1); }, 50);
});
document.addEventListener('keydown', (e) => {
  if (e.target === slider) return;
  if (e.key === 'ArrowRight') setCycle(state.cycle + 1);
  if (e.key === 'ArrowLeft') setCycle(state.cycle - 1);
});
window.addEventListener('resize', () => { sizeCharts(); if (state.drawn >= 0) setCycle(state.cycle); });

// For tests and scripts: the current cycle, moving it, and when the page became usable.
window.cesView = {
  get cycle() { return state.cycle; },
  get drawn() { return state.drawn; },
  setCycle,
  ready: false,
  readyMs: null,
};
sizeCharts();
const start = /^#cycle=(\d+)$/.exec(location.hash);
if (R.cycles) {
  setCycle(start ? Number(start[1]) : 0).then(() => {
    window.cesView.ready = true;
    window.cesView.readyMs = performance.now();
  });
} else {
  detail.textContent = 'The trace has no cycle.';
  if (!view) drawCorridor(null);
  window.cesView.ready = true;
  window.cesView.readyMs = performance.now();
}
