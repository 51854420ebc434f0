// The viewer's page in a real browser (docs/debugging.md): Debian's chromium, headless, driven
// by puppeteer-core (no browser download), started here and closed in `finally` (killed if it
// will not close), talking over a pipe (no port). The page, opened from disk (file://), must
// load with no console error and no failed request; a click on the time slider must change the
// particle plot (the corridor's, or the map's for a log's trace: ces-mcl); a click on an event (a
// collision when the run has one; a log's carry or restart) must move the slider to that event's
// cycle. A screenshot is kept as the test's artefact.
//   node browser.js PAGE_DIR SCREENSHOT.png [--measure]
// --measure: only load the page (a long trace) and print the time until it was usable.
'use strict';
const path = require('path');
const puppeteer = require('puppeteer-core');

const [dir, shot, flag] = process.argv.slice(2);
const measure = flag === '--measure';
const chromium = process.env.CES_CHROMIUM || '/usr/bin/chromium';

function fail(msg) {
  throw new Error(msg);
}

async function main() {
  const browser = await puppeteer.launch({
    executablePath: chromium,
    headless: true,
    pipe: true,
    args: ['--no-sandbox', '--disable-gpu', '--no-first-run', '--no-default-browser-check'],
  });
  const killer = setTimeout(() => { // a hung browser must not outlive the test's budget
    console.error('browser test: no result within 50 s');
    browser.process()?.kill('SIGKILL');
    process.exit(1);
  }, 50000);
  try {
    const page = await browser.newPage();
    await page.setViewport({width: 1400, height: 1000});
    const problems = [];
    page.on('console', (m) => { if (m.type() === 'error') problems.push(`console error: ${m.text()}`); });
    page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
    page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()} (${r.failure()?.errorText})`));
    page.on('request', (r) => { if (!r.url().startsWith('file://') && !r.url().startsWith('data:')) problems.push(`network request: ${r.url()}`); });
    const url = 'file://' + path.resolve(dir, 'index.html');
    const t0 = Date.now();
    await page.goto(url, {waitUntil: 'load'});
    await page.waitForFunction('window.cesView && window.cesView.ready', {timeout: 30000});
    const wall = Date.now() - t0;
    const readyMs = await page.evaluate('window.cesView.readyMs');
    const cycles = await page.evaluate('window.CES_RUN.cycles');
    console.log(`page usable ${readyMs.toFixed(0)} ms after navigation start (${wall} ms from goto to ready), ${cycles} cycles`);
    if (measure) {
      // Moving to the far end loads another chunk: how long a jump takes.
      const jump = await page.evaluate(async () => {
        const t = performance.now();
        await window.cesView.setCycle(window.CES_RUN.cycles - 1);
        return performance.now() - t;
      });
      console.log(`a jump to the last cycle drew in ${jump.toFixed(0)} ms`);
      if (shot) await page.screenshot({path: shot, fullPage: true});
      if (problems.length) fail(problems.join('\n'));
      return;
    }
    const plot = (await page.$('#map')) ? '#map' : '#corridor';
    const canvas = () => page.$eval(plot, (c) => ({url: c.toDataURL(), particles: Number(c.dataset.particles),
                                                   first: c.dataset.firstParticle}));
    const before = await canvas();
    if (!(before.particles > 0)) fail(`no position particles drawn at cycle 0 (${before.particles})`);

    // A click on the slider, 60% along: the user's way of moving in time.
    const box = await (await page.$('#slider')).boundingBox();
    await page.mouse.click(box.x + box.width * 0.6, box.y + box.height / 2);
    const moved = await page.$eval('#slider', (s) => Number(s.value));
    if (!(moved > 0)) fail(`the slider did not move (value ${moved})`);
    await page.waitForFunction((c) => window.cesView.drawn === c, {timeout: 10000}, moved);
    const after = await canvas();
    if (after.url === before.url) fail(`the particle plot (${plot}) did not change from cycle 0 to ${moved}`);
    if (plot === '#map' && after.first === before.first) fail(`the map's particles did not move from cycle 0 to ${moved}`);
    if (!(after.particles > 0)) fail(`no position particles drawn at cycle ${moved}`);
    console.log(`slider moved to cycle ${moved}: the particle plot changed (${before.particles} -> ${after.particles} particles)`);

    // An event link: a collision if the run has one.
    const kinds = await page.$$eval('a.event-link', (as) => [...new Set(as.map((a) => a.dataset.kind))]);
    const kind = kinds.includes('collision') ? 'collision' : ['kidnap', 'delivery', 'request', 'gesture', 'restart'].find((k) => kinds.includes(k)) || kinds[0];
    if (!kind) fail('the page lists no event');
    if (kind !== 'collision' && plot === '#corridor') console.log(`note: the run has no collision; clicking a ${kind} event instead`);
    const link = await page.$(`a.event-link[data-kind="${kind}"]`);
    const target = Number(await link.evaluate((a) => a.dataset.cycle));
    if (target === moved) fail('the event is at the slider\'s cycle already: the test would prove nothing');
    await link.click();
    await page.waitForFunction((c) => window.cesView.drawn === c, {timeout: 10000}, target);
    const state = await page.evaluate(() => ({slider: Number(document.getElementById('slider').value),
                                               clock: document.getElementById('clock').textContent,
                                               current: [...document.querySelectorAll('#events li.current')].length}));
    if (state.slider !== target) fail(`clicking the ${kind} event at cycle ${target} left the slider at ${state.slider}`);
    if (!state.clock.includes(`cycle ${target} `)) fail(`the clock reads '${state.clock}', not cycle ${target}`);
    if (state.current < 1) fail('the event at the current cycle is not highlighted');
    console.log(`clicked the ${kind} event at cycle ${target}: the slider is there (${state.clock})`);
    await page.screenshot({path: shot, fullPage: true});
    console.log(`screenshot: ${shot}`);
    if (problems.length) fail(problems.join('\n'));
  } finally {
    clearTimeout(killer);
    const proc = browser.process();
    await Promise.race([browser.close(), new Promise((ok) => setTimeout(ok, 5000))]).catch(() => {});
    if (proc && proc.exitCode === null) proc.kill('SIGKILL');
  }
}

main().then(() => { console.log('browser test: passed'); }, (e) => {
  console.error(`browser test: FAILED: ${e.message}`);
  process.exitCode = 1;
});
