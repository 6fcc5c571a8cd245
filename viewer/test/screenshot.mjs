// A screenshot of a `formsim view` page, as docs/images/view_*.png are made: headless Debian chromium through
// Playwright at 1600 x 900. The page's address may say the moment and the selection (docs/viewer.md).
//
//   node screenshot.mjs PAGE.html OUT.png ['#t=12&edge=1']
import path from 'node:path';
import { chromium } from 'playwright-core';

const [page, out, hash = ''] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath: process.env.FORMSIM_CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--headless=new', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
    '--disable-sync', '--no-first-run', '--disable-quic'],
});
try {
  const context = await browser.newContext({ viewport: { width: 1600, height: 900 }, deviceScaleFactor: 1 });
  const p = await context.newPage();
  await p.goto('file://' + path.resolve(page) + hash);
  await p.waitForFunction(() => window.formsimView && window.formsimView.ready, null, { timeout: 120000 });
  await p.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  await p.screenshot({ path: out });
  console.log('wrote ' + out);
} finally {
  await browser.close();
}
