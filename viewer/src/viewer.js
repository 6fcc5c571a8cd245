/* formsim view: the replay page's code (docs/viewer.md).
 *
 * The page holds one run in window.formsimViewData: `header` (the run's metadata, scene and the index of
 * the arrays), and `data`, the frames as little-endian Float32/Float64 arrays (`bytes` in all), in base64
 * pieces.
 * This script draws the top view on a canvas and the plots over time with uPlot, all on one time cursor,
 * and exposes window.formsimView for tests and for the console. Units SI, angles rad, world +x right and
 * +y up (REP-103 seen from above). */
(function () {
  'use strict';

  const DATA_VERSION = 1;
  const MAX_LINES = 12;           // a plot draws one line per robot / edge up to this many, else aggregates
  const MAX_LABELLED_ROBOTS = 24; // names drawn beside every robot up to this many (beyond: when zoomed in)
  const MAX_EDGE_LABELS = 12;     // signed errors drawn at the edges' midpoints up to this many edges
  const MAX_HUD_EDGES = 8;        // the HUD lists every edge up to this many, else the worst ones
  const TINY_ROBOT_PX = 3;        // a robot smaller than this on screen is drawn as a dot with a heading tick
  const FIT_MARGIN = 0.06;        // fraction of the view left free around the fitted scene
  const MSG_RATE_WINDOW_S = 1.0;  // messages per second are counted over this trailing window
  const EDGE_PALETTE = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2',
    '#7f7f7f', '#bcbd22', '#17becf', '#393b79', '#637939'];
  const SPEEDS = [0.1, 0.25, 0.5, 1, 2, 5, 10, 30];

  const $ = (id) => document.getElementById(id);

  // ---------------------------------------------------------------------------------------------------
  // Data

  // The base64 pieces (each a whole number of 4-character groups) into one buffer of `size` bytes.
  function base64Bytes(pieces, size) {
    const out = new Uint8Array(size);
    let at = 0;
    for (const text of pieces) {
      if (typeof Uint8Array.fromBase64 === 'function') {
        const part = Uint8Array.fromBase64(text);
        out.set(part, at);
        at += part.length;
      } else {
        const bin = atob(text);
        for (let i = 0; i < bin.length; i++) out[at + i] = bin.charCodeAt(i);
        at += bin.length;
      }
    }
    if (at !== size) throw new Error('the page holds ' + at + ' bytes of data, its header says ' + size);
    return out;
  }

  function littleEndianHost() {
    return new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;
  }

  // A typed array over the block (in place on little-endian hosts, else byte-swapped into a copy).
  function view(bytes, entry) {
    const Type = entry.type === 'f64' ? Float64Array : Float32Array;
    const size = Type.BYTES_PER_ELEMENT;
    if (entry.offset % size !== 0 || entry.offset + entry.length * size > bytes.length) {
      throw new Error('data block: array out of place (offset ' + entry.offset + ')');
    }
    if (littleEndianHost()) return new Type(bytes.buffer, bytes.byteOffset + entry.offset, entry.length);
    const copy = new Uint8Array(entry.length * size);
    for (let i = 0; i < entry.length; i++) {
      for (let b = 0; b < size; b++) copy[i * size + b] = bytes[entry.offset + i * size + size - 1 - b];
    }
    return new Type(copy.buffer);
  }

  function readData() {
    const payload = window.formsimViewData;
    if (!payload || !payload.header) throw new Error('this page holds no formsim run (window.formsimViewData is missing)');
    const header = payload.header;
    if (header.format !== 'formsim-view' || header.version !== DATA_VERSION) {
      throw new Error('this page holds data of format ' + header.format + ' ' + header.version +
        '; this viewer reads formsim-view ' + DATA_VERSION);
    }
    const bytes = base64Bytes(payload.data, payload.bytes);
    const a = {};
    for (const [name, entry] of Object.entries(header.arrays)) a[name] = view(bytes, entry);
    const scene = header.scene;
    const D = {
      header, scene, a,
      N: scene.robots.length, E: scene.edges.length, F: header.frames.count,
      t: a.t, tick: a.tick, has: header.has, run: header.run || {}, summary: header.summary || {},
    };
    D.shapeInfo = scene.shapes.map(shapeInfo);
    derive(D);
    return D;
  }

  // Sizes of one robot model's footprints (robot frame): the chassis box and the radius around the origin.
  function shapeInfo(shapes) {
    let r = 0;
    let x0 = Infinity; let x1 = -Infinity; let y0 = Infinity; let y1 = -Infinity;
    for (const s of shapes) {
      const pts = s.circle ? [[s.circle[0] - s.circle[2], s.circle[1] - s.circle[2]],
        [s.circle[0] + s.circle[2], s.circle[1] + s.circle[2]]] : s.polygon;
      for (const [x, y] of pts) {
        r = Math.max(r, Math.hypot(x, y));
        if (s.role === 'chassis') {
          x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
        }
      }
    }
    if (!shapes.length) r = 0.1;  // a robot without visuals is a 0.2 m disc, as in the video
    if (!isFinite(x0)) { x0 = -r; x1 = r; y0 = -r; y1 = r; }
    return { shapes, radius: r, cx: (x0 + x1) / 2, cy: (y0 + y1) / 2, hl: (x1 - x0) / 2, hw: (y1 - y0) / 2 };
  }

  // Series the plots and the HUD use, computed once from the frames.
  function derive(D) {
    const { N, E, F, a } = D;
    if (D.has.estimate) {
      D.estErr = new Float32Array(F * N);
      for (let q = 0; q < F * N; q++) D.estErr[q] = Math.hypot(a.est_x[q] - a.x[q], a.est_y[q] - a.y[q]);
    }
    if (D.has.formation) {
      D.rmsErr = new Float32Array(F);
      for (let k = 0; k < F; k++) D.rmsErr[k] = rms(a.error, k * E, E);
    }
    if (D.has.msgs) {
      // Cumulative messages per robot, then the rate over a trailing window (per robot and for the team).
      const cum = new Float64Array(F * N);
      for (let i = 0; i < N; i++) {
        let c = 0;
        for (let k = 0; k < F; k++) {
          const v = a.msgs[k * N + i];
          if (!Number.isNaN(v)) c += v;
          cum[k * N + i] = c;
        }
      }
      D.msgRate = new Float32Array(F * N).fill(NaN);
      D.teamMsgRate = new Float32Array(F).fill(NaN);
      let back = 0;
      for (let k = 1; k < F; k++) {
        while (back < k - 1 && D.t[back + 1] <= D.t[k] - MSG_RATE_WINDOW_S) back++;
        const dt = D.t[k] - D.t[back];
        if (!(dt > 0)) continue;
        let team = 0;
        for (let i = 0; i < N; i++) {
          const r = (cum[k * N + i] - cum[back * N + i]) / dt;
          D.msgRate[k * N + i] = r;
          team += r;
        }
        D.teamMsgRate[k] = team;
      }
    }
    // The region every robot visits, for the fitted view.
    let x0 = D.scene.bounds.min[0]; let y0 = D.scene.bounds.min[1];
    let x1 = D.scene.bounds.max[0]; let y1 = D.scene.bounds.max[1];
    const grow = (x, y, r) => {
      if (!isFinite(x) || !isFinite(y)) return;
      x0 = Math.min(x0, x - r); x1 = Math.max(x1, x + r); y0 = Math.min(y0, y - r); y1 = Math.max(y1, y + r);
    };
    for (const p of D.scene.paths) {
      if (p.type === 'circle') grow(p.center[0], p.center[1], p.radius);
      else for (const [x, y] of p.points) grow(x, y, 0);
    }
    let size = 0;
    for (const info of D.shapeInfo) size = Math.max(size, info.radius);
    for (let q = 0; q < F * N; q++) grow(a.x[q], a.y[q], size);
    D.extent = { x0, y0, x1, y1 };
  }

  function rms(arr, from, n) {
    let s = 0; let m = 0;
    for (let q = from; q < from + n; q++) {
      const v = arr[q];
      if (!Number.isNaN(v)) { s += v * v; m++; }
    }
    return m ? Math.sqrt(s / m) : NaN;
  }

  // The last frame at or before time t (the first frame before the run starts).
  function frameAt(D, t) {
    const ts = D.t;
    if (!(t >= ts[0])) return 0;
    let lo = 0; let hi = D.F - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (ts[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  // ---------------------------------------------------------------------------------------------------
  // Formatting and colours

  function fmtLen(m) {
    if (m === null || Number.isNaN(m) || m === undefined) return '–';
    const a = Math.abs(m);
    if (a < 0.1) return (m * 1000).toFixed(2) + ' mm';
    if (a < 10) return m.toFixed(4) + ' m';
    return m.toFixed(2) + ' m';
  }
  function fmtSigned(m) {
    const s = fmtLen(m);
    return m > 0 ? '+' + s : s;
  }
  function fmtNum(v, digits) {
    return v === null || v === undefined || Number.isNaN(v) ? '–' : v.toFixed(digits);
  }
  function fmtTime(t) { return t.toFixed(3) + ' s'; }
  // A round length as a scale shows it: 5 mm, 2.5 cm, 1 m.
  function fmtRound(m) {
    if (m < 0.01) return +(m * 1000).toPrecision(3) + '\u00a0mm';
    if (m < 1) return +(m * 100).toPrecision(3) + '\u00a0cm';
    return +m.toPrecision(3) + '\u00a0m';
  }

  function css(rgb, alpha) {
    const c = rgb.map((v) => Math.round(255 * Math.min(1, Math.max(0, v))));
    return alpha === undefined ? 'rgb(' + c.join(',') + ')' : 'rgba(' + c.join(',') + ',' + alpha + ')';
  }
  function darker(rgb, f) { return rgb.map((v) => v * f); }

  // |error| / scale in [0, 1] -> green, amber, red (as the video colours its edges).
  const ERROR_STOPS = [[0.10, 0.60, 0.30], [0.96, 0.65, 0.10], [0.84, 0.16, 0.13]];
  function errorColour(frac) {
    const f = Math.min(1, Math.max(0, Number.isNaN(frac) ? 0 : frac));
    const [a, b, u] = f < 0.5 ? [ERROR_STOPS[0], ERROR_STOPS[1], f / 0.5] : [ERROR_STOPS[1], ERROR_STOPS[2], (f - 0.5) / 0.5];
    return css(a.map((v, i) => v + (b[i] - v) * u));
  }

  // A 1/2/5 x 10^k length near `target`.
  function niceStep(target) {
    const p = Math.pow(10, Math.floor(Math.log10(target)));
    const m = target / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
  }

  // The 2-sigma ellipse of a 2 x 2 covariance: semi-axes [m] and the major axis' angle [rad].
  function ellipse(cxx, cxy, cyy) {
    const mean = (cxx + cyy) / 2;
    const d = Math.sqrt(((cxx - cyy) / 2) ** 2 + cxy * cxy);
    const l1 = Math.max(0, mean + d); const l2 = Math.max(0, mean - d);
    return { a: 2 * Math.sqrt(l1), b: 2 * Math.sqrt(l2), angle: 0.5 * Math.atan2(2 * cxy, cxx - cyy) };
  }

  // ---------------------------------------------------------------------------------------------------
  // The viewer

  function Viewer(D) {
    const S = {
      frame: 0, playT: D.t[0], playing: false, speed: 1, lastTs: null,
      robot: -1, edge: -1,
      cam: { cx: 0, cy: 0, scale: 100 }, follow: false,
      errScale: 0.1, ellipseGain: 1, trailS: 5,
      layers: { grid: true, paths: true, trails: true, edges: true, beliefs: true, ellipses: true, labels: true },
      drawn: { robots: 0, edges: 0 }, dirty: true, hudFrame: -1,
    };
    const canvas = $('view');
    const ctx = canvas.getContext('2d');
    let cssW = 1; let cssH = 1;
    const plots = [];

    // ---- time ----
    function seekFrame(k) {
      const f = Math.max(0, Math.min(D.F - 1, Math.round(k)));
      S.frame = f;
      S.playT = D.t[f];
      changed();
    }
    function seekTime(t) {
      S.frame = frameAt(D, t);
      S.playT = Math.max(D.t[0], Math.min(D.t[D.F - 1], t));
      changed();
    }
    function changed() {
      $('slider').value = String(S.frame);
      S.dirty = true;
    }
    function play() {
      if (S.frame >= D.F - 1) seekFrame(0);
      S.playing = true;
      S.lastTs = null;
      $('play').innerHTML = '&#10074;&#10074;';
      $('play').setAttribute('aria-label', 'pause');
    }
    function pause() {
      S.playing = false;
      $('play').innerHTML = '&#9654;';
      $('play').setAttribute('aria-label', 'play');
      S.dirty = true;
    }
    function setSpeed(x) {
      S.speed = x;
      $('speed').value = String(x);
    }
    function stepSpeed(dir) {
      const i = SPEEDS.indexOf(S.speed);
      setSpeed(SPEEDS[Math.max(0, Math.min(SPEEDS.length - 1, (i < 0 ? 3 : i) + dir))]);
    }
    function loop(ts) {
      if (S.playing) {
        if (S.lastTs !== null) {
          S.playT += (ts - S.lastTs) / 1000 * S.speed;
          const end = D.t[D.F - 1];
          if (S.playT >= end) {
            if (S.loop) { S.playT = D.t[0]; } else { S.playT = end; pause(); }
          }
          const f = frameAt(D, S.playT);
          if (f !== S.frame) { S.frame = f; changed(); }
        }
        S.lastTs = ts;
      }
      if (S.dirty) {
        S.dirty = false;
        draw();
        if (S.hudFrame !== S.frame || S.hudSel !== S.robot + ',' + S.edge) updateReadouts();
      }
      requestAnimationFrame(loop);
    }

    // ---- camera ----
    function resize() {
      const dpr = window.devicePixelRatio || 1;
      const r = canvas.getBoundingClientRect();
      cssW = Math.max(1, r.width); cssH = Math.max(1, r.height);
      canvas.width = Math.round(cssW * dpr);
      canvas.height = Math.round(cssH * dpr);
      S.dirty = true;
    }
    function fit() {
      const e = D.extent;
      const w = Math.max(e.x1 - e.x0, 1e-3); const h = Math.max(e.y1 - e.y0, 1e-3);
      S.cam.cx = (e.x0 + e.x1) / 2;
      S.cam.cy = (e.y0 + e.y1) / 2;
      S.cam.scale = Math.min(cssW / w, cssH / h) * (1 - 2 * FIT_MARGIN);
      S.dirty = true;
    }
    const sx = (x) => (x - S.cam.cx) * S.cam.scale + cssW / 2;
    const sy = (y) => cssH / 2 - (y - S.cam.cy) * S.cam.scale;
    const wx = (px) => (px - cssW / 2) / S.cam.scale + S.cam.cx;
    const wy = (py) => S.cam.cy - (py - cssH / 2) / S.cam.scale;
    function zoomAt(px, py, factor) {
      const x = wx(px); const y = wy(py);
      S.cam.scale = Math.max(1e-3, Math.min(1e6, S.cam.scale * factor));
      S.cam.cx = x - (px - cssW / 2) / S.cam.scale;
      S.cam.cy = y + (py - cssH / 2) / S.cam.scale;
      S.dirty = true;
    }

    // ---- drawing ----
    const at = (name, i) => D.a[name][S.frame * D.N + i];
    function infoOf(i) { return D.shapeInfo[D.scene.robots[i].shapes]; }

    function draw() {
      const dpr = canvas.width / cssW;
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      ctx.fillStyle = '#fbfbfc';
      ctx.fillRect(0, 0, cssW, cssH);
      if (S.follow && S.robot >= 0) {
        S.cam.cx = at('x', S.robot);
        S.cam.cy = at('y', S.robot);
      }
      const vis = { x0: wx(0), x1: wx(cssW), y0: wy(cssH), y1: wy(0) };
      for (const layer of LAYERS) {
        if (S.layers[layer.id] !== false) layer.draw(vis);
      }
      updateScaleBar();
      for (const p of plots) p.placeNow();
    }

    function inView(vis, x, y, r) {
      return x + r >= vis.x0 && x - r <= vis.x1 && y + r >= vis.y0 && y - r <= vis.y1;
    }

    function drawGrid(vis) {
      const major = niceStep(110 / S.cam.scale);
      const minor = major / (major / niceStep(major / 4) >= 4 ? 5 : 4);
      const lines = (step, style, width) => {
        ctx.strokeStyle = style;
        ctx.lineWidth = width;
        ctx.beginPath();
        for (let x = Math.ceil(vis.x0 / step) * step; x <= vis.x1; x += step) {
          ctx.moveTo(Math.round(sx(x)) + 0.5, 0); ctx.lineTo(Math.round(sx(x)) + 0.5, cssH);
        }
        for (let y = Math.ceil(vis.y0 / step) * step; y <= vis.y1; y += step) {
          ctx.moveTo(0, Math.round(sy(y)) + 0.5); ctx.lineTo(cssW, Math.round(sy(y)) + 0.5);
        }
        ctx.stroke();
      };
      if (minor * S.cam.scale >= 14) lines(minor, '#eef0f3', 1);
      lines(major, '#dde1e7', 1);
      ctx.strokeStyle = '#b8bec8';
      ctx.beginPath();
      ctx.moveTo(sx(0), 0); ctx.lineTo(sx(0), cssH);
      ctx.moveTo(0, sy(0)); ctx.lineTo(cssW, sy(0));
      ctx.stroke();
    }

    function robotRgb(i) { return i >= 0 && i < D.N ? D.scene.robots[i].color : [0.45, 0.47, 0.52]; }

    function drawPaths() {
      for (const p of D.scene.paths) {
        const sel = S.robot >= 0 && p.robot === S.robot;
        ctx.strokeStyle = p.robot >= 0 ? css(robotRgb(p.robot), sel ? 0.9 : 0.35) : 'rgba(100,106,118,0.55)';
        ctx.lineWidth = sel ? 2.5 : 1.5;
        ctx.setLineDash(p.robot >= 0 ? [] : [6, 5]);
        ctx.beginPath();
        if (p.type === 'circle') {
          ctx.arc(sx(p.center[0]), sy(p.center[1]), Math.max(0, p.radius * S.cam.scale), 0, 2 * Math.PI);
        } else {
          p.points.forEach(([x, y], n) => (n ? ctx.lineTo(sx(x), sy(y)) : ctx.moveTo(sx(x), sy(y))));
          if (p.closed) ctx.closePath();
        }
        ctx.stroke();
      }
      ctx.setLineDash([]);
    }

    function drawTrails(vis) {
      if (!(S.trailS > 0)) return;
      const k1 = S.frame;
      const k0 = frameAt(D, D.t[k1] - S.trailS);
      if (k1 <= k0) return;
      const step = Math.max(1, Math.floor((k1 - k0) / 120));  // at most ~120 points per trail
      const N = D.N; const x = D.a.x; const y = D.a.y;
      const chunks = 4;  // older parts fainter
      ctx.lineWidth = 1.5;
      for (let i = 0; i < N; i++) {
        const r = infoOf(i).radius;
        if (!inView(vis, x[k1 * N + i], y[k1 * N + i], r + S.trailS * 10)) continue;
        const rgb = robotRgb(i);
        for (let c = 0; c < chunks; c++) {
          const a0 = k0 + Math.floor((k1 - k0) * c / chunks);
          const a1 = k0 + Math.floor((k1 - k0) * (c + 1) / chunks);
          ctx.strokeStyle = css(rgb, 0.15 + 0.6 * (c + 1) / chunks);
          ctx.beginPath();
          ctx.moveTo(sx(x[a0 * N + i]), sy(y[a0 * N + i]));
          for (let k = a0 + step; k < a1; k += step) ctx.lineTo(sx(x[k * N + i]), sy(y[k * N + i]));
          ctx.lineTo(sx(x[a1 * N + i]), sy(y[a1 * N + i]));
          ctx.stroke();
        }
      }
    }

    function drawEdges(vis) {
      if (!D.E) return;
      const N = D.N; const k = S.frame;
      let drawn = 0;
      const one = (j, width, alpha) => {
        const e = D.scene.edges[j];
        const xa = D.a.x[k * N + e.i]; const ya = D.a.y[k * N + e.i];
        const xb = D.a.x[k * N + e.j]; const yb = D.a.y[k * N + e.j];
        if (Math.max(xa, xb) < vis.x0 || Math.min(xa, xb) > vis.x1 || Math.max(ya, yb) < vis.y0 || Math.min(ya, yb) > vis.y1) return;
        const err = D.has.formation ? D.a.error[k * D.E + j] : NaN;
        ctx.globalAlpha = alpha;
        ctx.strokeStyle = Number.isNaN(err) ? '#9ca3af' : errorColour(Math.abs(err) / S.errScale);
        ctx.lineWidth = width;
        ctx.beginPath();
        ctx.moveTo(sx(xa), sy(ya)); ctx.lineTo(sx(xb), sy(yb));
        ctx.stroke();
        drawn++;
      };
      const dim = S.edge >= 0 ? 0.35 : 1;
      for (let j = 0; j < D.E; j++) if (j !== S.edge) one(j, 2.2, dim);
      if (S.edge >= 0) {
        const e = D.scene.edges[S.edge];
        ctx.globalAlpha = 1;
        ctx.strokeStyle = '#111827';
        ctx.lineWidth = 8;
        ctx.beginPath();
        ctx.moveTo(sx(D.a.x[k * N + e.i]), sy(D.a.y[k * N + e.i]));
        ctx.lineTo(sx(D.a.x[k * N + e.j]), sy(D.a.y[k * N + e.j]));
        ctx.stroke();
        one(S.edge, 4.5, 1);
      }
      ctx.globalAlpha = 1;
      S.drawn.edges = drawn;
    }

    function drawEdgeLabels(vis) {
      if (!D.E || !D.has.formation || (D.E > MAX_EDGE_LABELS && S.edge < 0)) return;
      const N = D.N; const k = S.frame;
      ctx.font = '11px system-ui, "DejaVu Sans", sans-serif';
      ctx.textAlign = 'center';
      ctx.textBaseline = 'middle';
      for (let j = 0; j < D.E; j++) {
        if (D.E > MAX_EDGE_LABELS && j !== S.edge) continue;
        const e = D.scene.edges[j];
        const mx = (D.a.x[k * N + e.i] + D.a.x[k * N + e.j]) / 2;
        const my = (D.a.y[k * N + e.i] + D.a.y[k * N + e.j]) / 2;
        if (!inView(vis, mx, my, 0)) continue;
        const text = fmtSigned(D.a.error[k * D.E + j]);
        const w = ctx.measureText(text).width + 6;
        ctx.fillStyle = 'rgba(255,255,255,0.85)';
        ctx.fillRect(sx(mx) - w / 2, sy(my) - 8, w, 16);
        ctx.fillStyle = '#1f2937';
        ctx.fillText(text, sx(mx), sy(my));
      }
    }

    // The robot-frame drawing transform at pose (x, y, yaw): metres in, CSS pixels out.
    function robotTransform(x, y, yaw) {
      const dpr = canvas.width / cssW; const s = S.cam.scale;
      const c = Math.cos(yaw); const n = Math.sin(yaw);
      ctx.setTransform(dpr * s * c, -dpr * s * n, -dpr * s * n, -dpr * s * c, dpr * sx(x), dpr * sy(y));
    }
    function resetTransform() {
      const dpr = canvas.width / cssW;
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    }
    function shapePath(s) {
      ctx.beginPath();
      if (s.circle) ctx.arc(s.circle[0], s.circle[1], s.circle[2], 0, 2 * Math.PI);
      else {
        s.polygon.forEach(([px, py], n) => (n ? ctx.lineTo(px, py) : ctx.moveTo(px, py)));
        ctx.closePath();
      }
    }

    // The estimated pose: a dashed outline of the chassis and a heading line (under the robots).
    function drawGhosts(vis) {
      if (!D.has.estimate) return;
      const s = S.cam.scale;
      for (let i = 0; i < D.N; i++) {
        const ex = at('est_x', i); const ey = at('est_y', i); const eyaw = at('est_yaw', i);
        if (Number.isNaN(ex) || Number.isNaN(ey)) continue;
        const info = infoOf(i);
        if (!inView(vis, ex, ey, info.radius) || info.hl * s < TINY_ROBOT_PX) continue;
        robotTransform(ex, ey, eyaw);
        ctx.lineWidth = 1.3 / s;
        ctx.setLineDash([4 / s, 3 / s]);
        ctx.strokeStyle = css(darker(robotRgb(i), 0.65));
        for (const sh of info.shapes) {
          if (sh.role !== 'chassis') continue;
          shapePath(sh);
          ctx.stroke();
        }
        ctx.setLineDash([]);
        ctx.beginPath();
        ctx.moveTo(info.cx, info.cy);
        ctx.lineTo(info.cx + 1.3 * info.hl, info.cy);
        ctx.stroke();
        resetTransform();
      }
    }

    // The 2-sigma ellipse of each estimate's position, centred on it (over the robots: often smaller than they are).
    function drawEllipses(vis) {
      if (!D.has.covariance) return;
      const s = S.cam.scale;
      for (let i = 0; i < D.N; i++) {
        const ex = at('est_x', i); const ey = at('est_y', i);
        if (Number.isNaN(ex) || Number.isNaN(ey) || !inView(vis, ex, ey, infoOf(i).radius)) continue;
        const el = ellipse(at('est_cov_xx', i), at('est_cov_xy', i), at('est_cov_yy', i));
        const a = el.a * S.ellipseGain * s; const b = el.b * S.ellipseGain * s;
        if (!(a >= 1) || !isFinite(a)) continue;
        const rgb = robotRgb(i);
        ctx.beginPath();  // an outline only: the ellipses of a team overlap one another and the robots
        ctx.ellipse(sx(ex), sy(ey), a, Math.max(b, 0.5), -el.angle, 0, 2 * Math.PI);
        ctx.lineWidth = 3;
        ctx.strokeStyle = 'rgba(255,255,255,0.85)';
        ctx.stroke();
        ctx.lineWidth = 1.4;
        ctx.strokeStyle = css(darker(rgb, 0.6));
        ctx.stroke();
      }
    }

    function drawRobots(vis) {
      const s = S.cam.scale;
      let drawn = 0;
      for (let i = 0; i < D.N; i++) {
        const x = at('x', i); const y = at('y', i); const yaw = at('yaw', i);
        const info = infoOf(i);
        if (!inView(vis, x, y, info.radius)) continue;
        drawn++;
        const rgb = robotRgb(i);
        if (info.hl * s < TINY_ROBOT_PX || !info.shapes.length) {
          const r = Math.max(TINY_ROBOT_PX, (info.shapes.length ? info.hl : info.radius) * s);
          ctx.fillStyle = css(rgb);
          ctx.strokeStyle = css(darker(rgb, 0.55));
          ctx.lineWidth = 1;
          ctx.beginPath();
          ctx.arc(sx(x), sy(y), r, 0, 2 * Math.PI);
          ctx.fill();
          ctx.stroke();
          ctx.beginPath();
          ctx.moveTo(sx(x), sy(y));
          ctx.lineTo(sx(x) + Math.cos(yaw) * (r + 3), sy(y) - Math.sin(yaw) * (r + 3));
          ctx.stroke();
          continue;
        }
        robotTransform(x, y, yaw);
        ctx.lineWidth = 1.2 / s;
        for (const sh of info.shapes) {
          shapePath(sh);
          if (sh.role === 'wheel') { ctx.fillStyle = '#2b2f36'; ctx.strokeStyle = '#111'; }
          else if (sh.role === 'caster') { ctx.fillStyle = '#9ca3af'; ctx.strokeStyle = '#4b5563'; }
          else if (sh.role === 'chassis') { ctx.fillStyle = css(rgb); ctx.strokeStyle = css(darker(rgb, 0.55)); }
          else { ctx.fillStyle = css(rgb.map((v) => 0.5 + 0.5 * v)); ctx.strokeStyle = css(darker(rgb, 0.55)); }
          ctx.fill();
          ctx.stroke();
        }
        // Heading: a white arrowhead from the chassis centre towards its front (robot +x).
        ctx.fillStyle = '#ffffff';
        ctx.strokeStyle = css(darker(rgb, 0.45));
        ctx.beginPath();
        ctx.moveTo(info.cx + 0.85 * info.hl, info.cy);
        ctx.lineTo(info.cx + 0.05 * info.hl, info.cy + 0.45 * info.hw);
        ctx.lineTo(info.cx + 0.05 * info.hl, info.cy - 0.45 * info.hw);
        ctx.closePath();
        ctx.fill();
        ctx.stroke();
        resetTransform();
      }
      S.drawn.robots = drawn;
    }

    function drawLabels(vis) {
      ctx.font = '11px system-ui, "DejaVu Sans", sans-serif';
      ctx.textAlign = 'left';
      ctx.textBaseline = 'bottom';
      for (let i = 0; i < D.N; i++) {
        const info = infoOf(i);
        if (D.N > MAX_LABELLED_ROBOTS && info.radius * S.cam.scale < 14 && i !== S.robot) continue;
        const x = at('x', i); const y = at('y', i);
        if (!inView(vis, x, y, info.radius)) continue;
        const px = sx(x) + info.radius * S.cam.scale * 0.8 + 3;
        const py = sy(y) - info.radius * S.cam.scale * 0.8 - 1;
        ctx.lineWidth = 3;
        ctx.strokeStyle = 'rgba(255,255,255,0.9)';
        ctx.strokeText(D.scene.robots[i].name, px, py);
        ctx.fillStyle = css(darker(robotRgb(i), 0.7));
        ctx.fillText(D.scene.robots[i].name, px, py);
      }
    }

    function drawSelection() {
      if (S.robot < 0) return;
      const x = at('x', S.robot); const y = at('y', S.robot);
      const r = Math.max(TINY_ROBOT_PX, infoOf(S.robot).radius * S.cam.scale) + 5;
      ctx.lineWidth = 4;
      ctx.strokeStyle = 'rgba(255,255,255,0.95)';
      ctx.beginPath(); ctx.arc(sx(x), sy(y), r, 0, 2 * Math.PI); ctx.stroke();
      ctx.lineWidth = 2;
      ctx.strokeStyle = '#111827';
      ctx.beginPath(); ctx.arc(sx(x), sy(y), r, 0, 2 * Math.PI); ctx.stroke();
    }

    // Drawn back to front; a new kind of object (obstacles, events in space, ...) is one more entry.
    const LAYERS = [
      { id: 'grid', label: 'grid', draw: drawGrid },
      { id: 'paths', label: 'reference paths', draw: drawPaths },
      { id: 'trails', label: 'trails', draw: drawTrails },
      { id: 'edges', label: 'formation edges', draw: drawEdges },
      { id: 'beliefs', label: 'estimated poses (dashed)', draw: drawGhosts, needs: 'estimate' },
      { id: 'robots', label: 'robots', draw: drawRobots, fixed: true },
      { id: 'ellipses', label: '2σ ellipses of the estimates', draw: drawEllipses, needs: 'covariance' },
      { id: 'labels', label: 'labels', draw: (vis) => { drawLabels(vis); drawEdgeLabels(vis); } },
      { id: 'selection', label: 'selection', draw: drawSelection, fixed: true },
    ];

    function updateScaleBar() {
      const len = niceStep(110 / S.cam.scale);
      $('scalebar-line').style.width = (len * S.cam.scale).toFixed(1) + 'px';
      $('scalebar-text').textContent = fmtRound(len);
    }

    // ---- picking ----
    function pick(px, py) {
      let best = -1; let bestD = Infinity;
      for (let i = 0; i < D.N; i++) {
        const d = Math.hypot(sx(at('x', i)) - px, sy(at('y', i)) - py);
        const r = Math.max(8, infoOf(i).radius * S.cam.scale);
        if (d <= r && d < bestD) { best = i; bestD = d; }
      }
      if (best >= 0) return { robot: best };
      const N = D.N; const k = S.frame;
      for (let j = 0; j < D.E; j++) {
        const e = D.scene.edges[j];
        const ax = sx(D.a.x[k * N + e.i]); const ay = sy(D.a.y[k * N + e.i]);
        const bx = sx(D.a.x[k * N + e.j]); const by = sy(D.a.y[k * N + e.j]);
        const l2 = (bx - ax) ** 2 + (by - ay) ** 2;
        const u = l2 > 0 ? Math.max(0, Math.min(1, ((px - ax) * (bx - ax) + (py - ay) * (by - ay)) / l2)) : 0;
        const d = Math.hypot(ax + u * (bx - ax) - px, ay + u * (by - ay) - py);
        if (d <= 6 && d < bestD) { best = j; bestD = d; }
      }
      return best >= 0 ? { edge: best } : {};
    }

    function select(sel) {
      S.robot = sel && sel.robot !== undefined ? sel.robot : -1;
      S.edge = sel && sel.edge !== undefined ? sel.edge : -1;
      for (const el of document.querySelectorAll('.item.selected')) el.classList.remove('selected');
      const entry = S.robot >= 0 ? $('robot-' + S.robot) : S.edge >= 0 ? $('edge-' + S.edge) : null;
      if (entry) {
        entry.classList.add('selected');
        S.scrollTo = entry;  // once the readout below the lists shows the selection (and so has its height)
      }
      for (const p of plots) p.highlight();
      S.dirty = true;
    }

    // The name and a figure of what is under the pointer (a robot, else an edge).
    function hover(e) {
      const r = canvas.getBoundingClientRect();
      const px = e.clientX - r.left; const py = e.clientY - r.top;
      const hit = pick(px, py);
      const tip = $('tip');
      if (hit.robot === undefined && hit.edge === undefined) { tip.hidden = true; return; }
      if (hit.robot !== undefined) {
        const i = hit.robot;
        tip.textContent = D.scene.robots[i].name + (D.has.path_errors ? '  y_e ' + fmtSigned(at('y_e', i)) : '') +
          (D.has.estimate ? '  estimate off by ' + fmtLen(D.estErr[S.frame * D.N + i]) : '');
      } else {
        tip.textContent = 'edge ' + edgeName(hit.edge) + (D.has.formation ? '  error ' + fmtSigned(D.a.error[S.frame * D.E + hit.edge]) : '');
      }
      tip.hidden = false;
      tip.style.left = (px + 14) + 'px';
      tip.style.top = (py + 12) + 'px';
    }

    function bindCanvas() {
      let drag = null;
      canvas.addEventListener('pointerdown', (e) => {
        canvas.setPointerCapture(e.pointerId);
        drag = { x: e.clientX, y: e.clientY, cx: S.cam.cx, cy: S.cam.cy, moved: false };
      });
      canvas.addEventListener('pointermove', (e) => {
        if (!drag) { hover(e); return; }
        const dx = e.clientX - drag.x; const dy = e.clientY - drag.y;
        if (!drag.moved && Math.hypot(dx, dy) < 4) return;
        if (!drag.moved) { drag.moved = true; canvas.classList.add('dragging'); }
        S.follow = false;
        $('follow').checked = false;
        S.cam.cx = drag.cx - dx / S.cam.scale;
        S.cam.cy = drag.cy + dy / S.cam.scale;
        S.dirty = true;
      });
      canvas.addEventListener('pointerup', (e) => {
        if (drag && !drag.moved) {
          const r = canvas.getBoundingClientRect();
          select(pick(e.clientX - r.left, e.clientY - r.top));
        }
        drag = null;
        canvas.classList.remove('dragging');
      });
      canvas.addEventListener('wheel', (e) => {
        e.preventDefault();
        const r = canvas.getBoundingClientRect();
        const delta = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaY;
        zoomAt(e.clientX - r.left, e.clientY - r.top, Math.exp(-delta * 0.0015));
      }, { passive: false });
      canvas.addEventListener('dblclick', () => fit());
      canvas.addEventListener('pointerleave', () => { $('tip').hidden = true; });
      new ResizeObserver(resize).observe(canvas);
    }

    // ---- plots ----
    function seriesOpts(label, stroke, extra) {
      return Object.assign({ label, stroke, width: 1.4, points: { show: false }, spanGaps: false }, extra || {});
    }
    // A y range that does not blow a flat series up to uPlot's default 0..100 (an ideal estimator's error is 0).
    const yRange = (unit) => (u, min, max) => {
      const least = unit === '' ? 2 : unit === '1/s' ? 1 : 1e-3;  // the smallest span shown [the panel's unit]
      if (min === null || max === null || !isFinite(min) || !isFinite(max)) return [0, least];
      if (max - min < least) return [(min + max) / 2 - least / 2, (min + max) / 2 + least / 2];
      return uPlot.rangeNum(min, max, 0.1, true);
    };
    const legendValue = (unit) => (u, v) => {
      if (v === null || v === undefined) return '–';
      if (unit === 'm') return fmtLen(v);
      if (unit === 'rad') return v.toFixed(4);
      if (unit === '') return v.toFixed(0);
      return v.toFixed(1);
    };
    const nulls = (arr) => Array.from(arr, (v) => (Number.isNaN(v) ? null : v));
    const column = (arr, i, stride) => {
      const out = new Array(D.F);
      for (let k = 0; k < D.F; k++) {
        const v = arr[k * stride + i];
        out[k] = Number.isNaN(v) ? null : v;
      }
      return out;
    };
    const absRmsOver = (arr, stride) => {
      const out = new Array(D.F);
      for (let k = 0; k < D.F; k++) {
        const v = rms(arr, k * stride, stride);
        out[k] = Number.isNaN(v) ? null : v;
      }
      return out;
    };
    const small = (n) => n <= MAX_LINES;
    const edgeName = (j) => D.scene.robots[D.scene.edges[j].i].name + '–' + D.scene.robots[D.scene.edges[j].j].name;

    // Each panel: its title and unit, and series over the frames. A panel over robots or edges draws one
    // line each (up to MAX_LINES) or else the team's envelope, RMS and the selected one.
    function panelSpecs() {
      const specs = [];
      const stride = D.header.frames.stride;
      const envNote = stride > 1 ? 'max: over every recorded tick' : '';
      if (D.has.formation) {
        specs.push({
          id: 'formation', title: 'Formation error s_ij − s^R_ij', unit: 'm', over: 'edge', note: envNote,
          build() {
            if (small(D.E)) {
              return D.scene.edges.map((e, j) => ({ opts: seriesOpts(edgeName(j), EDGE_PALETTE[j % EDGE_PALETTE.length]), data: column(D.a.error, j, D.E), edge: j }));
            }
            return [
              { opts: seriesOpts('max |e| of all edges', '#d62728'), data: nulls(D.a.max_abs_error) },
              { opts: seriesOpts('RMS over edges', '#6b7280'), data: nulls(D.rmsErr) },
              { opts: seriesOpts('selected edge', '#111827', { width: 2 }), data: null, selectedEdge: (j) => column(D.a.error, j, D.E) },
            ];
          },
        });
      }
      if (D.has.path_errors) {
        specs.push({
          id: 'path', title: 'Path error', unit: 'm', over: 'robot', note: envNote,
          choices: [['y_e', 'y_e (across) [m]'], ['alpha_e', 'α_e (heading) [rad]'], ['x_e', 'x_e (along) [m]']],
          choice: 'y_e',
          build() {
            const c = this.choice;
            this.unit = c === 'alpha_e' ? 'rad' : 'm';
            if (small(D.N)) {
              return D.scene.robots.map((r, i) => ({ opts: seriesOpts(r.name, css(r.color)), data: column(D.a[c], i, D.N), robot: i }));
            }
            return [
              { opts: seriesOpts('max |' + c + '| of all robots', '#d62728'), data: nulls(D.a['max_abs_' + c]) },
              { opts: seriesOpts('RMS over robots', '#6b7280'), data: absRmsOver(D.a[c], D.N) },
              { opts: seriesOpts('selected robot', '#111827', { width: 2 }), data: null, selectedRobot: (i) => column(D.a[c], i, D.N) },
            ];
          },
        });
      }
      if (D.has.estimate) {
        specs.push({
          id: 'estimation', title: 'Estimation error |p̂ − p|', unit: 'm', over: 'robot', note: envNote,
          build() {
            if (small(D.N)) {
              return D.scene.robots.map((r, i) => ({ opts: seriesOpts(r.name, css(r.color)), data: column(D.estErr, i, D.N), robot: i }));
            }
            return [
              { opts: seriesOpts('max of all robots', '#d62728'), data: nulls(D.a.max_est_err) },
              { opts: seriesOpts('RMS over robots', '#6b7280'), data: absRmsOver(D.estErr, D.N) },
              { opts: seriesOpts('selected robot', '#111827', { width: 2 }), data: null, selectedRobot: (i) => column(D.estErr, i, D.N) },
            ];
          },
        });
      }
      if (D.has.ctrl_iter) {
        specs.push({
          id: 'iterations', title: 'Controller iterations per step', unit: '', over: null, note: '',
          build() {
            const stepped = uPlot.paths.stepped({ align: 1 });
            const out = [{ opts: seriesOpts('latest step', '#2563eb', { paths: stepped }), data: nulls(D.a.ctrl_iter) }];
            if (stride > 1) out.push({ opts: seriesOpts('max since the previous frame', '#93c5fd', { paths: stepped }), data: nulls(D.a.max_ctrl_iter) });
            return out;
          },
        });
      }
      if (D.has.msgs) {
        specs.push({
          id: 'messages', title: 'Messages sent', unit: '1/s', over: 'robot', note: 'per second, over the last ' + MSG_RATE_WINDOW_S + ' s',
          build() {
            const out = [{ opts: seriesOpts('team', '#374151', { width: 1.8 }), data: nulls(D.teamMsgRate) }];
            if (small(D.N)) {
              D.scene.robots.forEach((r, i) => out.push({ opts: seriesOpts(r.name, css(r.color)), data: column(D.msgRate, i, D.N), robot: i }));
            } else {
              out.push({ opts: seriesOpts('selected robot', '#111827', { width: 2 }), data: null, selectedRobot: (i) => column(D.msgRate, i, D.N) });
            }
            return out;
          },
        });
      }
      return specs;
    }

    let syncingScale = false;
    function makePanel(spec, host) {
      const el = document.createElement('div');
      el.className = 'panel';
      el.id = 'panel-' + spec.id;
      const head = document.createElement('div');
      head.className = 'head';
      const title = document.createElement('span');
      head.appendChild(title);
      if (spec.choices) {
        const sel = document.createElement('select');
        sel.id = 'choice-' + spec.id;
        for (const [v, label] of spec.choices) sel.add(new Option(label, v));
        sel.addEventListener('change', () => { spec.choice = sel.value; panel.rebuild(); });
        head.appendChild(sel);
      }
      const note = document.createElement('span');
      note.className = 'note';
      note.textContent = spec.note || '';
      head.appendChild(note);
      el.appendChild(head);
      const body = document.createElement('div');
      el.appendChild(body);
      host.appendChild(el);

      // The world's events (scene.json events[]): a dashed vertical line on the plot (red: a fault, blue: a
      // formation change).
      const drawEventLines = (u) => {
        const events = D.scene.events || [];
        if (!events.length) return;
        const plotCtx = u.ctx;
        plotCtx.save();
        plotCtx.lineWidth = Math.max(1, window.devicePixelRatio || 1);
        plotCtx.setLineDash([6, 4]);
        for (const ev of events) {
          const x = u.valToPos(ev.t, 'x', true);
          if (!(x >= u.bbox.left && x <= u.bbox.left + u.bbox.width)) continue;
          plotCtx.strokeStyle = ev.fault ? 'rgba(191, 31, 31, 0.8)' : 'rgba(31, 82, 178, 0.8)';
          plotCtx.beginPath();
          plotCtx.moveTo(x, u.bbox.top);
          plotCtx.lineTo(x, u.bbox.top + u.bbox.height);
          plotCtx.stroke();
        }
        plotCtx.restore();
      };

      const panel = {
        spec, el, u: null, series: [], now: null,
        rebuild() {
          const xr = this.u ? { min: this.u.scales.x.min, max: this.u.scales.x.max } : null;
          if (this.u) this.u.destroy();
          this.series = spec.build();
          title.textContent = spec.title + (spec.unit && !spec.choices ? ' [' + spec.unit + ']' : '');
          for (const s of this.series) s.opts.value = legendValue(spec.unit);
          const opts = {
            width: Math.max(200, host.clientWidth - 14), height: panelHeight(),
            series: [{ label: 't [s]', value: (u, v) => (v === null || v === undefined ? '–' : v.toFixed(3)) }].concat(this.series.map((s) => s.opts)),
            scales: { x: { time: false }, y: { range: yRange(spec.unit) } },
            axes: [{ size: 30 }, Object.assign({ size: 58, label: spec.unit ? '[' + spec.unit + ']' : '', labelSize: 14 },
              spec.unit === '' ? { incrs: [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000] } : {})],  // counts: whole ticks
            legend: { live: true },
            focus: { alpha: 0.22 },
            cursor: {
              sync: { key: 'formsim-view', setSeries: false },
              drag: { x: true, y: false, dist: 8 },
              focus: { prox: -1 },
            },
            hooks: {
              ready: [(u) => { if (!hoverPlot) u.setLegend({ idx: S.frame }); }],  // its first layout clears the legend
              draw: [drawEventLines],
              setScale: [(u, key) => {
                if (key !== 'x' || syncingScale) return;
                syncingScale = true;
                for (const p of plots) if (p.u && p.u !== u) p.u.setScale('x', { min: u.scales.x.min, max: u.scales.x.max });
                syncingScale = false;
                this.placeNow();
              }],
            },
          };
          const data = [Array.from(D.t)].concat(this.series.map((s) => s.data || new Array(D.F).fill(null)));
          this.u = new uPlot(opts, data, body);
          if (xr && xr.min !== undefined && xr.min !== null) this.u.setScale('x', xr);
          this.now = document.createElement('div');
          this.now.className = 'now';
          this.u.over.appendChild(this.now);
          bindPlotClicks(this);
          this.highlight();
          this.placeNow();
          this.showValues();
        },
        // The legend shows the values at the time cursor while the mouse is not over a plot.
        showValues() {
          if (this.u && !hoverPlot) this.u.setLegend({ idx: S.frame });
        },
        // The selection: its own line focused (small teams) or its data in the "selected" series.
        highlight() {
          if (!this.u) return;
          let focus = null;
          let dataChanged = false;
          this.series.forEach((s, n) => {
            if (s.robot !== undefined && s.robot === S.robot) focus = n + 1;
            if (s.edge !== undefined && s.edge === S.edge) focus = n + 1;
            if (s.selectedRobot || s.selectedEdge) {
              const want = s.selectedRobot ? (S.robot >= 0 ? s.selectedRobot(S.robot) : null) : (S.edge >= 0 ? s.selectedEdge(S.edge) : null);
              s.data = want;
              s.opts.label = s.selectedRobot ? (S.robot >= 0 ? D.scene.robots[S.robot].name : 'selected robot') : (S.edge >= 0 ? edgeName(S.edge) : 'selected edge');
              dataChanged = true;
            }
          });
          if (dataChanged) {
            this.series.forEach((s, n) => {
              const lab = this.u.root.querySelectorAll('.u-legend .u-series')[n + 1];
              if (!(s.selectedRobot || s.selectedEdge)) return;
              this.u.series[n + 1].label = s.opts.label;
              if (lab) lab.querySelector('.u-label').textContent = s.opts.label;
            });
            this.u.setData([this.u.data[0]].concat(this.series.map((s) => s.data || new Array(D.F).fill(null))), false);
            this.u.redraw();
          }
          this.u.setSeries(focus, { focus: true });
        },
        placeNow() {
          if (!this.u || !this.now) return;
          const t = D.t[S.frame];
          const x = this.u.valToPos(t, 'x');
          const inside = t >= this.u.scales.x.min && t <= this.u.scales.x.max;
          this.now.style.display = inside ? 'block' : 'none';
          this.now.style.left = x + 'px';
        },
        timeAt(clientX) {
          const r = this.u.over.getBoundingClientRect();
          return this.u.posToVal(clientX - r.left, 'x');
        },
        clientXOf(t) {
          const r = this.u.over.getBoundingClientRect();
          return r.left + this.u.valToPos(t, 'x');
        },
        resize() {
          if (this.u) this.u.setSize({ width: Math.max(200, host.clientWidth - 14), height: panelHeight() });
          this.placeNow();
        },
      };
      return panel;
    }

    function panelHeight() {
      const host = $('plots');
      const n = Math.max(1, plots.length);
      return Math.max(110, Math.min(260, Math.floor((host.clientHeight - 8) / n) - 64));
    }

    let hoverPlot = false;
    function bindPlotClicks(panel) {
      const over = panel.u.over;
      let down = null;
      over.addEventListener('pointerenter', () => { hoverPlot = true; });
      over.addEventListener('pointerleave', () => {
        hoverPlot = false;
        setTimeout(() => { for (const p of plots) p.showValues(); }, 0);
      });
      over.addEventListener('pointerdown', (e) => { down = { x: e.clientX, y: e.clientY }; });
      over.addEventListener('pointerup', (e) => {
        if (down && Math.hypot(e.clientX - down.x, e.clientY - down.y) < 5) seekTime(panel.timeAt(e.clientX));
        down = null;
      });
    }

    function buildPlots() {
      const host = $('plots');
      const specs = panelSpecs();
      if (!specs.length) {
        const p = document.createElement('div');
        p.className = 'panel empty';
        p.textContent = 'This run recorded no formation, path or estimation errors to plot.';
        host.appendChild(p);
        return;
      }
      for (const spec of specs) plots.push(makePanel(spec, host));
      for (const p of plots) p.rebuild();
      new ResizeObserver(() => { for (const p of plots) p.resize(); }).observe(host);
    }

    // ---- side lists ----
    function summaryRobot(i) { return (D.summary.robots || [])[i] || {}; }
    function summaryEdge(j) { return (D.summary.edges || [])[j] || {}; }
    function edgeRms(j) {
      const f = summaryEdge(j).formation_error_m;
      return f && typeof f.rms_last_10s === 'number' ? f.rms_last_10s : NaN;
    }
    function buildLists() {
      $('robot-count').textContent = '(' + D.N + ')';
      $('edge-count').textContent = '(' + D.E + ')';
      const yeRms = (i) => {
        const s = summaryRobot(i);
        return s.y_e_m && typeof s.y_e_m.rms_last_10s === 'number' ? s.y_e_m.rms_last_10s : NaN;
      };
      const robotItems = D.scene.robots.map((r, i) => listItem('robot-' + i, css(r.color), r.name,
        Number.isNaN(yeRms(i)) ? '' : 'y_e ' + fmtLen(yeRms(i)), 'y_e RMS over the last 10 s (summary.json)', () => select({ robot: i })));
      const fillRobots = () => {
        const order = D.scene.robots.map((r, i) => i);
        if ($('robot-sort').value === 'worst') order.sort((p, q) => (yeRms(q) || 0) - (yeRms(p) || 0));
        $('robot-list').replaceChildren(...order.map((i) => robotItems[i]));
      };
      $('robot-sort').addEventListener('change', fillRobots);
      fillRobots();
      $('robot-filter').addEventListener('input', () => {
        const q = $('robot-filter').value.trim().toLowerCase();
        D.scene.robots.forEach((r, i) => { $('robot-' + i).hidden = q !== '' && !r.name.toLowerCase().includes(q); });
      });
      const fillEdges = () => {
        const el = $('edge-list');
        el.textContent = '';
        const order = D.scene.edges.map((e, j) => j);
        if ($('edge-sort').value === 'worst') order.sort((p, q) => (edgeRms(q) || 0) - (edgeRms(p) || 0));
        for (const j of order) {
          const v = edgeRms(j);
          const it = listItem('edge-' + j, small(D.E) ? EDGE_PALETTE[j % EDGE_PALETTE.length] : '#9ca3af', edgeName(j),
            Number.isNaN(v) ? '' : 'RMS ' + fmtLen(v), '|error| RMS over the last 10 s (summary.json)', () => select({ edge: j }));
          if (j === S.edge) it.classList.add('selected');
          el.appendChild(it);
        }
      };
      $('edge-sort').addEventListener('change', fillEdges);
      fillEdges();
    }
    function listItem(id, colour, name, figure, figureTitle, onClick) {
      const el = document.createElement('div');
      el.className = 'item';
      el.id = id;
      el.setAttribute('role', 'option');
      el.innerHTML = '<span class="swatch"></span><span class="name"></span><span class="figure"></span>';
      el.children[0].style.background = colour;
      el.children[1].textContent = name;
      el.children[2].textContent = figure;
      el.children[2].title = figureTitle;
      el.addEventListener('click', onClick);
      return el;
    }

    // ---- readouts: the clock, the time on the view, the values at the cursor (side bar) ----
    function updateReadouts() {
      S.hudFrame = S.frame;
      S.hudSel = S.robot + ',' + S.edge;
      const k = S.frame;
      const stride = D.header.frames.stride;
      $('clock').textContent = 't = ' + fmtTime(D.t[k]) + ' / ' + fmtTime(D.t[D.F - 1]) + '   tick ' + D.tick[k] +
        (stride > 1 ? '   (1 frame in ' + stride + ' ticks)' : '');
      $('hud').textContent = 't = ' + fmtTime(D.t[k]);
      const rows = ['<div class="time">t = ' + fmtTime(D.t[k]) + '</div>'];
      if (S.robot >= 0) rows.push(robotHud(S.robot));
      if (S.edge >= 0) rows.push(edgeHud(S.edge));
      rows.push(teamHud());
      $('readout').innerHTML = rows.join('');
      if (S.scrollTo) {  // the selected entry in the middle of its list (the page itself never scrolls)
        const list = S.scrollTo.parentElement;
        list.scrollTop = S.scrollTo.offsetTop - list.offsetTop - (list.clientHeight - S.scrollTo.offsetHeight) / 2;
        S.scrollTo = null;
      }
      for (const p of plots) p.showValues();
      if (!S.playing) writeHash();
    }

    // The moment and the selection in the address (view.html#t=14.2&robot=r2 or &edge=1), to come back to
    // or to send: read when the page opens, kept up to date while paused.
    function readHash() {
      const q = new URLSearchParams(window.location.hash.slice(1));
      if (q.has('t') && isFinite(Number(q.get('t')))) seekTime(Number(q.get('t')) + 1e-9);
      const robot = D.scene.robots.findIndex((r) => r.name === q.get('robot'));
      const edge = Number(q.get('edge'));
      if (robot >= 0) select({ robot });
      else if (q.has('edge') && Number.isInteger(edge) && edge >= 0 && edge < D.E) select({ edge });
    }
    function writeHash() {
      let h = '#t=' + D.t[S.frame].toFixed(3);
      if (S.robot >= 0) h += '&robot=' + encodeURIComponent(D.scene.robots[S.robot].name);
      if (S.edge >= 0) h += '&edge=' + S.edge;
      if (h === window.location.hash) return;
      try {
        window.location.replace(h);  // a fragment: no reload, no history entry
      } catch {
        S.noHash = true;  // some browsers refuse it for file:// pages; the page works without
      }
    }
    const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);
    const row = (html, attrs) => '<div class="row"' + (attrs || '') + '>' + html + '</div>';
    function robotHud(i) {
      const r = D.scene.robots[i];
      const out = ['<div class="title"><span class="swatch" style="background:' + css(r.color) + '"></span>' + esc(r.name) + '</div>'];
      out.push(row('x ' + fmtNum(at('x', i), 4) + ' m, y ' + fmtNum(at('y', i), 4) + ' m, yaw ' + fmtNum(at('yaw', i), 3) + ' rad'));
      if (D.has.estimate) {
        let line = 'estimate off by ' + fmtLen(D.estErr[S.frame * D.N + i]);
        if (D.has.covariance) {
          const el = ellipse(at('est_cov_xx', i), at('est_cov_xy', i), at('est_cov_yy', i));
          line += ' (2σ ' + fmtLen(el.a) + ' × ' + fmtLen(el.b) + ')';
        }
        out.push(row(line));
      }
      if (D.has.path_errors) {
        out.push(row('x_e ' + fmtSigned(at('x_e', i)) + ', y_e ' + fmtSigned(at('y_e', i)) + ', α_e ' + fmtNum(at('alpha_e', i), 4) + ' rad'));
      }
      if (D.has.ctrl_iter) out.push(row('controller iterations ' + fmtNum(D.a.ctrl_iter[S.frame], 0)));
      if (D.has.msgs) out.push(row('messages sent ' + fmtNum(D.msgRate[S.frame * D.N + i], 1) + ' /s'));
      return out.join('');
    }
    function edgeHud(j) {
      const e = D.scene.edges[j];
      const err = D.has.formation ? D.a.error[S.frame * D.E + j] : NaN;
      return '<div class="title">edge ' + esc(edgeName(j)) + '</div>' +
        row('error ' + fmtSigned(err) + ' (desired ' + fmtLen(e.desired_m) + ')', ' data-edge="' + j + '" data-error="' + err + '"');
    }
    function teamHud() {
      const out = [];
      const k = S.frame;
      if (D.has.formation && D.E) {
        const order = D.scene.edges.map((e, j) => j);
        const err = (j) => D.a.error[k * D.E + j];
        let list = order;
        if (D.E > MAX_HUD_EDGES) list = order.slice().sort((p, q) => Math.abs(err(q) || 0) - Math.abs(err(p) || 0)).slice(0, MAX_HUD_EDGES);
        out.push('<div class="title">' + (D.E > MAX_HUD_EDGES ? 'worst ' + MAX_HUD_EDGES + ' of ' + D.E + ' edges' : 'edges') + '</div>');
        for (const j of list) {
          out.push(row('<span class="swatch" style="background:' + errorColour(Math.abs(err(j)) / S.errScale) + '"></span>' +
            esc(edgeName(j)) + ' ' + fmtSigned(err(j)), ' data-edge="' + j + '" data-error="' + err(j) + '"'));
        }
        out.push(row('RMS over edges ' + fmtLen(D.rmsErr[k])));
      }
      if (D.has.estimate && D.N) {
        let worst = 0;
        for (let i = 1; i < D.N; i++) if (D.estErr[k * D.N + i] > D.estErr[k * D.N + worst]) worst = i;
        out.push(row('worst estimate ' + fmtLen(D.estErr[k * D.N + worst]) + ' (' + esc(D.scene.robots[worst].name) + ')'));
      }
      if (D.has.ctrl_iter && S.robot < 0) out.push(row('controller iterations ' + fmtNum(D.a.ctrl_iter[k], 0)));
      return out.join('');
    }

    // ---- header, legend, events, controls ----
    function buildChrome() {
      const run = D.run;
      const world = (run.world_file || '').split('/').pop();
      $('run-title').textContent = D.header.name;
      const facts = [];
      if (world) facts.push(world);
      if (run.seed !== undefined) facts.push('seed ' + run.seed);
      if (run.controller && run.controller.type) facts.push(run.controller.type);
      facts.push(D.N + (D.N === 1 ? ' robot' : ' robots'));
      facts.push(fmtNum(D.t[D.F - 1] - D.t[0], 1) + ' s');
      const verdict = D.summary.verdict && D.summary.verdict.status;
      if (verdict) facts.push(verdict.replace('_', ' '));
      if (run.formsim_version) facts.push('formsim ' + run.formsim_version);
      $('run-facts').textContent = facts.join(' · ');
      if (D.header.status !== 'complete') {
        const b = $('banner');
        b.hidden = false;
        b.textContent = 'run ' + D.header.status + (run.error ? ': ' + run.error : '') + ' — data up to t = ' + fmtTime(D.t[D.F - 1]);
        b.title = b.textContent;
      }
      $('slider').max = String(D.F - 1);
      $('slider').addEventListener('input', () => { seekFrame(Number($('slider').value)); });
      $('play').addEventListener('click', () => (S.playing ? pause() : play()));
      $('speed').addEventListener('change', () => setSpeed(Number($('speed').value)));
      $('loop').addEventListener('change', () => { S.loop = $('loop').checked; });
      $('fit').addEventListener('click', fit);
      $('follow').addEventListener('change', () => { S.follow = $('follow').checked; S.dirty = true; });
      $('trail').addEventListener('change', () => { S.trailS = Number($('trail').value); S.dirty = true; });
      $('ellipse-gain').addEventListener('change', () => { S.ellipseGain = Number($('ellipse-gain').value); S.dirty = true; });
      $('error-scale').addEventListener('change', () => { setErrorScale(Number($('error-scale').value)); });
      $('help-button').addEventListener('click', () => { $('help').hidden = !$('help').hidden; });
      $('help-close').addEventListener('click', () => { $('help').hidden = true; });
      const ll = $('layer-list');
      for (const layer of LAYERS) {
        if (layer.fixed || (layer.needs && !D.has[layer.needs])) continue;
        const label = document.createElement('label');
        const box = document.createElement('input');
        box.type = 'checkbox';
        box.checked = S.layers[layer.id] !== false;
        box.addEventListener('change', () => { S.layers[layer.id] = box.checked; S.dirty = true; });
        label.appendChild(box);
        label.appendChild(document.createTextNode(' ' + layer.label));
        ll.appendChild(label);
      }
      if (!D.has.covariance) $('ellipse-gain').parentElement.hidden = true;
      const symbols = [];
      if (D.has.estimate) symbols.push('dashed outline: estimated pose' + (D.has.covariance ? '; ellipse: its 2σ' : ''));
      if (D.scene.paths.length) symbols.push('thin circles and lines: reference paths');
      $('legend-symbols').innerHTML = symbols.map((s) => '<div>' + esc(s) + '</div>').join('');
      if (!D.E) $('legend').querySelectorAll('.legend-row, #colour-bar, #colour-ticks').forEach((n) => { n.hidden = true; });
      setErrorScale(S.errScale);
      buildEvents();
    }
    function setErrorScale(v) {
      S.errScale = v;
      $('error-scale').value = String(v);
      const stops = [0, 0.25, 0.5, 0.75, 1].map((f) => errorColour(f) + ' ' + (f * 100) + '%');
      $('colour-bar').style.background = 'linear-gradient(to right, ' + stops.join(', ') + ')';
      $('tick-mid').textContent = fmtRound(v / 2);
      $('tick-max').textContent = '≥ ' + fmtRound(v);
      S.dirty = true;
      S.hudFrame = -1;
    }
    // The world's events (scene.json events[]: t, label, action, robot, fault): marks on the time line, a
    // fault red and a formation change blue (as the plots' lines); a click goes there and selects its robot.
    function buildEvents() {
      const events = (D.scene.events || []).filter((e) => e && typeof e.t === 'number');
      const t0 = D.t[0]; const t1 = D.t[D.F - 1];
      for (const ev of events) {
        if (ev.t < t0 || ev.t > t1) continue;  // after the end of what was recorded (an interrupted run)
        const m = document.createElement('div');
        m.className = 'event' + (ev.fault ? ' fault' : ' change');
        m.style.left = (100 * (ev.t - t0) / Math.max(t1 - t0, 1e-9)) + '%';
        const who = typeof ev.robot === 'number' && ev.robot >= 0 && ev.robot < D.N ? ' (' + D.scene.robots[ev.robot].name + ')' : '';
        m.title = 't = ' + fmtTime(ev.t) + ': ' + (ev.label || ev.action || 'event') + who;
        m.addEventListener('click', () => {
          seekTime(ev.t);
          if (typeof ev.robot === 'number' && ev.robot >= 0 && ev.robot < D.N) select({ robot: ev.robot });
        });
        $('events').appendChild(m);
      }
    }

    function bindKeys() {
      document.addEventListener('keydown', (e) => {
        const tag = e.target && e.target.tagName;
        if ((tag === 'INPUT' && e.target.type !== 'range' && e.target.type !== 'checkbox') || tag === 'SELECT' || tag === 'TEXTAREA') return;
        const stepBy = (sign) => {
          if (e.shiftKey || e.altKey) seekTime(D.t[S.frame] + sign * (e.altKey ? 10 : 1) + (sign > 0 ? 1e-9 : 0));
          else seekFrame(S.frame + sign);
        };
        let handled = true;
        switch (e.key) {
          case ' ': S.playing ? pause() : play(); break;
          case 'ArrowRight': pause(); stepBy(1); break;
          case 'ArrowLeft': pause(); stepBy(-1); break;
          case 'Home': seekFrame(0); break;
          case 'End': seekFrame(D.F - 1); break;
          case '+': case '=': stepSpeed(1); break;
          case '-': case '_': stepSpeed(-1); break;
          case 'f': case 'F': fit(); break;
          case 'c': case 'C': S.follow = !S.follow; $('follow').checked = S.follow; S.dirty = true; break;
          case ']': select({ robot: (S.robot + 1) % D.N }); break;
          case '[': select({ robot: (S.robot <= 0 ? D.N : S.robot) - 1 }); break;
          case 'Escape': select({}); $('help').hidden = true; break;
          case '?': $('help').hidden = !$('help').hidden; break;
          default: handled = false;
        }
        if (handled) e.preventDefault();
      });
    }

    // ---- start ----
    const times = {};
    const lap = (name, t0) => { times[name] = performance.now() - t0; return performance.now(); };
    let t0 = performance.now();
    buildChrome();
    buildLists();
    bindCanvas();
    bindKeys();
    resize();
    fit();
    t0 = lap('chrome_ms', t0);
    buildPlots();
    t0 = lap('plots_ms', t0);
    readHash();
    draw();
    updateReadouts();
    lap('first_draw_ms', t0);
    requestAnimationFrame(loop);

    // What tests and the console can ask (docs/viewer.md, "Scripting the page").
    return {
      version: DATA_VERSION,
      frames: D.F, robots: D.N, edges: D.E, stride: D.header.frames.stride, times,
      seek: seekTime, seekFrame, play, pause, setSpeed, select, fit,
      plotIds: () => plots.map((p) => p.spec.id),
      plotTimeAt: (id, clientX) => plots.find((p) => p.spec.id === id).timeAt(clientX),
      plotClientX: (id, t) => plots.find((p) => p.spec.id === id).clientXOf(t),
      plotRect: (id) => plots.find((p) => p.spec.id === id).u.over.getBoundingClientRect().toJSON(),
      plotSeries: (id) => { const p = plots.find((q) => q.spec.id === id); return p.u.series.slice(1).map((s) => ({ label: s.label, alpha: s.alpha === undefined ? 1 : s.alpha })); },
      worldToClient: (x, y) => {
        const r = canvas.getBoundingClientRect();
        return { x: r.left + sx(x), y: r.top + sy(y) };
      },
      state: () => {
        const k = S.frame;
        const pick1 = (name) => (D.a[name] ? Array.from(D.a[name].subarray(k * D.N, (k + 1) * D.N)) : null);
        return {
          frame: k, t: D.t[k], tick: D.tick[k], playing: S.playing, speed: S.speed,
          selectedRobot: S.robot, selectedEdge: S.edge, follow: S.follow,
          robotsDrawn: S.drawn.robots, edgesDrawn: S.drawn.edges, camera: Object.assign({}, S.cam),
          x: pick1('x'), y: pick1('y'), yaw: pick1('yaw'), est_x: pick1('est_x'), est_y: pick1('est_y'),
          edgeErrors: D.has.formation ? Array.from(D.a.error.subarray(k * D.E, (k + 1) * D.E)) : [],
        };
      },
    };
  }

  function showFatal(err) {
    const el = $('fatal');
    el.hidden = false;
    el.textContent = 'formsim view could not show this run:\n' + (err && err.message ? err.message : String(err));
  }

  function start() {
    const t0 = performance.now();
    try {
      const D = readData();
      const readMs = performance.now() - t0;
      const api = Viewer(D);
      api.times.read_ms = readMs;
      api.loadMs = performance.now() - t0;   // this script's own work [ms]
      api.readyAt = performance.now();       // since the navigation started [ms]
      api.ready = true;
      window.formsimView = api;
      document.documentElement.dataset.ready = 'true';
    } catch (err) {
      showFatal(err);
      throw err;
    }
  }

  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
  else start();
})();
