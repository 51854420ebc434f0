// ces-view's command line on bad input (docs/debugging.md): a truncated trace, a foreign file,
// another version, a damaged line, a log's trace without its map or with a map that does not
// cover its grid, a directory that is not a ces-view page — each refused with
// the file and line named, exit status 1, the previous page left as it was and no temporary
// directory left behind. A good trace gives the page.
//   node cli.js CES_VIEW WORK_DIR
'use strict';
const assert = require('assert');
const fs = require('fs');
const path = require('path');
const {spawnSync} = require('child_process');

const [view, work] = process.argv.slice(2);
fs.rmSync(work, {recursive: true, force: true});
fs.mkdirSync(work, {recursive: true});

const header = {format: 'ces-trace', version: 1, program: 'cli_test', robot: 'sim', seed: 5,
  world: {name: 'box', walls: [[[0, 0], [0, 400], [200, 400], [200, 0], [0, 0]]], home: [100, 50, 1.57],
    a: [100, 200], b: [100, 350], home_radius: 50, accept_radius: 100, robot_radius: 26, person_radius: 22}};
const cycle = (c) => ({t: c * 0.5, scan: c, cycle: c, pose: [100, 50 + c, 1.57], odom_pose: [100, 50 + c, 1.57],
  sonar: new Array(24).fill(100), people: [], gesture: -1, at_home: true, collisions: c > 1 ? 1 : 0, deliveries: 0,
  targets: {}, estimates: {x: [101, 100]}, values: {},
  probs: {x: {kind: 'double', n: 3, mean: 100 + c, sd: 1, ess: 3, samples: [99 + c, 100 + c, 101 + c], weights: [0.25, 0.5, 0.25]}},
  events: c === 2 ? [{kind: 'collision', t: 1.0, count: 1}] : [], losses: c === 1 ? {netX: 0.5} : {}});
const write = (name, lines) => {
  const p = path.join(work, name);
  fs.writeFileSync(p, lines.map((l) => (typeof l === 'string' ? l : JSON.stringify(l)) + '\n').join(''));
  return p;
};
const run = (...args) => spawnSync(view, args, {encoding: 'utf8'});
const leftovers = () => fs.readdirSync(work).filter((f) => f.includes('.tmp-') || f.includes('.old-'));
const out = path.join(work, 'page');

const good = write('good.trace', [header, cycle(0), cycle(1), cycle(2), {end: true, cycles: 3}]);
let r = run(good, '-o', out);
assert.strictEqual(r.status, 0, r.stderr);
assert.match(r.stdout, /3 cycles, 1 chunks/);
const page = fs.readFileSync(path.join(out, 'index.html'), 'utf8');
assert.match(page, /window\.CES_RUN = /);
assert.ok(fs.existsSync(path.join(out, 'chunks', 'c00000.js')));
assert.doesNotMatch(page, /https?:\/\/(?!www\.w3\.org)/, 'the page names no network address it could fetch');
const run0 = JSON.parse(/window\.CES_RUN = (.*);<\/script>/.exec(page)[1]);
assert.deepStrictEqual(run0.events, [[2, 'collision', 1.0, {count: 1}]]);
assert.deepStrictEqual(run0.run.losses.netX, [null, 0.5, null]);
// Again over the earlier page: replaced.
r = run(good, '-o', out, '--chunk', '2');
assert.strictEqual(r.status, 0, r.stderr);
assert.ok(fs.existsSync(path.join(out, 'chunks', 'c00001.js')));
const before = fs.readFileSync(path.join(out, 'index.html'), 'utf8');

const cases = [
  ['truncated.trace', [header, cycle(0), cycle(1)], /truncated\.trace:3: truncated: the trace ends after 2 cycles/],
  ['cut.trace', [header, cycle(0), '{"t":0.5,"scan":1,"pose":[1'], /cut\.trace:3: not a JSON line/],
  ['foreign.trace', ['{"t":0.00,"scan":0,"pose":[1,2,3]}'], /foreign\.trace:1: not a CES trace/],
  ['notjson.trace', ['hello'], /notjson\.trace:1: not a CES trace/],
  ['v2.trace', [{...header, version: 2}, {end: true, cycles: 0}], /v2\.trace:1: a CES trace of version 2; this ces-view reads version 1 only/],
  ['count.trace', [header, cycle(0), {end: true, cycles: 4}], /count\.trace:3: the closing line says 4 cycles, the trace has 1/],
  ['order.trace', [header, cycle(0), cycle(2), {end: true, cycles: 2}], /order\.trace:3: cycle 2 where cycle 1 was expected/],
  ['empty.trace', [], /empty\.trace: empty file/],
];
for (const [name, lines, message] of cases) {
  const p = write(name, lines);
  r = run(p, '-o', out);
  assert.strictEqual(r.status, 1, `${name}: status ${r.status}`);
  assert.match(r.stderr, message, `${name}: ${r.stderr}`);
  assert.strictEqual(fs.readFileSync(path.join(out, 'index.html'), 'utf8'), before, `${name}: the earlier page changed`);
  assert.deepStrictEqual(leftovers(), [], `${name}: temporaries left`);
  console.log(`refused ${name}: ${r.stderr.trim()}`);
}
// A log's trace (ces-mcl): its map must cover the grid; the page gets the error over the run.
const logHeader = {format: 'ces-trace', version: 1, program: 'ces-mcl', robot: 'log', seed: 5,
  units: {length: 'm', angle: 'rad', time: 's'}, run: {log: 'x.log', mode: 'tracking', steps: 2, particles: 3},
  map: {resolution: 0.5, origin: [0, 0, 0], width: 4, height: 2, cells_rle: [0, 6, 100, 2]}};
const logCycle = (c) => ({t: c, scan: c, cycle: c, pose: [1, 1 + c, 0], odom_pose: [1, 1 + c, 0],
  estimate: [1.5, 1 + c, 0], error_m: 0.5,
  probs: {pose: {kind: 'pose', n: 3, dim: 3, mean: [1.5, 1 + c, 0], sd: [0.1, 0.1, 0.01], ess: 3,
    samples: [[1.4, 1 + c, 0], [1.5, 1 + c, 0], [1.6, 1 + c, 0]], weights: [0.25, 0.5, 0.25]}},
  events: c === 0 ? [{kind: 'restart', t: 0, what: 'pose', pose: [1, 1, 0]}, {kind: 'recovery', t: 0, share: 0.1}] : [],
  losses: {}});
const logGood = write('log.trace', [logHeader, logCycle(0), logCycle(1), {end: true, cycles: 2}]);
r = run(logGood, '-o', path.join(work, 'log-page'));
assert.strictEqual(r.status, 0, r.stderr);
const logRun = JSON.parse(/window\.CES_RUN = (.*);<\/script>/.exec(fs.readFileSync(path.join(work, 'log-page', 'index.html'), 'utf8'))[1]);
assert.deepStrictEqual(logRun.run.error, [0.5, 0.5]);
assert.deepStrictEqual(logRun.run.vars['pose.y'].mean, [1, 2]);
assert.deepStrictEqual(logRun.run.core.recovery, [1, 0]);
assert.deepStrictEqual(logRun.events, [[0, 'restart', 0, {what: 'pose', pose: [1, 1, 0]}]]);
for (const [name, map, message] of [
  ['nomap.trace', undefined, /nomap\.trace:1: the header's "map" is missing/],
  ['badmap.trace', {...logHeader.map, cells_rle: [0, 6, 100, 1]}, /badmap\.trace:1: the header's "map" has 7 cells in cells_rle for a grid of 4 x 2/],
]) {
  const p = write(name, [{...logHeader, map}, logCycle(0), {end: true, cycles: 1}]);
  r = run(p, '-o', out);
  assert.strictEqual(r.status, 1, `${name}: status ${r.status}`);
  assert.match(r.stderr, message, `${name}: ${r.stderr}`);
  assert.deepStrictEqual(leftovers(), [], `${name}: temporaries left`);
  console.log(`refused ${name}: ${r.stderr.trim()}`);
}
r = run(path.join(work, 'missing.trace'), '-o', out);
assert.strictEqual(r.status, 1);
assert.match(r.stderr, /missing\.trace: cannot read the trace \(ENOENT\)/);
// A directory that is not a ces-view page is not replaced.
const other = path.join(work, 'other');
fs.mkdirSync(other);
fs.writeFileSync(path.join(other, 'notes.txt'), 'mine');
r = run(good, '-o', other);
assert.strictEqual(r.status, 1);
assert.match(r.stderr, /is not empty and not a ces-view page/);
assert.strictEqual(fs.readFileSync(path.join(other, 'notes.txt'), 'utf8'), 'mine');
r = run(good);
assert.strictEqual(r.status, 2);
assert.match(r.stderr, /-o DIR is needed/);
console.log('ces-view command line: 3 passed, 0 failed'.replace('3', String(cases.length + 8)));
