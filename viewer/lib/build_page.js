// What ces-view writes: the page's inline data (header, the whole run decimated, the events)
// and the per-cycle detail chunks (design: bin/ces-view.js).
'use strict';

const fs = require('fs');
const path = require('path');

const POSE = ['x', 'y', 'theta'];
// Values traced with ces::trace_values longer than this (a camera frame) stay out of the page.
const MAX_VALUES = 32;
// Events the core reports every few cycles: counted per cycle, not listed one by one (and a log
// run's recoveries, which augmented MCL draws in many cycles).
const CORE_EVENTS = ['resample', 'multiply_fallback'];
const LOG_EVENTS = [...CORE_EVENTS, 'recovery'];

class Builder {
  constructor(dir, opt) {
    this.dir = dir;
    this.opt = opt;
    this.rows = [];          // the open chunk's cycles
    this.chunks = 0;
    this.t = [];             // every cycle's time
    this.pose = [[], [], []];
    this.vars = new Map();   // watched name -> {kind, mean: [], sd: []}
    this.estimates = new Map(); // channel -> {est: [], truth: []}
    this.losses = new Map(); // net -> [] (null where not trained)
    this.core = new Map();
    this.estimate = [[], []]; // a log run's published estimate (x, y) and its error
    this.error = [];
    this.events = [];        // [cycle, kind, t, details]
    this.collisions = [];
  }

  header(h) {
    this.head = h;
    this.counted = h.robot === 'log' ? LOG_EVENTS : CORE_EVENTS;
    for (const k of this.counted) this.core.set(k, []);
  }

  cycle(r) {
    const c = r.cycle;
    this.t.push(r.t);
    for (let k = 0; k < 3; ++k) this.pose[k].push(r.pose ? r.pose[k] : null);
    for (const [name, p] of Object.entries(r.probs)) {
      // A pose's components are three series of their own (NAME.x, NAME.y, NAME.theta).
      const parts = p.kind === 'pose' ? POSE.map((k, i) => [`${name}.${k}`, p.mean[i], p.sd[i]])
        : [[name, p.kind === 'vector' ? null : p.mean, p.kind === 'vector' ? null : p.sd]];
      for (const [n, m, sd] of parts) {
        let v = this.vars.get(n);
        if (!v) {
          v = {kind: p.kind === 'pose' ? 'double' : p.kind, mean: new Array(c).fill(null), sd: new Array(c).fill(null)};
          this.vars.set(n, v);
        }
        v.mean.push(m);
        v.sd.push(sd);
      }
    }
    if (this.head.robot === 'log') {
      for (let k = 0; k < 2; ++k) this.estimate[k].push(r.estimate ? r.estimate[k] : null);
      this.error.push(typeof r.error_m === 'number' ? r.error_m : null);
    }
    for (const v of this.vars.values()) if (v.mean.length === c) { v.mean.push(null); v.sd.push(null); }
    for (const [name, e] of Object.entries(r.estimates || {})) {
      let s = this.estimates.get(name);
      if (!s) this.estimates.set(name, s = {est: new Array(c).fill(null), truth: new Array(c).fill(null)});
      s.est.push(e[0]);
      s.truth.push(e[1]);
    }
    for (const s of this.estimates.values()) if (s.est.length === c) { s.est.push(null); s.truth.push(null); }
    for (const [net, loss] of Object.entries(r.losses)) {
      let s = this.losses.get(net);
      if (!s) this.losses.set(net, s = new Array(c).fill(null));
      s.push(loss);
    }
    for (const s of this.losses.values()) if (s.length === c) s.push(null);
    const counts = new Map(this.counted.map((k) => [k, 0]));
    for (const e of r.events) {
      if (counts.has(e.kind)) { counts.set(e.kind, counts.get(e.kind) + (e.count || 1)); continue; }
      const {kind, t, ...details} = e;
      this.events.push([c, kind, t, details]);
    }
    for (const [k, n] of counts) this.core.get(k).push(n);
    const values = {};
    for (const [k, v] of Object.entries(r.values || {})) if (v.length <= MAX_VALUES) values[k] = v;
    // The page draws the samples, it does not compute with them: 5 significant digits.
    const probs = {};
    for (const [name, p] of Object.entries(r.probs)) {
      probs[name] = {...p, samples: round(p.samples, 5), weights: round(p.weights, 4)};
    }
    this.rows.push({
      t: r.t, cycle: c, pose: r.pose, odom_pose: r.odom_pose, people: r.people, sonar: r.sonar,
      gesture: r.gesture, at_home: r.at_home, collisions: r.collisions, deliveries: r.deliveries,
      cmd: r.cmd, estimates: r.estimates, probs, events: r.events, losses: r.losses, values,
      scan: r.scan, estimate: r.estimate, error_m: r.error_m,
    });
    if (this.rows.length === this.opt.chunk) this.flush();
  }

  flush() {
    if (!this.rows.length) return;
    const name = `c${String(this.chunks).padStart(5, '0')}.js`;
    fs.writeFileSync(path.join(this.dir, 'chunks', name),
                     `cesChunk(${this.chunks},${JSON.stringify(this.rows)});\n`);
    ++this.chunks;
    this.rows = [];
  }

  chunkCount() {
    return this.chunks;
  }

  // The whole run in at most `points` buckets of consecutive cycles.
  decimate() {
    const n = this.t.length;
    const per = Math.max(1, Math.ceil(n / this.opt.points));
    const buckets = [];
    for (let a = 0; a < n; a += per) buckets.push([a, Math.min(n, a + per)]);
    const mean = (s) => buckets.map(([a, b]) => {
      let sum = 0, k = 0;
      for (let i = a; i < b; ++i) if (s[i] !== null && s[i] !== undefined) { sum += s[i]; ++k; }
      return k ? sum / k : null;
    });
    const env = (m, sd, sign) => buckets.map(([a, b]) => {
      let best = null;
      for (let i = a; i < b; ++i) {
        if (m[i] === null) continue;
        const v = m[i] + sign * sd[i];
        if (best === null || (sign > 0 ? v > best : v < best)) best = v;
      }
      return best;
    });
    const out = {per, t: buckets.map(([a]) => this.t[a]), first: buckets.map(([a]) => a)};
    out.pose = this.pose.map(mean);
    out.vars = {};
    for (const [name, v] of this.vars)
      out.vars[name] = {kind: v.kind, mean: mean(v.mean), lo: env(v.mean, v.sd, -1), hi: env(v.mean, v.sd, 1)};
    out.estimates = {};
    for (const [name, s] of this.estimates) out.estimates[name] = {est: mean(s.est), truth: mean(s.truth)};
    out.losses = {};
    for (const [net, s] of this.losses) out.losses[net] = mean(s);
    out.core = {};
    for (const [k, s] of this.core) out.core[k] = mean(s);
    if (this.head.robot === 'log') {
      out.estimate = this.estimate.map(mean);
      out.error = mean(this.error);
      out.errorMax = buckets.map(([a, b]) => {
        let best = null;
        for (let i = a; i < b; ++i) if (this.error[i] !== null && (best === null || this.error[i] > best)) best = this.error[i];
        return best;
      });
    }
    return out;
  }

  finish(traceFile, appJs, appCss) {
    this.flush();
    const data = {
      file: path.basename(traceFile),
      header: this.head,
      cycles: this.t.length,
      chunk: this.opt.chunk,
      chunks: this.chunks,
      position: this.opt.position,
      t: this.t,
      run: this.decimate(),
      events: this.events,
    };
    // JSON inside <script>: "</" must not end the element.
    const json = JSON.stringify(data).replace(/<\//g, '<\\/');
    const title = `${this.head.program} seed ${this.head.seed}: ces-view`;
    const html = `<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>${escapeHtml(title)}</title>
<style>${appCss}</style>
</head><body>
<div id="app"></div>
<script>window.CES_RUN = ${json};</script>
<script>${appJs.replace(/<\/script/gi, '<\\/script')}</script>
</body></html>
`;
    fs.writeFileSync(path.join(this.dir, 'index.html'), html);
  }
}

function round(v, digits) {
  if (Array.isArray(v)) return v.map((x) => round(x, digits));
  return typeof v === 'number' && Number.isFinite(v) ? Number(v.toPrecision(digits)) : v;
}

function escapeHtml(s) {
  return String(s).replace(/[&<>"]/g, (c) => ({'&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;'})[c]);
}

module.exports = {Builder};
