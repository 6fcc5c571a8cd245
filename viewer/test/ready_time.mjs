// How soon a `formsim view` page is interactive in Chromium (BENCHMARKS.md, "formsim view"): opens PAGE in a
// fresh browser context ROUNDS times (headless Debian chromium through Playwright, as the browser test) and
// prints, per round and as median / min / max, the time from the start of navigation until the page's
// script is ready (window.formsimView.readyAt: data decoded, view and plots drawn, input handled), the
// part of it the page's own script took, and when the HTML had been parsed (domInteractive).
//
//   node ready_time.mjs PAGE.html [ROUNDS=5]
import path from 'node:path';
import { chromium } from 'playwright-core';

const [page, rounds = '5'] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath: process.env.FORMSIM_CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--headless=new', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
    '--disable-sync', '--no-first-run', '--disable-quic'],
});
const ready = [];
try {
  for (let i = 0; i < Number(rounds); i++) {
    const context = await browser.newContext({ viewport: { width: 1600, height: 900 } });
    const p = await context.newPage();
    await p.goto('file://' + path.resolve(page));
    await p.waitForFunction(() => window.formsimView && window.formsimView.ready, null, { timeout: 120000, polling: 20 });
    const r = await p.evaluate(() => ({
      ready: window.formsimView.readyAt,
      script: window.formsimView.loadMs,
      parsed: performance.getEntriesByType('navigation')[0].domInteractive,
      times: window.formsimView.times,
    }));
    ready.push(r.ready);
    console.log('round ' + (i + 1) + ': ready ' + r.ready.toFixed(0) + ' ms (HTML parsed at ' + r.parsed.toFixed(0) +
      ' ms, the page script ' + r.script.toFixed(0) + ' ms: ' + JSON.stringify(r.times, (k, v) => (typeof v === 'number' ? Math.round(v) : v)) + ')');
    await context.close();
  }
} finally {
  await browser.close();
}
ready.sort((a, b) => a - b);
console.log('ready after navigation: median ' + ready[Math.floor(ready.length / 2)].toFixed(0) + ' ms, min ' + ready[0].toFixed(0) +
  ', max ' + ready[ready.length - 1].toFixed(0) + ' (' + ready.length + ' rounds)');
