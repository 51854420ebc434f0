// Reading a CES trace, format v1 (docs/trace-format.md), line by line.
//
// A trace is refused, with the file and line named, when its first line is not the header
// {"format":"ces-trace","version":1,...}, when it has another version, when a line is not JSON
// or lacks a key the viewer needs, when cycles are out of order, and when the closing line
// {"end":true,"cycles":N} is missing (a truncated trace) or disagrees with the count.
'use strict';

const fs = require('fs');
const readline = require('readline');

const FORMAT = 'ces-trace';
const VERSION = 1;

class TraceError extends Error {
  constructor(file, line, message) {
    super(line ? `${file}:${line}: ${message}` : `${file}: ${message}`);
    this.file = file;
    this.line = line;
  }
}

function checkHeader(file, h) {
  if (h === null || typeof h !== 'object' || Array.isArray(h) || h.format !== FORMAT) {
    throw new TraceError(file, 1,
      `not a CES trace: the first line must be the header {"format":"${FORMAT}","version":${VERSION},...}` +
      ' (a trace written before format v1 has none: run the program again to write one)');
  }
  if (h.version !== VERSION) {
    throw new TraceError(file, 1,
      `a CES trace of version ${JSON.stringify(h.version)}; this ces-view reads version ${VERSION} only`);
  }
  for (const key of ['program', 'robot', 'seed']) {
    if (!(key in h)) throw new TraceError(file, 1, `the header has no "${key}"`);
  }
  if (h.robot === 'log') checkMap(file, h.map);
}

// A log's trace carries its map (docs/trace-format.md, "A log's trace"): the grid's geometry and
// its cells run-length encoded, which must cover the grid exactly.
function checkMap(file, m) {
  const bad = (why) => new TraceError(file, 1, `the header's "map" ${why}`);
  if (!m || typeof m !== 'object') throw bad('is missing (a trace of robot "log" carries its map)');
  for (const key of ['resolution', 'origin', 'width', 'height', 'cells_rle'])
    if (!(key in m)) throw bad(`has no "${key}"`);
  if (!(m.resolution > 0) || !Number.isInteger(m.width) || !Number.isInteger(m.height) || !Array.isArray(m.cells_rle))
    throw bad('is malformed (resolution > 0, whole width and height, cells_rle a list)');
  let cells = 0;
  for (let i = 1; i < m.cells_rle.length; i += 2) cells += m.cells_rle[i];
  if (m.cells_rle.length % 2 || cells !== m.width * m.height)
    throw bad(`has ${cells} cells in cells_rle for a grid of ${m.width} x ${m.height}`);
}

const CYCLE_KEYS = ['t', 'cycle', 'pose', 'probs', 'events', 'losses'];

// Calls onHeader(header), then onCycle(row, lineNumber) for each cycle line; resolves with
// {header, cycles} once the closing line has been checked.
async function readTrace(file, onHeader, onCycle) {
  let stream;
  try {
    fs.accessSync(file, fs.constants.R_OK);
    stream = fs.createReadStream(file, {encoding: 'utf8'});
  } catch (e) {
    throw new TraceError(file, 0, `cannot read the trace (${e.code || e.message})`);
  }
  const rl = readline.createInterface({input: stream, crlfDelay: Infinity});
  let n = 0, header = null, cycles = 0, ended = false;
  for await (const text of rl) {
    ++n;
    if (ended) throw new TraceError(file, n, 'a line after the closing {"end":true,...} line');
    let row;
    try {
      row = JSON.parse(text);
    } catch (e) {
      if (n === 1) checkHeader(file, null);
      throw new TraceError(file, n, `not a JSON line (${e.message}); the trace is damaged or truncated`);
    }
    if (n === 1) {
      checkHeader(file, row);
      header = row;
      onHeader(header);
      continue;
    }
    if (row && row.end === true) {
      if (row.cycles !== cycles)
        throw new TraceError(file, n, `the closing line says ${row.cycles} cycles, the trace has ${cycles}`);
      ended = true;
      continue;
    }
    for (const key of CYCLE_KEYS)
      if (!row || !(key in row)) throw new TraceError(file, n, `a cycle line without "${key}"`);
    if (row.cycle !== cycles)
      throw new TraceError(file, n, `cycle ${row.cycle} where cycle ${cycles} was expected`);
    onCycle(row, n);
    ++cycles;
  }
  if (n === 0) throw new TraceError(file, 0, 'empty file: not a CES trace (no header line)');
  if (!ended)
    throw new TraceError(file, n,
      `truncated: the trace ends after ${cycles} cycles without its closing {"end":true,"cycles":N} line`);
  return {header, cycles};
}

module.exports = {readTrace, TraceError, FORMAT, VERSION};
