// The map view of a log's trace (robot "log", ces-mcl: docs/trace-format.md, "A log's trace"):
// the occupancy grid, the reference and estimated paths up to the slider's cycle, and at the slider's
// cycle the particles of the watched pose, the reference pose (the log's scan-matched pose, the
// truth) and the estimate. Lengths are the trace's (metres).
//
// The grid is decoded once from the header's run lengths into an offscreen canvas (one pixel a
// cell, row 0 at the bottom), which each frame draws scaled: a frame costs one image draw and
// the particles, whatever the map's size. The zoom centres on the reference pose.

const FREE = [255, 255, 255], OCCUPIED = [34, 34, 34], UNKNOWN = [205, 208, 212];

function gridImage(m) {
  const c = document.createElement('canvas');
  c.width = m.width;
  c.height = m.height;
  const g = c.getContext('2d');
  const img = g.createImageData(m.width, m.height);
  let cell = 0;
  for (let i = 0; i < m.cells_rle.length; i += 2) {
    const v = m.cells_rle[i];
    const rgb = v < 0 ? UNKNOWN : v >= 50 ? OCCUPIED : FREE;
    for (let n = m.cells_rle[i + 1]; n > 0; --n, ++cell) {
      const ix = cell % m.width, iy = Math.floor(cell / m.width);
      const o = 4 * ((m.height - 1 - iy) * m.width + ix);
      img.data[o] = rgb[0];
      img.data[o + 1] = rgb[1];
      img.data[o + 2] = rgb[2];
      img.data[o + 3] = 255;
    }
  }
  g.putImageData(img, 0, 0);
  return c;
}

// A pose distribution's picked samples: [[x, y, theta], ...] and their weights.
export function poseParticles(row) {
  for (const p of Object.values(row.probs || {}))
    if (p.kind === 'pose') return p;
  return null;
}

export function mapView(R, el, fmt) {
  const m = R.header.map;
  const image = gridImage(m);
  const canvas = el('canvas', {id: 'map'});
  const zoom = el('select', {id: 'zoom', 'aria-label': 'zoom'});
  for (const z of [1, 2, 4, 8]) zoom.append(el('option', {value: z, text: z === 1 ? 'whole map' : `zoom ×${z} on the robot`}));
  const legend = el('div', {class: 'legend'});
  for (const [c, label] of [['#111', 'reference pose (the log\'s, the truth)'], ['#d62728', 'estimate'],
    ['#1f77b4', 'particles (the watched pose)'], ['#2e7d32', 'reference path so far'], ['#e08080', 'estimated path so far']])
    legend.append(el('span', {}, el('i', {style: `background:${c}`}), label));
  legend.append(zoom);
  const x0 = m.origin[0], y0 = m.origin[1];
  const x1 = x0 + m.width * m.resolution, y1 = y0 + m.height * m.resolution;
  let last = null;
  // A kidnapped run's carry is no motion: the paths break at its cycle.
  const carries = R.events.filter((e) => e[1] === 'kidnap').map((e) => e[0]);
  const carriedBefore = (i) => i > 0 && carries.some((c) => R.run.first[i - 1] < c && c <= R.run.first[i]);
  zoom.addEventListener('change', () => { if (last) draw(last.row, last.detail); });

  function draw(row, detail) {
    last = {row, detail};
    const dpr = devicePixelRatio || 1;
    const cssW = canvas.clientWidth || 900;
    const cssH = Math.min(Math.round(cssW * (y1 - y0) / (x1 - x0)), 640);
    canvas.style.height = `${cssH}px`;
    canvas.width = Math.round(cssW * dpr);
    canvas.height = Math.round(cssH * dpr);
    const g = canvas.getContext('2d');
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.fillStyle = `rgb(${UNKNOWN.join(',')})`;
    g.fillRect(0, 0, cssW, cssH);
    // The view: the whole map fitted, or a window 1/z of it about the reference pose.
    const z = Number(zoom.value) || 1;
    const fit = Math.min(cssW / (x1 - x0), cssH / (y1 - y0));
    const s = fit * z; // px per metre
    const cx = z > 1 && row.pose ? row.pose[0] : (x0 + x1) / 2;
    const cy = z > 1 && row.pose ? row.pose[1] : (y0 + y1) / 2;
    const X = (x) => cssW / 2 + (x - cx) * s, Y = (y) => cssH / 2 - (y - cy) * s;
    g.imageSmoothingEnabled = z < 4;
    g.drawImage(image, X(x0), Y(y1), (x1 - x0) * s, (y1 - y0) * s);
    const path = (xs, ys, stroke) => {
      g.beginPath();
      let on = false;
      for (let i = 0; i < xs.length && R.run.first[i] <= row.cycle; ++i) {
        if (xs[i] === null || ys[i] === null || carriedBefore(i)) { on = false; }
        if (xs[i] === null || ys[i] === null) continue;
        on ? g.lineTo(X(xs[i]), Y(ys[i])) : g.moveTo(X(xs[i]), Y(ys[i]));
        on = true;
      }
      g.strokeStyle = stroke;
      g.lineWidth = 1;
      g.stroke();
    };
    path(R.run.pose[0], R.run.pose[1], 'rgba(46,125,50,0.7)');
    if (R.run.estimate) path(R.run.estimate[0], R.run.estimate[1], 'rgba(214,39,40,0.45)');
    const p = poseParticles(row);
    let particles = 0;
    if (p && p.samples.length) {
      const top = Math.max(...p.weights);
      g.fillStyle = '#1f77b4';
      g.strokeStyle = '#1f77b4';
      for (let i = 0; i < p.samples.length; ++i) {
        const [px, py, pt] = p.samples[i];
        g.globalAlpha = 0.3 + 0.7 * p.weights[i] / top;
        g.beginPath();
        g.arc(X(px), Y(py), 2.5, 0, 2 * Math.PI);
        g.fill();
        g.beginPath();
        g.moveTo(X(px), Y(py));
        g.lineTo(X(px) + 7 * Math.cos(pt), Y(py) - 7 * Math.sin(pt));
        g.stroke();
        ++particles;
      }
      g.globalAlpha = 1;
    }
    canvas.dataset.particles = particles;
    canvas.dataset.firstParticle = p && p.samples.length ? p.samples[0].join(',') : '';
    const robot = (q, stroke, fill, r) => {
      g.beginPath();
      g.arc(X(q[0]), Y(q[1]), r, 0, 2 * Math.PI);
      if (fill) { g.fillStyle = fill; g.fill(); }
      g.strokeStyle = stroke;
      g.lineWidth = 2;
      g.stroke();
      g.beginPath();
      g.moveTo(X(q[0]), Y(q[1]));
      g.lineTo(X(q[0]) + 2 * r * Math.cos(q[2]), Y(q[1]) - 2 * r * Math.sin(q[2]));
      g.stroke();
    };
    const r = Math.max(5, 0.25 * s); // a robot of 0.25 m radius, at least 5 px
    if (row.pose) robot(row.pose, '#111', 'rgba(0,0,0,0.12)', r);
    if (row.estimate) robot(row.estimate, '#d62728', null, r * 0.8);
    const q = row.pose, e = row.estimate;
    detail.textContent = `log scan ${row.scan}; reference (${fmt(q?.[0], 2)}, ${fmt(q?.[1], 2)}) m, heading ${fmt(q?.[2], 2)} rad` +
      (e ? `; estimate (${fmt(e[0], 2)}, ${fmt(e[1], 2)}) m, heading ${fmt(e[2], 2)} rad, error ${fmt(row.error_m, 3)} m` : '; no estimate') +
      (p ? `; ESS ${fmt(p.ess, 0)} of ${p.n} particles, ${particles} drawn` : '') +
      (row.events.length ? `; this cycle: ${row.events.map((ev) => ev.kind + (ev.count > 1 ? ` ×${ev.count}` : '')).join(', ')}` : '');
  }
  return {canvas, legend, draw, title: `The map at this time: ${R.header.run ? `${R.header.run.mode}, ${R.header.run.particles} particles` : ''}`};
}

// The watched pose's component `name` (NAME.x, NAME.y, NAME.theta) as a summary of one number,
// for the variables' histograms.
export function poseComponent(row, name) {
  const m = /^(.*)\.(x|y|theta)$/.exec(name);
  const p = m && row.probs[m[1]];
  if (!p || p.kind !== 'pose') return null;
  const i = ['x', 'y', 'theta'].indexOf(m[2]);
  return {kind: 'double', n: p.n, mean: p.mean[i], sd: p.sd[i], ess: p.ess,
    samples: p.samples.map((s) => s[i]), weights: p.weights, truth: row.pose ? row.pose[i] : null};
}
