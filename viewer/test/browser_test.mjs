// The `formsim view` page in a real browser: Debian's headless Chromium driven by Playwright (playwright-core,
// no browser download). For each run directory given, opens RUN/view.html from the file system and checks,
// against the run's own trace.csv and formation.csv and against screenshots: that it loads without a console
// error or a network request, how many robots it draws, that scrubbing shows the recorded positions and edge
// errors at the scrubbed time, that a click on a plot moves the time and the view, selection, pan and zoom,
// play and the keys. Prints "N passed, N failed"; exit 1 on any failure.
//
//   node browser_test.mjs [--screenshots DIR] RUN_DIR[:READY_LIMIT_MS] ...
//
// The tests/integration/view_browser_test.sh wrapper makes the runs (ctest -R view_browser).
import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';
import { chromium } from 'playwright-core';

// Tolerances, with units and margins. The page stores positions, yaws and errors as float32.
const POSITION_TOL_M = 1e-5;      // float32 rounding of |x| < 32 m is <= 2^-24 * 32 m = 1.9e-6 m: 5x margin
const YAW_TOL_RAD = 1e-6;         // yaw is wrapped to [-pi, pi]: float32 rounding <= 2.4e-7 rad: 4x margin
const ERROR_TOL_M = 1e-6;         // |error| < 1 m in these runs: float32 rounding <= 6e-8 m: 16x margin
const HUD_MM_TOL = 0.0051;        // the readout shows errors below 0.1 m in mm with 2 decimals: half a unit + 1 %
const COLOUR_TOL = 12;            // an RGB distance within which a pixel is the robot's own fill (anti-aliasing
                                  // changes only edge pixels; the fill is drawn in the exact colour)
const WINDOW_PX = 11;             // the square of a screenshot around a robot's position that is checked
const MIN_ROBOT_PIXELS = 4;       // of its 121 pixels in the robot's colour (a 3 px dot has ~28; the heading
                                  // arrow and the ellipse's outline cover some of a larger robot's)
const OVERDRAW_PX = 12;           // a robot with a later-drawn one closer than this on screen is not sampled
const ZOOM_TOL = 0.01;            // relative: the wheel zoom factor is exp(0.0015 * 500) exactly
const PLAY_MIN_ADVANCE_S = 0.2;   // 1x playback for 700 ms must advance at least this (a loaded 2-core machine)
const DEFAULT_READY_LIMIT_MS = 4000;  // 2x the 2 s (BENCHMARKS.md measures it on a quiet machine)
const CHROMIUM = process.env.FORMSIM_CHROMIUM || '/usr/bin/chromium';

let passed = 0;
let failed = 0;
function check(name, ok, detail) {
  if (ok) passed++;
  else {
    failed++;
    console.log('FAIL: ' + name + (detail !== undefined ? ' (' + detail + ')' : ''));
  }
  return ok;
}

// ---- the run directory, read independently of the page ----
function readCsv(file) {
  const lines = fs.readFileSync(file, 'utf8').split('\n').filter((l) => l.length);
  const header = lines[0].split(',');
  const col = Object.fromEntries(header.map((h, i) => [h, i]));
  return { col, rows: lines.slice(1).map((l) => l.split(',')) };
}
function findData(dir, name) {
  const p = path.join(dir, name);
  return fs.existsSync(p) ? p : fs.existsSync(p + '.partial') ? p + '.partial' : null;
}
function readRun(dir) {
  const scene = JSON.parse(fs.readFileSync(findData(dir, 'scene.json'), 'utf8'));
  const trace = readCsv(findData(dir, 'trace.csv'));
  const byTick = new Map();  // tick -> {t, x[], y[], yaw[]}
  const c = trace.col;
  for (const r of trace.rows) {
    const tick = Number(r[c.tick]);
    let s = byTick.get(tick);
    if (!s) {
      s = { t: Number(r[c.t]), x: [], y: [], yaw: [], err: [] };
      byTick.set(tick, s);
    }
    const i = Number(r[c.robot]);
    s.x[i] = Number(r[c.x]);
    s.y[i] = Number(r[c.y]);
    s.yaw[i] = Number(r[c.yaw]);
  }
  const formation = findData(dir, 'formation.csv');
  if (formation) {
    const f = readCsv(formation);
    for (const r of f.rows) {
      const s = byTick.get(Number(r[f.col.tick]));
      if (s) s.err[Number(r[f.col.edge])] = r[f.col.error] === '' ? NaN : Number(r[f.col.error]);
    }
  }
  const ticks = [...byTick.keys()].sort((a, b) => a - b);
  return { dir, scene, byTick, ticks, name: path.basename(dir) };
}

// ---- a PNG decoder for Chromium's screenshots (8-bit RGB/RGBA, not interlaced) ----
function decodePng(buf) {
  let p = 8;
  let width = 0; let height = 0; let channels = 4;
  const idat = [];
  while (p < buf.length) {
    const len = buf.readUInt32BE(p);
    const type = buf.toString('ascii', p + 4, p + 8);
    const body = buf.subarray(p + 8, p + 8 + len);
    if (type === 'IHDR') {
      width = body.readUInt32BE(0);
      height = body.readUInt32BE(4);
      if (body[8] !== 8 || body[12] !== 0) throw new Error('unsupported PNG (bit depth or interlace)');
      channels = { 2: 3, 6: 4 }[body[9]];
      if (!channels) throw new Error('unsupported PNG colour type ' + body[9]);
    } else if (type === 'IDAT') idat.push(body);
    p += 12 + len;
  }
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const out = Buffer.alloc(width * height * 4);
  const prev = Buffer.alloc(stride);
  const line = Buffer.alloc(stride);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    const src = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let i = 0; i < stride; i++) {
      const a = i >= channels ? line[i - channels] : 0;
      const b = prev[i];
      const c = i >= channels ? prev[i - channels] : 0;
      let v = src[i];
      if (filter === 1) v += a;
      else if (filter === 2) v += b;
      else if (filter === 3) v += (a + b) >> 1;
      else if (filter === 4) {
        const pa = Math.abs(b - c); const pb = Math.abs(a - c); const pc = Math.abs(a + b - 2 * c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      line[i] = v & 0xff;
    }
    for (let x = 0; x < width; x++) {
      for (let k = 0; k < 4; k++) out[(y * width + x) * 4 + k] = k < channels ? line[x * channels + k] : 255;
    }
    line.copy(prev);
  }
  return { width, height, data: out };
}

// Pixels of colour `rgb` (0..1) in the WINDOW_PX square of the screenshot around client point (x, y).
async function colourPixels(page, x, y, rgb) {
  const want = rgb.map((v) => Math.round(255 * v));
  const h = (WINDOW_PX - 1) / 2;
  const clip = { x: Math.round(x) - h, y: Math.round(y) - h, width: WINDOW_PX, height: WINDOW_PX };
  const img = decodePng(await page.screenshot({ clip }));
  let n = 0;
  for (let q = 0; q < img.width * img.height; q++) {
    const d = Math.hypot(img.data[4 * q] - want[0], img.data[4 * q + 1] - want[1], img.data[4 * q + 2] - want[2]);
    if (d <= COLOUR_TOL) n++;
  }
  return n;
}

const wrap = (a) => Math.atan2(Math.sin(a), Math.cos(a));
// After two animation frames the page has drawn what the last input changed.
const drawn = (page) => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));

// The page's positions and edge errors at its current frame against the run's files.
async function checkFrame(page, run, label) {
  await drawn(page);
  const s = await page.evaluate(() => window.formsimView.state());
  const rec = run.byTick.get(s.tick);
  if (!check(label + ': the page shows a recorded tick', rec !== undefined, 'tick ' + s.tick)) return s;
  check(label + ': time of the tick', s.t === rec.t, s.t + ' vs ' + rec.t);
  let worstPos = 0; let worstYaw = 0;
  for (let i = 0; i < rec.x.length; i++) {
    worstPos = Math.max(worstPos, Math.abs(s.x[i] - rec.x[i]), Math.abs(s.y[i] - rec.y[i]));
    worstYaw = Math.max(worstYaw, Math.abs(wrap(s.yaw[i] - rec.yaw[i])));
  }
  check(label + ': positions equal trace.csv', worstPos <= POSITION_TOL_M, 'worst ' + worstPos + ' m');
  check(label + ': headings equal trace.csv', worstYaw <= YAW_TOL_RAD, 'worst ' + worstYaw + ' rad');
  if (rec.err.length) {
    let worst = 0;
    rec.err.forEach((e, j) => { worst = Math.max(worst, Math.abs(s.edgeErrors[j] - e)); });
    check(label + ': edge errors equal formation.csv', worst <= ERROR_TOL_M, 'worst ' + worst + ' m');
    // What the side bar shows: its number behind the text, and the text itself.
    const rows = await page.$$eval('#readout [data-edge]', (els) => els.map((e) => ({ j: Number(e.dataset.edge), v: Number(e.dataset.error), text: e.textContent })));
    check(label + ': the readout lists edges', rows.length > 0);
    for (const r of rows) {
      const want = rec.err[r.j];
      check(label + ': readout value of edge ' + r.j, Math.abs(r.v - want) <= ERROR_TOL_M, r.v + ' vs ' + want);
      const m = /([+-]?[0-9.]+) mm/.exec(r.text);
      if (Math.abs(want) < 0.1 && check(label + ': readout text of edge ' + r.j + ' in mm', m !== null, r.text)) {
        check(label + ': readout text of edge ' + r.j, Math.abs(Number(m[1]) - want * 1000) <= HUD_MM_TOL, r.text + ' vs ' + want);
      }
    }
  }
  return s;
}

// Robots whose pixels are checked: all of a small team, else every 50th.
const sampleRobots = (n) => Array.from({ length: n }, (_, i) => i).filter((i) => n <= 24 || i % 25 === 0);

const toClient = (page, pts) => page.evaluate((q) => q.map(([x, y]) => window.formsimView.worldToClient(x, y)), pts);

async function checkPixels(page, run, s, label) {
  const rec = run.byTick.get(s.tick);
  const N = run.scene.robots.length;
  const screen = await toClient(page, rec.x.map((x, i) => [x, rec.y[i]]));
  // A robot drawn over by a later one (robots are drawn in id order) cannot be seen whole: not sampled.
  const covered = (i) => screen.some((q, k) => k > i && Math.hypot(q.x - screen[i].x, q.y - screen[i].y) < OVERDRAW_PX);
  // Small teams too: two robots in contact hide the first.
  let bad = [];
  let seen = 0;
  let hidden = 0;
  for (const i of sampleRobots(N)) {
    if (covered(i)) { hidden++; continue; }
    seen++;
    const n = await colourPixels(page, screen[i].x, screen[i].y, run.scene.robots[i].color);
    if (n < MIN_ROBOT_PIXELS) bad.push(i + ':' + n);
  }
  check(label + ': robots sampled in the screenshot', seen >= 1 && (N <= 24 ? seen + hidden === N : seen >= 10),
        seen + ' seen, ' + hidden + ' hidden by a later one');
  check(label + ': each robot is drawn at its trace.csv position (screenshot)', bad.length === 0, 'robot:pixels ' + bad.join(' '));
  // The same check where no robot is must fail: the middle of the view's scene, if no robot is near it.
  const ext = await page.evaluate(() => { const c = window.formsimView.state().camera; return { cx: c.cx, cy: c.cy, scale: c.scale }; });
  const far = rec.x.every((x, i) => Math.hypot(x - ext.cx, rec.y[i] - ext.cy) * ext.scale > 40);
  if (far) {
    const p = await page.evaluate(([x, y]) => window.formsimView.worldToClient(x, y), [ext.cx, ext.cy]);
    bad = [];
    for (const i of sampleRobots(run.scene.robots.length)) {
      const n = await colourPixels(page, p.x, p.y, run.scene.robots[i].color);
      if (n >= MIN_ROBOT_PIXELS) bad.push(i + ':' + n);
    }
    check(label + ': no robot colour where no robot is (screenshot)', bad.length === 0, bad.join(' '));
  }
}

// The scene's reference paths are drawn where scene.json puts them (circles and polylines): the pixels on
// them change when the paths layer is hidden, pixels away from every path do not. Points near a robot, an
// edge or another path are not sampled (what is drawn over a path hides it).
const PATH_SAMPLES = 12;          // points per path
const PATH_MIN_SEEN = 0.75;       // of the sampled points on a path must change (the base path is dashed)
const PATH_CLEAR_PX = 8;          // distance from robots, edges (and for "off the paths" points, every path)
function pathPoints(p, n) {
  if (p.type === 'circle') {
    return Array.from({ length: n }, (_, k) => [p.center[0] + p.radius * Math.cos(2 * Math.PI * (k + 0.5) / n), p.center[1] + p.radius * Math.sin(2 * Math.PI * (k + 0.5) / n)]);
  }
  const pts = p.points;
  const seg = [];  // cumulative lengths
  let total = 0;
  for (let k = 1; k < pts.length + (p.closed ? 1 : 0); k++) {
    const a = pts[k - 1]; const b = pts[k % pts.length];
    total += Math.hypot(b[0] - a[0], b[1] - a[1]);
    seg.push([a, b, total]);
  }
  return Array.from({ length: n }, (_, k) => {
    const d = total * (k + 0.5) / n;
    const [a, b, end] = seg.find((q) => q[2] >= d);
    const len = Math.hypot(b[0] - a[0], b[1] - a[1]);
    const u = len > 0 ? 1 - (end - d) / len : 0;
    return [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])];
  });
}
function distToSegment(q, a, b) {
  const l2 = (b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2;
  const u = l2 > 0 ? Math.max(0, Math.min(1, ((q[0] - a[0]) * (b[0] - a[0]) + (q[1] - a[1]) * (b[1] - a[1])) / l2)) : 0;
  return Math.hypot(a[0] + u * (b[0] - a[0]) - q[0], a[1] + u * (b[1] - a[1]) - q[1]);
}
function distToPath(q, p) {
  if (p.type === 'circle') return Math.abs(Math.hypot(q[0] - p.center[0], q[1] - p.center[1]) - p.radius);
  let d = Infinity;
  for (let k = 1; k < p.points.length + (p.closed ? 1 : 0); k++) d = Math.min(d, distToSegment(q, p.points[k - 1], p.points[k % p.points.length]));
  return d;
}
async function checkPaths(page, run, s, label) {
  const paths = run.scene.paths || [];
  if (!paths.length) return;
  const rec = run.byTick.get(s.tick);
  const scale = s.camera.scale;
  const clear = (q, except) => rec.x.every((x, i) => Math.hypot(q[0] - x, q[1] - rec.y[i]) * scale > PATH_CLEAR_PX + 20) &&
    run.scene.edges.every((e) => distToSegment(q, [rec.x[e.i], rec.y[e.i]], [rec.x[e.j], rec.y[e.j]]) * scale > PATH_CLEAR_PX) &&
    paths.every((o) => o === except || distToPath(q, o) * scale > PATH_CLEAR_PX);
  const canvas = await (await page.$('#view')).boundingBox();
  const inside = (c) => c.x > canvas.x + 10 && c.x < canvas.x + canvas.width - 10 && c.y > canvas.y + 10 && c.y < canvas.y + canvas.height - 10;
  const shot = async () => decodePng(await page.screenshot());
  const toggle = () => page.evaluate(() => {
    const box = [...document.querySelectorAll('#layer-list label')].find((l) => l.textContent.includes('reference paths')).querySelector('input');
    box.click();
  });
  const on = await shot();
  await toggle();
  await drawn(page);
  const off = await shot();
  await toggle();
  await drawn(page);
  const changed = (c) => {
    let n = 0;
    for (let dy = -2; dy <= 2; dy++) {
      for (let dx = -2; dx <= 2; dx++) {
        const q = 4 * ((Math.round(c.y) + dy) * on.width + Math.round(c.x) + dx);
        if (Math.abs(on.data[q] - off.data[q]) + Math.abs(on.data[q + 1] - off.data[q + 1]) + Math.abs(on.data[q + 2] - off.data[q + 2]) > 12) n++;
      }
    }
    return n > 0;
  };
  for (const [k, p] of paths.entries()) {
    const pts = pathPoints(p, PATH_SAMPLES).filter((q) => clear(q, p));
    const cs = (await toClient(page, pts)).filter(inside);
    if (cs.length < 3) continue;
    const seen = cs.filter(changed).length;
    check(label + ': path ' + k + ' (' + p.type + ', robot ' + p.robot + ') is drawn where scene.json puts it', seen >= PATH_MIN_SEEN * cs.length, seen + ' of ' + cs.length);
  }
  // Off every path (and robot and edge): unchanged.
  const e = { x0: Math.min(...rec.x), x1: Math.max(...rec.x), y0: Math.min(...rec.y), y1: Math.max(...rec.y) };
  const grid = [];
  for (let a = 0; a <= 8; a++) for (let b = 0; b <= 8; b++) grid.push([e.x0 + (e.x1 - e.x0) * a / 8, e.y0 + (e.y1 - e.y0) * b / 8]);
  const away = (await toClient(page, grid.filter((q) => clear(q, null) && paths.every((o) => distToPath(q, o) * scale > PATH_CLEAR_PX + 10)))).filter(inside);
  const moved = away.filter(changed).length;
  check(label + ': nothing changes off the paths when they are hidden', away.length === 0 || moved === 0, moved + ' of ' + away.length);
}

async function testPage(browser, run, readyLimitMs, shots) {
  const N = run.scene.robots.length;
  const E = run.scene.edges.length;
  const L = run.name;
  const context = await browser.newContext({ viewport: { width: 1600, height: 900 }, deviceScaleFactor: 1 });
  const page = await context.newPage();
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') problems.push(m.type() + ': ' + m.text()); });
  page.on('pageerror', (e) => problems.push('page error: ' + e.message));
  page.on('request', (r) => { if (!r.url().startsWith('file://')) problems.push('request: ' + r.url().slice(0, 100)); });
  const url = 'file://' + path.resolve(run.dir, 'view.html');
  await page.goto(url);
  const ok = await page.waitForFunction(() => window.formsimView && window.formsimView.ready, null, { timeout: 60000, polling: 25 })
    .then(() => true, () => false);
  if (!check(L + ': the page becomes ready', ok, problems.join('; '))) { await context.close(); return; }
  const api = await page.evaluate(() => ({ frames: window.formsimView.frames, robots: window.formsimView.robots, edges: window.formsimView.edges, stride: window.formsimView.stride, readyAt: window.formsimView.readyAt, times: window.formsimView.times }));
  console.log(L + ': ' + N + ' robots, ' + api.frames + ' frames (stride ' + api.stride + '), ready ' + api.readyAt.toFixed(0) + ' ms after navigation ' + JSON.stringify(api.times));
  check(L + ': interactive within ' + readyLimitMs + ' ms', api.readyAt <= readyLimitMs, api.readyAt.toFixed(0) + ' ms');
  check(L + ': robots in the page', api.robots === N, api.robots);
  check(L + ': edges in the page', api.edges === E, api.edges);
  check(L + ': frames cover the trace', api.stride === 1 ? api.frames === run.ticks.length : api.frames >= run.ticks.length / api.stride, api.frames + ' of ' + run.ticks.length);
  const canvas = await page.$('#view');
  const box = await canvas.boundingBox();

  // Fitted: every robot drawn, at its place in the first frame.
  let s = await checkFrame(page, run, L + ' at t0');
  check(L + ': every robot drawn when fitted', s.robotsDrawn === N, s.robotsDrawn + ' of ' + N);
  await checkPixels(page, run, s, L + ' at t0');
  await checkPaths(page, run, s, L + ' at t0');

  // Scrubbing: to times between ticks (the page shows the last frame at or before t), by the slider, by keys.
  const t0 = run.byTick.get(run.ticks[0]).t;
  const t1 = run.byTick.get(run.ticks[run.ticks.length - 1]).t;
  for (const f of [0.137, 0.5, 0.731, 0.999]) {
    const t = t0 + f * (t1 - t0);
    s = await page.evaluate((tt) => { window.formsimView.seek(tt); return window.formsimView.state(); }, t);
    if (api.stride === 1) {
      const want = run.ticks.filter((k) => run.byTick.get(k).t <= t).pop();
      check(L + ': seek(' + t.toFixed(3) + ') shows the last tick at or before it', s.tick === want, s.tick + ' vs ' + want);
    } else {
      check(L + ': seek(' + t.toFixed(3) + ') shows a tick at or before it', s.t <= t && t - s.t <= (t1 - t0) / api.frames * 2 + 1e-9, s.t);
    }
    await drawn(page);
    await checkFrame(page, run, L + ' at t=' + t.toFixed(3));
  }
  const slider = await page.$('#slider');
  const sb = await slider.boundingBox();
  await page.mouse.click(sb.x + sb.width * 0.42, sb.y + sb.height / 2);
  s = await page.evaluate(() => window.formsimView.state());
  check(L + ': a click on the time line moves the time there', Math.abs(s.frame / (api.frames - 1) - 0.42) < 0.03, s.frame + ' of ' + api.frames);
  await drawn(page);
  s = await checkFrame(page, run, L + ' after the time line click');
  await checkPixels(page, run, s, L + ' after the time line click');
  await canvas.focus();
  const before = s.frame;
  await page.keyboard.press('ArrowRight');
  s = await page.evaluate(() => window.formsimView.state());
  check(L + ': the right arrow steps one frame', s.frame === before + 1, before + ' -> ' + s.frame);
  await page.keyboard.press('ArrowLeft');
  await page.keyboard.press('ArrowLeft');
  s = await page.evaluate(() => window.formsimView.state());
  check(L + ': the left arrow steps back', s.frame === before - 1, before + ' -> ' + s.frame);
  await checkFrame(page, run, L + ' after the arrows');

  // A click on a plot moves the time cursor there, and the view with it.
  const plots = await page.evaluate(() => window.formsimView.plotIds());
  if (plots.length) {
    const id = plots[0];
    const target = t0 + 0.61 * (t1 - t0);
    const r = await page.evaluate((pid) => window.formsimView.plotRect(pid), id);
    const x = await page.evaluate(([pid, tt]) => window.formsimView.plotClientX(pid, tt), [id, target]);
    const secondsPerPx = (t1 - t0) / r.width;
    await page.mouse.click(x, r.y + r.height / 2);
    s = await page.evaluate(() => window.formsimView.state());
    const frameDt = (t1 - t0) / Math.max(1, api.frames - 1);
    check(L + ': a click on the ' + id + ' plot moves the time there', s.t <= target + secondsPerPx && target - s.t <= 2 * secondsPerPx + frameDt,
      s.t + ' for ' + target);
    await drawn(page);
    s = await checkFrame(page, run, L + ' after the plot click');
    await checkPixels(page, run, s, L + ' after the plot click');
  }

  // Selection: click a robot in the view (a small team: each plot line of it is the one not dimmed).
  const pickIndex = N > 24 ? N - 1 : Math.min(1, N - 1);
  const rec = run.byTick.get(s.tick);
  let p = await page.evaluate(([xx, yy]) => window.formsimView.worldToClient(xx, yy), [rec.x[pickIndex], rec.y[pickIndex]]);
  await page.mouse.move(p.x, p.y);
  const tip = await page.$eval('#tip', (e) => (e.hidden ? '' : e.textContent));
  check(L + ': the pointer over robot ' + pickIndex + ' names it', tip.startsWith(run.scene.robots[pickIndex].name), tip);
  await page.mouse.click(p.x, p.y);
  s = await page.evaluate(() => window.formsimView.state());
  check(L + ': a click on robot ' + pickIndex + ' selects it', s.selectedRobot === pickIndex, s.selectedRobot);
  const name = run.scene.robots[pickIndex].name;
  check(L + ': the robot list marks it', await page.$eval('#robot-list .selected .name', (e) => e.textContent).catch(() => null) === name);
  for (const id of plots.filter((q) => q === 'path' || q === 'estimation')) {
    const series = await page.evaluate((pid) => window.formsimView.plotSeries(pid), id);
    if (N <= 12) {
      const mine = series.find((q) => q.label === name);
      check(L + ': the ' + id + ' plot highlights the robot', mine && mine.alpha === 1 && series.filter((q) => q.alpha < 1).length === N - 1, JSON.stringify(series));
    } else {
      check(L + ': the ' + id + ' plot shows the robot', series.some((q) => q.label === name), JSON.stringify(series));
    }
  }
  const sel = await page.$eval('#readout', (e) => e.textContent);
  check(L + ': the readout shows the selected robot', sel.includes(name), sel.slice(0, 80));
  if (E > 0) {
    if (E <= 12) {  // click the middle of an edge in the view
      const e = run.scene.edges[E - 1];
      p = await page.evaluate(([xx, yy]) => window.formsimView.worldToClient(xx, yy), [(rec.x[e.i] + rec.x[e.j]) / 2, (rec.y[e.i] + rec.y[e.j]) / 2]);
      await page.mouse.click(p.x, p.y);
    } else {
      await page.click('#edge-' + (E - 1));
    }
    s = await page.evaluate(() => window.formsimView.state());
    check(L + ': a click on edge ' + (E - 1) + ' selects it', s.selectedEdge === E - 1 && s.selectedRobot === -1, s.selectedEdge);
    const fp = plots.includes('formation') ? await page.evaluate(() => window.formsimView.plotSeries('formation')) : [];
    if (fp.length && E <= 12) check(L + ': the formation plot highlights the edge', fp[E - 1].alpha === 1 && fp.filter((q) => q.alpha < 1).length === E - 1, JSON.stringify(fp));
  }
  await canvas.focus();
  await page.keyboard.press('Escape');
  s = await page.evaluate(() => window.formsimView.state());
  check(L + ': Escape clears the selection', s.selectedEdge === -1 && s.selectedRobot === -1);

  // Zoom (wheel about the pointer), pan (drag), fit (double-click).
  const cx = box.x + box.width / 2; const cy = box.y + box.height / 2;
  const cam0 = (await page.evaluate(() => window.formsimView.state())).camera;
  await page.mouse.move(cx, cy);
  await page.mouse.wheel(0, -500);
  await drawn(page);
  const cam1 = (await page.evaluate(() => window.formsimView.state())).camera;
  check(L + ': the wheel zooms in', Math.abs(cam1.scale / cam0.scale / Math.exp(0.75) - 1) < ZOOM_TOL, cam1.scale / cam0.scale);
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  await page.mouse.move(cx + 60, cy + 30, { steps: 4 });
  await page.mouse.move(cx + 100, cy + 50, { steps: 4 });
  await page.mouse.up();
  const cam2 = (await page.evaluate(() => window.formsimView.state())).camera;
  check(L + ': a drag pans the view', Math.abs((cam1.cx - cam2.cx) * cam2.scale - 100) < 1 && Math.abs((cam2.cy - cam1.cy) * cam2.scale - 50) < 1,
    JSON.stringify([cam1, cam2]));
  check(L + ': a drag selects nothing', (await page.evaluate(() => window.formsimView.state())).selectedRobot === -1);
  await page.mouse.dblclick(box.x + 30, box.y + box.height - 60);
  await drawn(page);
  s = await page.evaluate(() => window.formsimView.state());
  check(L + ': a double-click fits the scene again', Math.abs(s.camera.scale / cam0.scale - 1) < 1e-9 && s.robotsDrawn === N, s.camera.scale / cam0.scale);

  // Play and pause with the space bar.
  await page.evaluate(() => window.formsimView.seekFrame(0));
  await canvas.focus();
  await page.keyboard.press(' ');
  await page.waitForTimeout(700);
  s = await page.evaluate(() => window.formsimView.state());
  check(L + ': space plays', s.playing && s.t - t0 >= Math.min(PLAY_MIN_ADVANCE_S, t1 - t0 - 1e-9), s.t - t0);
  await page.keyboard.press(' ');
  const paused = await page.evaluate(() => window.formsimView.state());
  await page.waitForTimeout(200);
  s = await page.evaluate(() => window.formsimView.state());
  check(L + ': space pauses', !s.playing && s.frame === paused.frame);

  // The world's events (scene.json events[]): one mark each on the time line, coloured by kind; a click on
  // one goes to its time (the frame at or before it) and selects its robot.
  const sceneEvents = (run.scene.events || []).filter((e) => e.t >= t0 && e.t <= t1);
  const marks = await page.$$eval('#events .event', (els) => els.map((e) => ({ fault: e.classList.contains('fault'), title: e.title })));
  check(L + ': one time-line mark per event', marks.length === sceneEvents.length, marks.length + ' of ' + sceneEvents.length);
  check(L + ': the marks say what happened', marks.every((m, k) => m.title.includes(sceneEvents[k].label) && m.fault === sceneEvents[k].fault),
    JSON.stringify(marks));
  if (sceneEvents.length) {
    const ev = sceneEvents[sceneEvents.length - 1];
    await page.click('#events .event:nth-child(' + sceneEvents.length + ')', { force: true });
    await drawn(page);
    s = await page.evaluate(() => window.formsimView.state());
    const wantTick = run.ticks.filter((k) => run.byTick.get(k).t <= ev.t + 1e-9).pop();
    check(L + ': a click on an event mark goes to its time', api.stride > 1 || s.tick === wantTick, s.tick + ' vs ' + wantTick);
    check(L + ': and selects its robot', ev.robot < 0 || s.selectedRobot === ev.robot, s.selectedRobot + ' vs ' + ev.robot);
  }

  const status = JSON.parse(fs.readFileSync(path.join(run.dir, 'run.json'), 'utf8')).status;
  const banner = await page.$eval('#banner', (e) => (e.hidden ? '' : e.textContent));
  check(L + ': a run that did not complete says so', status === 'complete' ? banner === '' : banner.includes(status), banner);

  if (shots) {
    const t = Math.min(t1, t0 + 12);
    await page.evaluate(([tt, edge]) => { window.formsimView.seek(tt); if (edge >= 0) window.formsimView.select({ edge }); }, [t, E - 1]);
    await page.waitForTimeout(200);
    await page.screenshot({ path: path.join(shots, 'view_' + L + '.png') });
  }
  // The address keeps the moment and the selection: opened with #t=..&robot=.. the page shows them.
  const hash = await page.evaluate(() => window.location.hash);
  check(L + ': the address holds the time while paused', /^#t=[0-9.]+/.test(hash), hash);
  const tHash = t0 + 0.3 * (t1 - t0);
  const robotName = run.scene.robots[N - 1].name;
  const again = await context.newPage();  // a new page: going to the same file with another # would not reload
  again.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') problems.push(m.type() + ': ' + m.text()); });
  again.on('pageerror', (e) => problems.push('page error: ' + e.message));
  await again.goto(url + '#t=' + tHash.toFixed(3) + '&robot=' + encodeURIComponent(robotName));
  await again.waitForFunction(() => window.formsimView && window.formsimView.ready, null, { timeout: 60000, polling: 25 });
  s = await again.evaluate(() => window.formsimView.state());
  const wantTick = run.ticks.filter((k) => run.byTick.get(k).t <= Number(tHash.toFixed(3)) + 1e-9).pop();
  check(L + ': #t= and &robot= in the address open the page there', s.selectedRobot === N - 1 && (api.stride > 1 || s.tick === wantTick), s.tick + ' vs ' + wantTick);
  check(L + ': nothing logged as an error or warning, no request', problems.length === 0, problems.join('; '));
  await context.close();
}

async function main() {
  const args = process.argv.slice(2);
  let shots = null;
  const runs = [];
  for (let i = 0; i < args.length; i++) {
    if (args[i] === '--screenshots') shots = args[++i];
    else {
      const m = /^(.*?)(?::(\d+))?$/.exec(args[i]);
      runs.push({ dir: m[1], limit: m[2] ? Number(m[2]) : DEFAULT_READY_LIMIT_MS });
    }
  }
  if (shots) fs.mkdirSync(shots, { recursive: true });
  // Playwright starts the browser on a fresh temporary profile of its own (its --user-data-dir); the
  // background-networking flags keep Chromium from calling out (the machine's network refuses it).
  const browser = await chromium.launch({
    executablePath: CHROMIUM,
    args: ['--no-sandbox', '--headless=new', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
      '--disable-sync', '--no-first-run', '--disable-quic'],
  });
  try {
    for (const r of runs) await testPage(browser, readRun(r.dir), r.limit, shots);
  } finally {
    await browser.close();
  }
  console.log('view_browser: ' + passed + ' passed, ' + failed + ' failed');
  process.exit(failed ? 1 : 0);
}

main().catch((e) => {
  console.log('FAIL: ' + (e && e.stack ? e.stack : e));
  console.log('view_browser: ' + passed + ' passed, ' + (failed + 1) + ' failed');
  process.exit(1);
});
