#!/usr/bin/env node
// ces-view TRACE -o DIR: a CES trace (format v1, docs/trace-format.md) as a static web page,
// DIR/index.html, opened from disk (docs/debugging.md, "Looking at a run: ces-view").
//
// Design: the page holds the whole run decimated to at most --points points per series (each
// point a bucket of consecutive cycles: the mean of the means, the envelope of mean +- sd), the
// events and the header inline; the per-cycle detail (pose, particles, distributions) goes into
// script chunks of --chunk cycles (DIR/chunks/cNNNNN.js) that the page loads when the slider
// reaches them, so a 2-hour trace (14,400 cycles) opens as fast as a short one. Script chunks,
// not fetch(): a page opened from file:// may load scripts but not read files. The output is
// written into a temporary directory beside DIR and renamed into place at the end, so DIR is
// either the previous output or the complete new one.
'use strict';

const fs = require('fs');
const path = require('path');
const {readTrace, TraceError} = require('../lib/trace.js');
const {Builder} = require('../lib/build_page.js');

const usage = `usage: ces-view TRACE -o DIR [--chunk N] [--points N] [--position X,Y]
  TRACE            a CES trace, format v1 (a program's --trace FILE)
  -o, --out DIR    the page's directory: DIR/index.html (replaced atomically)
  --chunk N        cycles per lazily loaded detail chunk (default 100)
  --points N       points per whole-run series after decimation (default 1500)
  --position X,Y   the watched variables drawn as the position particles (default x,y)`;

function parseArgs(argv) {
  const o = {chunk: 100, points: 1500, position: ['x', 'y']};
  const rest = [];
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    const value = () => {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
      return argv[++i];
    };
    if (a === '-h' || a === '--help') { o.help = true; }
    else if (a === '-o' || a === '--out') o.out = value();
    else if (a === '--chunk') o.chunk = positiveInt(a, value());
    else if (a === '--points') o.points = positiveInt(a, value());
    else if (a === '--position') {
      o.position = value().split(',');
      if (o.position.length !== 2 || o.position.some((s) => !s)) throw new Error('--position takes X,Y');
    } else if (a.startsWith('-') && a !== '-') throw new Error(`unknown option ${a}`);
    else rest.push(a);
  }
  if (o.help) return o;
  if (rest.length !== 1) throw new Error('one TRACE file is needed');
  if (!o.out) throw new Error('-o DIR is needed');
  o.trace = rest[0];
  return o;
}

function positiveInt(flag, s) {
  const v = Number(s);
  if (!Number.isInteger(v) || v < 1) throw new Error(`${flag} takes a positive whole number, not '${s}'`);
  return v;
}

function assetsDir() {
  const dir = process.env.CES_VIEW_ASSETS || path.join(__dirname, '..', 'dist');
  for (const f of ['app.js', 'app.css'])
    if (!fs.existsSync(path.join(dir, f)))
      throw new Error(`the page's bundle ${path.join(dir, f)} is missing (build the viewer: ninja ces_view)`);
  return dir;
}

// DIR may be replaced only when it is absent, empty, or an earlier ces-view output.
function checkReplaceable(dir) {
  if (!fs.existsSync(dir)) return false;
  if (!fs.statSync(dir).isDirectory()) throw new Error(`${dir} exists and is not a directory`);
  const entries = fs.readdirSync(dir);
  if (entries.length && !entries.includes('.ces-view'))
    throw new Error(`${dir} is not empty and not a ces-view page: not replaced`);
  return true;
}

async function main() {
  let o;
  try {
    o = parseArgs(process.argv.slice(2));
  } catch (e) {
    process.stderr.write(`ces-view: error: ${e.message}\n${usage}\n`);
    return 2;
  }
  if (o.help) {
    process.stdout.write(usage + '\n');
    return 0;
  }
  const out = path.resolve(o.out);
  const parent = path.dirname(out);
  let tmp = null;
  try {
    const assets = assetsDir();
    const exists = checkReplaceable(out);
    fs.mkdirSync(parent, {recursive: true});
    tmp = fs.mkdtempSync(path.join(parent, `.${path.basename(out)}.tmp-`));
    fs.mkdirSync(path.join(tmp, 'chunks'));
    const b = new Builder(tmp, o);
    const started = process.hrtime.bigint();
    const {cycles} = await readTrace(o.trace, (h) => b.header(h), (row) => b.cycle(row));
    b.finish(o.trace, fs.readFileSync(path.join(assets, 'app.js'), 'utf8'),
             fs.readFileSync(path.join(assets, 'app.css'), 'utf8'));
    fs.writeFileSync(path.join(tmp, '.ces-view'), 'written by ces-view\n');
    if (exists) {
      const old = fs.mkdtempSync(path.join(parent, `.${path.basename(out)}.old-`));
      fs.renameSync(out, path.join(old, 'page'));
      fs.renameSync(tmp, out);
      fs.rmSync(old, {recursive: true, force: true});
    } else {
      fs.renameSync(tmp, out);
    }
    tmp = null;
    const ms = Number(process.hrtime.bigint() - started) / 1e6;
    process.stdout.write(`ces-view: ${cycles} cycles, ${b.chunkCount()} chunks -> ${path.join(out, 'index.html')} (${ms.toFixed(0)} ms)\n`);
    return 0;
  } catch (e) {
    process.stderr.write(`ces-view: error: ${e instanceof TraceError ? e.message : e.message || e}\n`);
    return 1;
  } finally {
    if (tmp) fs.rmSync(tmp, {recursive: true, force: true});
  }
}

main().then((status) => { process.exitCode = status; });
