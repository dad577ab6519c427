// The replay page of `etdmpc view` (docs/viewer.md): a map of the flight and, under it, the
// series per update instant, on one time cursor. Plain Canvas 2D, no libraries: the page must
// work offline and from a file. The data element holds what bench/replay_view.cpp wrote
// (schema etdmpc.view/1); window.etdmpcView is the interface scripts and tests use.
(function () {
  'use strict';

  var scriptStart = performance.now();
  var errorBox = document.getElementById('error');
  function fail(message) {
    errorBox.style.display = 'block';
    errorBox.textContent = 'The replay cannot be shown: ' + message;
  }
  window.addEventListener('error', function (e) { fail(e.message); });

  var D = JSON.parse(document.getElementById('etdmpc-data').textContent);
  if (D.schema !== 'etdmpc.view/1') {
    fail('its data is ' + D.schema + ', this page reads etdmpc.view/1');
    return;
  }
  var N = D.ids.length;
  var T = D.times.length;
  var times = D.times;
  var t0 = times[0];
  var tEnd = times[T - 1];

  // Bits of D.flags[i][k] (bench/replay_view.cpp); the deciding condition's index + 1 is above.
  var SOLVED = 1, AVOIDING = 2, DEFERRED = 4, SILENT = 8, LOST = 16, FAILED = 32, COND_SHIFT = 8;

  // Level of detail: above this many UAVs trails, slots and markers are drawn in one colour as
  // one path each, ids are not written and glyphs are smaller (docs/viewer.md).
  var MANY = 200;
  var many = N > MANY;

  // ---- colours -------------------------------------------------------------------------------
  function hslToRgb(h, s, l) {
    var c = (1 - Math.abs(2 * l - 1)) * s;
    var hp = h / 60;
    var x = c * (1 - Math.abs((hp % 2) - 1));
    var r = 0, g = 0, b = 0;
    if (hp < 1) { r = c; g = x; } else if (hp < 2) { r = x; g = c; }
    else if (hp < 3) { g = c; b = x; } else if (hp < 4) { g = x; b = c; }
    else if (hp < 5) { r = x; b = c; } else { r = c; b = x; }
    var m = l - c / 2;
    return [Math.round((r + m) * 255), Math.round((g + m) * 255), Math.round((b + m) * 255)];
  }
  // Hues a golden angle apart, so that neighbours in file order never look alike.
  var colors = [];
  var colorText = [];
  for (var i = 0; i < N; i++) {
    var rgb = hslToRgb((i * 137.508) % 360, 0.75, 0.45);
    colors.push(rgb);
    colorText.push('rgb(' + rgb[0] + ',' + rgb[1] + ',' + rgb[2] + ')');
  }
  var conditionColors = {
    initial: '#8c8c8c', always: '#4d4d4d', E1: '#1f77b4', E2: '#17becf', E3: '#2ca02c',
    E4: '#d62728', E5: '#9467bd', E6: '#e377c2'
  };
  var spare = ['#bcbd22', '#8c564b', '#ff7f0e', '#7f7f7f', '#393b79', '#637939'];
  var condColor = D.conditions.map(function (c, k) {
    return conditionColors[c] || spare[k % spare.length];
  });

  // ---- time ----------------------------------------------------------------------------------
  /// The instant k with times[k] <= t < times[k + 1] and the weight of k + 1.
  function instantAt(t) {
    if (t <= t0) return { k: 0, w: 0 };
    if (t >= tEnd) return { k: T - 1, w: 0 };
    var lo = 0, hi = T - 1;
    while (hi - lo > 1) {
      var mid = (lo + hi) >> 1;
      if (times[mid] <= t) lo = mid; else hi = mid;
    }
    return { k: lo, w: (t - times[lo]) / (times[lo + 1] - times[lo]) };
  }
  // Between two instants positions are interpolated linearly (the record holds the states only
  // at the update instants); at an instant they are the record's numbers exactly.
  function lerp(a, k, w) { return w === 0 ? a[k] : a[k] + w * (a[k + 1] - a[k]); }
  function lerpAngle(a, k, w) {
    if (w === 0) return a[k];
    var d = a[k + 1] - a[k];
    d = Math.atan2(Math.sin(d), Math.cos(d));
    return a[k] + w * d;
  }

  var now = t0;
  var playing = false;
  var drawnX = new Float64Array(N), drawnY = new Float64Array(N), drawnH = new Float64Array(N);
  var slotX = new Float64Array(N), slotY = new Float64Array(N);
  var current = { k: 0, w: 0 };

  function computePositions() {
    current = instantAt(now);
    var k = current.k, w = current.w;
    for (var i = 0; i < N; i++) {
      drawnX[i] = lerp(D.x[i], k, w);
      drawnY[i] = lerp(D.y[i], k, w);
      drawnH[i] = lerpAngle(D.heading[i], k, w);
      slotX[i] = lerp(D.slot_x[i], k, w);
      slotY[i] = lerp(D.slot_y[i], k, w);
    }
  }
  function lost(i, k) { return (D.flags[i][k] & LOST) !== 0; }
  function formationCentre() {
    var sx = 0, sy = 0, n = 0;
    for (var i = 0; i < N; i++) {
      if (lost(i, current.k)) continue;
      sx += drawnX[i]; sy += drawnY[i]; n++;
    }
    return n ? [sx / n, sy / n] : [drawnX[0], drawnY[0]];
  }

  // ---- the map's view ------------------------------------------------------------------------
  var map = document.getElementById('map');
  var mctx = map.getContext('2d');
  var W = 1, H = 1, dpr = 1;
  var view = { cx: 0, cy: 0, s: 1 };  // world centre (m) and pixels per metre
  var follow = 'formation';           // 'formation', 'none' or a UAV's index

  function worldToPixel(x, y) {
    return [W / 2 + (x - view.cx) * view.s, H / 2 - (y - view.cy) * view.s];
  }
  function pixelToWorld(px, py) {
    return [view.cx + (px - W / 2) / view.s, view.cy - (py - H / 2) / view.s];
  }

  function fitBox(x0, y0, x1, y1) {
    var w = Math.max(x1 - x0, 1), h = Math.max(y1 - y0, 1);
    view.s = Math.min(W / w, H / h) / 1.15;
    view.cx = (x0 + x1) / 2;
    view.cy = (y0 + y1) / 2;
  }
  /// The formation as it is now (and where its slots are), with at least 300 m across.
  function fitFormation() {
    var c = formationCentre();
    var r = 150;
    for (var i = 0; i < N; i++) {
      if (lost(i, current.k)) continue;
      r = Math.max(r, Math.abs(drawnX[i] - c[0]), Math.abs(drawnY[i] - c[1]),
                   Math.abs(slotX[i] - c[0]), Math.abs(slotY[i] - c[1]));
    }
    fitBox(c[0] - r, c[1] - r, c[0] + r, c[1] + r);
    if (follow === 'none') follow = 'formation';
    syncFollow();
  }
  /// The reference, the zones and every UAV at every 10th instant.
  function fitFlight() {
    var x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    function add(x, y) {
      x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y);
    }
    for (var k = 0; k < D.reference.x.length; k++) add(D.reference.x[k], D.reference.y[k]);
    D.zones.forEach(function (z) {
      add(z.x - z.d_safe, z.y - z.d_safe); add(z.x + z.d_safe, z.y + z.d_safe);
    });
    var stride = Math.max(1, Math.floor(T / 20));
    for (var i = 0; i < N; i++) {
      for (k = 0; k < T; k += stride) add(D.x[i][k], D.y[i][k]);
      add(D.x[i][T - 1], D.y[i][T - 1]);
    }
    fitBox(x0, y0, x1, y1);
    follow = 'none';
    syncFollow();
  }

  // ---- drawing the map -----------------------------------------------------------------------
  // Many UAVs: links start hidden, the costliest layer of a frame (thousands of long
  // antialiased lines); the checkbox shows them.
  var opts = { links: !many, slots: true, markers: true, labels: true, trail: 30 };

  function resize() {
    dpr = window.devicePixelRatio || 1;
    W = Math.max(1, map.clientWidth);
    H = Math.max(1, map.clientHeight);
    map.width = Math.round(W * dpr);
    map.height = Math.round(H * dpr);
    charts.width = Math.round(charts.clientWidth * dpr);
    charts.height = Math.round(chartHeight * dpr);
    chartCache = null;
  }

  function inView(px, py, margin) {
    return px > -margin && py > -margin && px < W + margin && py < H + margin;
  }

  function drawZones(ctx) {
    D.zones.forEach(function (z) {
      var p = worldToPixel(z.x, z.y);
      ctx.beginPath();
      ctx.arc(p[0], p[1], z.R * view.s, 0, 2 * Math.PI);
      ctx.fillStyle = 'rgba(220,40,40,0.16)';
      ctx.fill();
      ctx.strokeStyle = 'rgba(200,30,30,0.9)';
      ctx.lineWidth = 1.5;
      ctx.setLineDash([]);
      ctx.stroke();
      ctx.beginPath();
      ctx.arc(p[0], p[1], z.d_safe * view.s, 0, 2 * Math.PI);
      ctx.setLineDash([6, 4]);
      ctx.strokeStyle = 'rgba(200,30,30,0.6)';
      ctx.lineWidth = 1;
      ctx.stroke();
      ctx.setLineDash([]);
    });
  }

  function drawReference(ctx) {
    var rx = D.reference.x, ry = D.reference.y;
    ctx.beginPath();
    for (var k = 0; k < rx.length; k++) {
      var p = worldToPixel(rx[k], ry[k]);
      if (k === 0) ctx.moveTo(p[0], p[1]); else ctx.lineTo(p[0], p[1]);
    }
    ctx.strokeStyle = 'rgba(120,120,120,0.7)';
    ctx.lineWidth = 2;
    ctx.setLineDash([8, 5]);
    ctx.stroke();
    ctx.setLineDash([]);
    // The planned formation centre now (the reference moved by the passage plan).
    var c = worldToPixel(lerp(D.center.x, current.k, current.w),
                         lerp(D.center.y, current.k, current.w));
    ctx.beginPath();
    ctx.moveTo(c[0] - 7, c[1]); ctx.lineTo(c[0] + 7, c[1]);
    ctx.moveTo(c[0], c[1] - 7); ctx.lineTo(c[0], c[1] + 7);
    ctx.strokeStyle = '#555';
    ctx.lineWidth = 1.5;
    ctx.stroke();
  }

  /// The first instant a trail (and its markers) shows at the current time.
  function trailStart() {
    if (!isFinite(opts.trail)) return 0;
    return instantAt(now - opts.trail).k;
  }

  function drawTrails(ctx) {
    var k0 = trailStart(), k1 = current.k;
    // Many UAVs: one path, every stride-th instant, so a frame stays a few thousand segments.
    var stride = many ? Math.max(1, Math.ceil((k1 - k0) * N / 40000)) : 1;
    if (many) ctx.beginPath();
    for (var i = 0; i < N; i++) {
      if (!many) ctx.beginPath();
      var p = worldToPixel(D.x[i][k0], D.y[i][k0]);
      ctx.moveTo(p[0], p[1]);
      for (var k = k0 + stride; k <= k1; k += stride) {
        p = worldToPixel(D.x[i][k], D.y[i][k]);
        ctx.lineTo(p[0], p[1]);
      }
      p = worldToPixel(drawnX[i], drawnY[i]);
      ctx.lineTo(p[0], p[1]);
      if (!many) {
        ctx.strokeStyle = colorText[i];
        ctx.globalAlpha = 0.55;
        ctx.lineWidth = 1.5;
        ctx.stroke();
      }
    }
    if (many) {
      ctx.strokeStyle = 'rgba(60,60,60,0.25)';
      ctx.lineWidth = 1;
      ctx.stroke();
    }
    ctx.globalAlpha = 1;
  }

  /// Solves (a dot in the deciding condition's colour), failed solves (a black x), escape turns
  /// (an orange ring), deferred decisions (a grey square) over the trail's time; faults (a
  /// magenta X where each began) whenever they have begun.
  function drawMarkers(ctx) {
    var k0 = trailStart(), k1 = current.k;
    var dots = D.conditions.map(function () { return []; });
    var escape = [], deferred = [], failed = [];
    for (var i = 0; i < N; i++) {
      var f = D.flags[i];
      for (var k = k0; k <= k1; k++) {
        var fk = f[k];
        if (fk === 0) continue;
        var p = worldToPixel(D.x[i][k], D.y[i][k]);
        if (!inView(p[0], p[1], 10)) continue;
        if (fk & SOLVED) dots[(fk >> COND_SHIFT) - 1].push(p);
        if (fk & FAILED) failed.push(p);
        if (fk & AVOIDING) escape.push(p);
        if (fk & DEFERRED) deferred.push(p);
      }
    }
    // Many UAVs: squares, which a software canvas fills about three times faster than discs.
    var r = many ? 1.5 : 2.5;
    dots.forEach(function (list, c) {
      if (!list.length) return;
      ctx.beginPath();
      list.forEach(function (p) {
        if (many) { ctx.rect(p[0] - r, p[1] - r, 2 * r, 2 * r); return; }
        ctx.moveTo(p[0] + r, p[1]); ctx.arc(p[0], p[1], r, 0, 2 * Math.PI);
      });
      ctx.fillStyle = condColor[c];
      ctx.fill();
    });
    ctx.lineWidth = 1.5;
    if (escape.length) {
      ctx.beginPath();
      escape.forEach(function (p) {
        ctx.moveTo(p[0] + 5, p[1]); ctx.arc(p[0], p[1], 5, 0, 2 * Math.PI);
      });
      ctx.strokeStyle = '#ff7f0e';
      ctx.stroke();
    }
    if (deferred.length) {
      ctx.beginPath();
      deferred.forEach(function (p) { ctx.rect(p[0] - 3.5, p[1] - 3.5, 7, 7); });
      ctx.strokeStyle = '#777';
      ctx.stroke();
    }
    if (failed.length) {
      ctx.beginPath();
      failed.forEach(function (p) {
        ctx.moveTo(p[0] - 4, p[1] - 4); ctx.lineTo(p[0] + 4, p[1] + 4);
        ctx.moveTo(p[0] - 4, p[1] + 4); ctx.lineTo(p[0] + 4, p[1] - 4);
      });
      ctx.strokeStyle = '#000';
      ctx.stroke();
    }
    ctx.beginPath();
    for (i = 0; i < N; i++) {
      var start = faultStart[i];
      if (start < 0 || start > current.k) continue;
      p = worldToPixel(D.x[i][start], D.y[i][start]);
      ctx.moveTo(p[0] - 7, p[1] - 7); ctx.lineTo(p[0] + 7, p[1] + 7);
      ctx.moveTo(p[0] - 7, p[1] + 7); ctx.lineTo(p[0] + 7, p[1] - 7);
    }
    ctx.strokeStyle = '#d0d';
    ctx.lineWidth = 2.5;
    ctx.stroke();
  }
  var faultStart = [];
  for (i = 0; i < N; i++) {
    var first = -1;
    for (var k = 0; k < T; k++) {
      if (D.flags[i][k] & (SILENT | LOST)) { first = k; break; }
    }
    faultStart.push(first);
  }

  /// Each link in three colours by its pairwise error ||p_i - p_j - (slot_i - slot_j)||: within
  /// the scenario's pairwise threshold, within three times it, beyond.
  function drawLinks(ctx) {
    var thr = D.series.pairwise_threshold;
    var buckets = [[], [], []];
    for (var e = 0; e < D.edges.length; e++) {
      var i = D.edges[e][0], j = D.edges[e][1];
      if (lost(i, current.k) || lost(j, current.k)) continue;
      var ex = drawnX[i] - drawnX[j] - (slotX[i] - slotX[j]);
      var ey = drawnY[i] - drawnY[j] - (slotY[i] - slotY[j]);
      var err = Math.sqrt(ex * ex + ey * ey);
      buckets[err <= thr ? 0 : err <= 3 * thr ? 1 : 2].push(e);
    }
    var styles = ['rgba(40,150,70,0.55)', 'rgba(230,140,0,0.7)', 'rgba(210,30,30,0.75)'];
    ctx.lineWidth = many ? 1 : 1.2;
    buckets.forEach(function (list, b) {
      if (!list.length) return;
      ctx.beginPath();
      list.forEach(function (e) {
        var p = worldToPixel(drawnX[D.edges[e][0]], drawnY[D.edges[e][0]]);
        var q = worldToPixel(drawnX[D.edges[e][1]], drawnY[D.edges[e][1]]);
        ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]);
      });
      ctx.strokeStyle = styles[b];
      ctx.stroke();
    });
  }

  /// Each UAV's slot in the planned formation: a ring in its colour with a thin line from the
  /// UAV to it; when many, one grey path of small squares.
  function drawSlots(ctx) {
    var i, p;
    if (many) {
      ctx.beginPath();
      for (i = 0; i < N; i++) {
        if (lost(i, current.k)) continue;
        p = worldToPixel(slotX[i], slotY[i]);
        if (inView(p[0], p[1], 10)) ctx.rect(p[0] - 2, p[1] - 2, 4, 4);
      }
      ctx.strokeStyle = 'rgba(90,90,90,0.6)';
      ctx.lineWidth = 1;
      ctx.stroke();
      return;
    }
    for (i = 0; i < N; i++) {
      if (lost(i, current.k)) continue;
      p = worldToPixel(slotX[i], slotY[i]);
      var q = worldToPixel(drawnX[i], drawnY[i]);
      ctx.strokeStyle = colorText[i];
      ctx.beginPath();
      ctx.moveTo(q[0], q[1]); ctx.lineTo(p[0], p[1]);
      ctx.globalAlpha = 0.35;
      ctx.lineWidth = 1;
      ctx.stroke();
      ctx.globalAlpha = 1;
      ctx.beginPath();
      ctx.arc(p[0], p[1], 4, 0, 2 * Math.PI);
      ctx.lineWidth = 1.5;
      ctx.stroke();
    }
  }

  /// Each UAV as a triangle along its heading, in its colour; nothing is drawn over a glyph's
  /// middle (rings go round it) so the pixel at a UAV's position is its colour.
  function drawGlyphs(ctx) {
    var a = many ? 6 : 10, b = many ? 3.5 : 6;
    var k = current.k;
    for (var i = 0; i < N; i++) {
      var p = worldToPixel(drawnX[i], drawnY[i]);
      if (!inView(p[0], p[1], 20)) continue;
      var c = Math.cos(drawnH[i]), s = -Math.sin(drawnH[i]);  // screen y points down
      ctx.beginPath();
      ctx.moveTo(p[0] + a * c, p[1] + a * s);
      ctx.lineTo(p[0] - 0.55 * a * c - b * s, p[1] - 0.55 * a * s + b * c);
      ctx.lineTo(p[0] - 0.55 * a * c + b * s, p[1] - 0.55 * a * s - b * c);
      ctx.closePath();
      var f = D.flags[i][k];
      ctx.fillStyle = (f & LOST) ? '#aaa' : colorText[i];
      ctx.fill();
      if (f & (AVOIDING | SILENT | LOST)) {
        ctx.beginPath();
        ctx.arc(p[0], p[1], a + 4, 0, 2 * Math.PI);
        ctx.setLineDash((f & AVOIDING) ? [] : [3, 3]);
        ctx.strokeStyle = (f & AVOIDING) ? '#ff7f0e' : '#d0d';
        ctx.lineWidth = 2;
        ctx.stroke();
        ctx.setLineDash([]);
      }
    }
    if (follow !== 'none' && follow !== 'formation') {
      p = worldToPixel(drawnX[follow], drawnY[follow]);
      ctx.beginPath();
      ctx.arc(p[0], p[1], a + 8, 0, 2 * Math.PI);
      ctx.strokeStyle = '#000';
      ctx.lineWidth = 1.5;
      ctx.stroke();
    }
  }

  function drawLabels(ctx) {
    ctx.font = '11px system-ui, sans-serif';
    ctx.fillStyle = '#222';
    for (var i = 0; i < N; i++) {
      var p = worldToPixel(drawnX[i], drawnY[i]);
      if (inView(p[0], p[1], 0)) ctx.fillText(String(D.ids[i]), p[0] + 12, p[1] - 8);
    }
  }

  function drawScaleBar(ctx) {
    var target = 120 / view.s;  // metres in about 120 px
    var step = Math.pow(10, Math.floor(Math.log10(target)));
    var m = target / step >= 5 ? 5 * step : target / step >= 2 ? 2 * step : step;
    var len = m * view.s;
    ctx.fillStyle = 'rgba(255,255,255,0.8)';
    ctx.fillRect(6, H - 28, len + 70, 22);
    ctx.strokeStyle = '#222';
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(12, H - 12); ctx.lineTo(12 + len, H - 12);
    ctx.moveTo(12, H - 16); ctx.lineTo(12, H - 8);
    ctx.moveTo(12 + len, H - 16); ctx.lineTo(12 + len, H - 8);
    ctx.stroke();
    ctx.fillStyle = '#222';
    ctx.font = '11px system-ui, sans-serif';
    ctx.fillText(m >= 1000 ? (m / 1000) + ' km' : m + ' m', 18 + len, H - 9);
  }

  function drawMap() {
    var ctx = mctx;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#fff';
    ctx.fillRect(0, 0, W, H);
    if (follow === 'formation') {
      var c = formationCentre();
      view.cx = c[0]; view.cy = c[1];
    } else if (follow !== 'none') {
      view.cx = drawnX[follow]; view.cy = drawnY[follow];
    }
    drawZones(ctx);
    drawReference(ctx);
    drawTrails(ctx);
    if (opts.markers) drawMarkers(ctx);
    if (opts.links) drawLinks(ctx);
    if (opts.slots) drawSlots(ctx);
    drawGlyphs(ctx);
    if (opts.labels && !many) drawLabels(ctx);
    drawScaleBar(ctx);
  }

  // ---- the series under the map --------------------------------------------------------------
  var charts = document.getElementById('charts');
  var cctx = charts.getContext('2d');
  var S = D.series;
  var panels = [];
  panels.push({ title: 'formation error (m, log scale)', kind: 'log',
                lines: [{ name: 'centroid', values: S.centroid, color: '#1f77b4' },
                        { name: 'pairwise', values: S.pairwise, color: '#ff7f0e' }],
                levels: [{ value: S.centroid_threshold, color: '#1f77b4' },
                         { value: S.pairwise_threshold, color: '#ff7f0e' }] });
  panels.push({ title: 'solves per instant (by deciding condition; grey on top: deferred)',
                kind: 'bars' });
  if (S.zone_clearance) {
    panels.push({ title: 'least zone clearance (m; < 0: inside a zone)', kind: 'linear',
                  lines: [{ name: 'clearance', values: S.zone_clearance, color: '#c0392b' }],
                  levels: [{ value: 0, color: '#000' }] });
  }
  if (S.separation) {
    var sepLevels = D.separation_min !== null ? [{ value: D.separation_min, color: '#000' }] : [];
    panels.push({ title: 'least separation between UAVs (m)', kind: 'linear',
                  lines: [{ name: 'separation', values: S.separation, color: '#8e44ad' }],
                  levels: sepLevels });
  }
  var PANEL_H = 92, TOP = 16, LEFT = 56, RIGHT = 12;
  var chartHeight = panels.length * PANEL_H + 18;
  charts.style.height = chartHeight + 'px';
  var chartCache = null;

  var solvesTotal = new Array(T).fill(0);
  Object.keys(S.solves).forEach(function (c) {
    for (var k = 0; k < T; k++) solvesTotal[k] += S.solves[c][k];
  });

  function plotWidth() { return charts.clientWidth - LEFT - RIGHT; }
  function timeToX(t) { return LEFT + (t - t0) / Math.max(tEnd - t0, 1e-9) * plotWidth(); }
  function xToTime(x) { return t0 + (x - LEFT) / plotWidth() * (tEnd - t0); }

  function panelRange(p) {
    var lo = Infinity, hi = -Infinity;
    p.lines.forEach(function (l) {
      l.values.forEach(function (v) {
        if (v === null) return;
        if (p.kind === 'log' && v <= 0) return;
        lo = Math.min(lo, v); hi = Math.max(hi, v);
      });
    });
    p.levels.forEach(function (l) { lo = Math.min(lo, l.value); hi = Math.max(hi, l.value); });
    if (!isFinite(lo)) { lo = 0; hi = 1; }
    if (p.kind === 'log') {
      lo = Math.pow(10, Math.floor(Math.log10(Math.max(lo, 1e-3))));
      hi = Math.pow(10, Math.ceil(Math.log10(Math.max(hi, lo * 10))));
      return [lo, hi, lo, hi];
    }
    // A linear panel is padded so that its lines clear the frame; its labels say the extremes.
    var pad = (hi - lo) * 0.08 || 1;
    return [lo - pad, hi + pad, lo, hi];
  }

  function drawPassages(ctx, y0, h) {
    (D.summary.passages || []).forEach(function (ps) {
      var a = timeToX(ps.entry_s), b = timeToX(Math.min(ps.exit_s, tEnd));
      ctx.fillStyle = 'rgba(255,200,0,0.12)';
      ctx.fillRect(a, y0, Math.max(1, b - a), h);
    });
  }

  /// Everything but the cursor, drawn once per size into an offscreen canvas.
  function renderChartsStatic() {
    var cw = charts.clientWidth;
    var off = document.createElement('canvas');
    off.width = charts.width;
    off.height = charts.height;
    var ctx = off.getContext('2d');
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#fff';
    ctx.fillRect(0, 0, cw, chartHeight);
    ctx.font = '11px system-ui, sans-serif';
    var pw = plotWidth();
    panels.forEach(function (p, n) {
      var y0 = n * PANEL_H + TOP, h = PANEL_H - TOP - 10;
      p.y0 = y0; p.h = h;
      drawPassages(ctx, y0, h);
      ctx.strokeStyle = '#ccc';
      ctx.lineWidth = 1;
      ctx.strokeRect(LEFT + 0.5, y0 + 0.5, pw, h);
      ctx.fillStyle = '#333';
      ctx.fillText(p.title, LEFT, y0 - 4);
      if (p.kind === 'bars') {
        var most = 1;
        for (var k = 0; k < T; k++) most = Math.max(most, solvesTotal[k] + S.deferred[k]);
        p.range = [0, most];
        ctx.save();
        ctx.beginPath();
        ctx.rect(LEFT, y0, pw, h);
        ctx.clip();
        // One bar per pixel column at most: a column shows the largest count among its instants.
        var columns = Math.max(1, Math.min(T, Math.floor(pw)));
        var per = T / columns;
        var bw = Math.max(1, pw / columns - (columns < pw / 3 ? 1 : 0));
        for (var col = 0; col < columns; col++) {
          var ka = Math.floor(col * per), kb = Math.max(ka + 1, Math.floor((col + 1) * per));
          var best = ka;
          for (k = ka; k < kb && k < T; k++) {
            if (solvesTotal[k] + S.deferred[k] > solvesTotal[best] + S.deferred[best]) best = k;
          }
          var x = timeToX(times[best]) - bw / 2;
          var y = y0 + h;
          D.conditions.forEach(function (c, ci) {
            var v = S.solves[c][best];
            if (!v) return;
            var bh = v / most * h;
            ctx.fillStyle = condColor[ci];
            ctx.fillRect(x, y - bh, bw, bh);
            y -= bh;
          });
          if (S.deferred[best]) {
            var dh = S.deferred[best] / most * h;
            ctx.fillStyle = '#aaa';
            ctx.fillRect(x, y - dh, bw, dh);
          }
        }
        ctx.restore();
        ctx.fillStyle = '#555';
        ctx.fillText(String(most), 4, y0 + 10);
        ctx.fillText('0', 4, y0 + h);
        return;
      }
      p.range = panelRange(p);
      var lo = p.range[0], hi = p.range[1];
      var yOf = p.kind === 'log'
        ? function (v) {
          var span = Math.log10(hi) - Math.log10(lo);
          return y0 + h - (Math.log10(Math.max(v, lo)) - Math.log10(lo)) / span * h;
        }
        : function (v) { return y0 + h - (v - lo) / (hi - lo) * h; };
      p.yOf = yOf;
      ctx.fillStyle = '#555';
      ctx.fillText(fmt(p.range[3]), 4, Math.max(y0 + 10, yOf(p.range[3]) + 4));
      ctx.fillText(fmt(p.range[2]), 4, Math.min(y0 + h, yOf(p.range[2]) + 4));
      p.levels.forEach(function (l) {
        ctx.beginPath();
        ctx.setLineDash([5, 4]);
        ctx.moveTo(LEFT, yOf(l.value)); ctx.lineTo(LEFT + pw, yOf(l.value));
        ctx.strokeStyle = l.color;
        ctx.globalAlpha = 0.6;
        ctx.stroke();
        ctx.globalAlpha = 1;
        ctx.setLineDash([]);
      });
      ctx.save();
      ctx.beginPath();
      ctx.rect(LEFT, y0, pw, h);
      ctx.clip();
      p.lines.forEach(function (l) {
        ctx.beginPath();
        var pen = false;
        for (var k2 = 0; k2 < T; k2++) {
          var v = l.values[k2];
          if (v === null) { pen = false; continue; }
          var px = timeToX(times[k2]), py = yOf(v);
          if (pen) ctx.lineTo(px, py); else ctx.moveTo(px, py);
          pen = true;
        }
        ctx.strokeStyle = l.color;
        ctx.lineWidth = 1.5;
        ctx.stroke();
      });
      ctx.restore();
    });
    ctx.fillStyle = '#555';
    var ticks = niceTicks(t0, tEnd, Math.max(2, Math.floor(pw / 90)));
    ticks.forEach(function (t) { ctx.fillText(fmt(t) + ' s', timeToX(t) - 8, chartHeight - 4); });
    chartCache = off;
  }

  function niceTicks(a, b, count) {
    var step = Math.pow(10, Math.floor(Math.log10((b - a) / count || 1)));
    [1, 2, 5, 10].some(function (m) {
      if ((b - a) / (m * step) > count) return false;
      step *= m;
      return true;
    });
    var out = [];
    for (var t = Math.ceil(a / step) * step; t <= b + 1e-9; t += step) out.push(t);
    return out;
  }
  function fmt(v) {
    if (v === null || v === undefined || !isFinite(v)) return '-';
    var a = Math.abs(v);
    if (a >= 1000) return v.toFixed(0);
    if (a >= 10) return v.toFixed(1);
    if (a >= 0.01 || a === 0) return v.toFixed(2);
    return v.toExponential(1);
  }

  function drawCharts() {
    if (!chartCache) renderChartsStatic();
    var ctx = cctx;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(chartCache, 0, 0);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    var x = timeToX(now);
    var k = current.w > 0.5 ? current.k + 1 : current.k;
    ctx.beginPath();
    ctx.moveTo(x, TOP - 2); ctx.lineTo(x, chartHeight - 16);
    ctx.strokeStyle = 'rgba(0,0,0,0.7)';
    ctx.lineWidth = 1;
    ctx.stroke();
    ctx.font = '11px system-ui, sans-serif';
    ctx.textAlign = 'right';
    panels.forEach(function (p) {
      var text;
      if (p.kind === 'bars') {
        var parts = D.conditions.filter(function (c) { return S.solves[c][k]; })
          .map(function (c) { return c + ' ' + S.solves[c][k]; });
        if (S.deferred[k]) parts.push('deferred ' + S.deferred[k]);
        if (S.avoiding[k]) parts.push('escaping ' + S.avoiding[k]);
        if (S.failed[k]) parts.push('failed ' + S.failed[k]);
        text = parts.length ? parts.join(', ') : 'none';
      } else {
        text = p.lines.map(function (l) { return l.name + ' ' + fmt(l.values[k]); }).join(', ');
      }
      ctx.fillStyle = '#000';
      ctx.fillText('t = ' + fmt(times[k]) + ' s: ' + text, charts.clientWidth - RIGHT, p.y0 - 4);
    });
    ctx.textAlign = 'left';
  }

  // ---- controls ------------------------------------------------------------------------------
  var playButton = document.getElementById('play');
  var slider = document.getElementById('slider');
  var clock = document.getElementById('clock');
  var speedSelect = document.getElementById('speed');
  var followSelect = document.getElementById('follow');
  slider.min = t0;
  slider.max = tEnd;

  // The UAVs are added to the list after the first frame: laying out a thousand options costs
  // the first frame tens of milliseconds.
  followSelect.innerHTML = '<option value="formation">formation</option>' +
    '<option value="none">nothing (free)</option>';
  function listUavs() {
    var options = '';
    for (var i = 0; i < N; i++) {
      options += '<option value="' + i + '">UAV ' + D.ids[i] + '</option>';
    }
    followSelect.insertAdjacentHTML('beforeend', options);
    syncFollow();
  }
  function syncFollow() {
    followSelect.value = String(follow);
    if (followSelect.value !== String(follow)) followSelect.value = 'none';  // not listed yet
  }
  followSelect.addEventListener('change', function () {
    var v = followSelect.value;
    follow = v === 'formation' || v === 'none' ? v : parseInt(v, 10);
    requestDraw();
  });

  function render() {
    computePositions();
    drawMap();
    drawCharts();
    slider.value = String(now);
    clock.textContent = 't = ' + now.toFixed(2) + ' s of ' + fmt(tEnd) + ' (instant ' +
      (current.k + 1) + ' of ' + T + ')';
  }
  var drawPending = false;
  function requestDraw() {
    if (drawPending) return;
    drawPending = true;
    requestAnimationFrame(function () { drawPending = false; if (!playing) render(); });
  }

  function seek(t) {
    now = Math.min(Math.max(Number(t), t0), tEnd);
    render();
    return now;
  }
  var lastFrame = 0;
  function tick(stamp) {
    if (!playing) return;
    var dt = lastFrame ? (stamp - lastFrame) / 1000 : 0;
    lastFrame = stamp;
    now += dt * parseFloat(speedSelect.value);
    if (now >= tEnd) { now = tEnd; setPlaying(false); }
    render();
    if (playing) requestAnimationFrame(tick);
  }
  function setPlaying(on) {
    if (on && now >= tEnd) now = t0;
    playing = on;
    playButton.textContent = on ? 'Pause' : 'Play';
    lastFrame = 0;
    if (on) requestAnimationFrame(tick);
  }
  playButton.addEventListener('click', function () { setPlaying(!playing); });
  slider.addEventListener('input', function () { seek(parseFloat(slider.value)); });
  function stepInstant(direction) {
    var c = instantAt(now);
    var k = direction > 0 ? Math.min(T - 1, c.k + 1) : (c.w > 0 ? c.k : Math.max(0, c.k - 1));
    seek(times[k]);
  }
  document.addEventListener('keydown', function (e) {
    var field = e.target && (e.target.tagName === 'SELECT' || e.target.tagName === 'INPUT');
    if (field && e.key !== ' ') return;
    if (e.key === ' ') { setPlaying(!playing); e.preventDefault(); }
    else if (e.key === 'ArrowRight') { stepInstant(1); e.preventDefault(); }
    else if (e.key === 'ArrowLeft') { stepInstant(-1); e.preventDefault(); }
    else if (e.key === 'Home') seek(t0);
    else if (e.key === 'End') seek(tEnd);
    else if (e.key === '+' || e.key === '=') zoomBy(1.25, W / 2, H / 2);
    else if (e.key === '-') zoomBy(0.8, W / 2, H / 2);
    else if (e.key === 'f') {
      follow = follow === 'formation' ? 'none' : 'formation';
      syncFollow(); requestDraw();
    }
  });
  document.getElementById('trail').addEventListener('change', function (e) {
    opts.trail = parseFloat(e.target.value); requestDraw();
  });
  [['showLinks', 'links'], ['showSlots', 'slots'], ['showMarkers', 'markers'],
   ['showLabels', 'labels']].forEach(function (pair) {
      document.getElementById(pair[0]).addEventListener('change', function (e) {
        opts[pair[1]] = e.target.checked; requestDraw();
      });
    });
  document.getElementById('showLinks').checked = opts.links;
  document.getElementById('fitFormation').addEventListener('click', function () {
    fitFormation(); requestDraw();
  });
  document.getElementById('fitFlight').addEventListener('click', function () {
    fitFlight(); requestDraw();
  });

  /// Zooms by `factor` about the pixel (px, py), which keeps its world point; a followed target
  /// stays in the middle instead.
  function zoomBy(factor, px, py) {
    var before = pixelToWorld(px, py);
    view.s = Math.min(Math.max(view.s * factor, 1e-5), 1e3);
    if (follow === 'none') {
      var after = pixelToWorld(px, py);
      view.cx += before[0] - after[0];
      view.cy += before[1] - after[1];
    }
    requestDraw();
  }
  map.addEventListener('wheel', function (e) {
    e.preventDefault();
    var r = map.getBoundingClientRect();
    zoomBy(Math.exp(-e.deltaY * 0.0015), e.clientX - r.left, e.clientY - r.top);
  }, { passive: false });
  var drag = null;
  map.addEventListener('pointerdown', function (e) {
    drag = { x: e.clientX, y: e.clientY, cx: view.cx, cy: view.cy, moved: false };
    map.setPointerCapture(e.pointerId);
    map.classList.add('dragging');
  });
  map.addEventListener('pointermove', function (e) {
    var r = map.getBoundingClientRect();
    if (drag) {
      var dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      if (!drag.moved && Math.abs(dx) + Math.abs(dy) < 3) return;
      if (!drag.moved) {  // the first move of a drag: from here the map is free
        drag.moved = true; drag.cx = view.cx; drag.cy = view.cy;
        follow = 'none'; syncFollow();
      }
      view.cx = drag.cx - dx / view.s;
      view.cy = drag.cy + dy / view.s;
      requestDraw();
      return;
    }
    showTip(e.clientX - r.left, e.clientY - r.top);
  });
  map.addEventListener('pointerup', function (e) {
    map.classList.remove('dragging');
    if (drag && !drag.moved) {  // a click on a UAV follows it
      var r = map.getBoundingClientRect();
      var i = nearestUav(e.clientX - r.left, e.clientY - r.top);
      if (i >= 0) { follow = i; syncFollow(); requestDraw(); }
    }
    drag = null;
  });
  map.addEventListener('pointerleave', function () { tip.style.display = 'none'; });

  var tip = document.getElementById('tip');
  function nearestUav(px, py) {
    var best = -1, bestD = 12 * 12;
    for (var i = 0; i < N; i++) {
      var p = worldToPixel(drawnX[i], drawnY[i]);
      var d = (p[0] - px) * (p[0] - px) + (p[1] - py) * (p[1] - py);
      if (d < bestD) { bestD = d; best = i; }
    }
    return best;
  }
  function showTip(px, py) {
    var i = nearestUav(px, py);
    if (i < 0) { tip.style.display = 'none'; return; }
    var k = current.w > 0.5 ? current.k + 1 : current.k;
    var f = D.flags[i][k];
    var what = [];
    if (f & SOLVED) what.push('solved (' + D.conditions[(f >> COND_SHIFT) - 1] + ')');
    if (f & FAILED) what.push('solve failed');
    if (f & DEFERRED) what.push('deferred (' + D.conditions[(f >> COND_SHIFT) - 1] + ')');
    if (f & AVOIDING) what.push('escape turn');
    if (f & SILENT) what.push('fault: silent');
    if (f & LOST) what.push('fault: lost');
    tip.textContent = 'UAV ' + D.ids[i] + '  (' + drawnX[i].toFixed(1) + ', ' +
      drawnY[i].toFixed(1) + ') m\nat t = ' + fmt(times[k]) + ' s: ' +
      (what.length ? what.join(', ') : 'held its plan');
    tip.style.left = (px + 14) + 'px';
    tip.style.top = (py + 10) + 'px';
    tip.style.display = 'block';
  }

  var chartDrag = false;
  function chartSeek(e) {
    var r = charts.getBoundingClientRect();
    seek(xToTime(e.clientX - r.left));
  }
  charts.addEventListener('pointerdown', function (e) {
    chartDrag = true; charts.setPointerCapture(e.pointerId); chartSeek(e);
  });
  charts.addEventListener('pointermove', function (e) { if (chartDrag) chartSeek(e); });
  charts.addEventListener('pointerup', function () { chartDrag = false; });
  window.addEventListener('resize', function () { resize(); requestDraw(); });

  // ---- header and legend ---------------------------------------------------------------------
  function escapeHtml(s) {
    var entities = { '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' };
    return String(s).replace(/[&<>"]/g, function (c) { return entities[c]; });
  }
  document.getElementById('title').textContent = D.scenario + ': ' + D.controller +
    (D.trigger ? ' (' + D.trigger + ')' : '') + ', seed ' + D.seed + ', ' + N +
    ' UAVs, ' + T + ' instants of ' + D.delta + ' s';
  document.title = D.scenario + ' - etdmpc replay';
  var facts = ['record ' + D.source + ' (' + D.record_schema + ')'];
  var Sm = D.summary;
  if (Sm.messages !== undefined) {
    var net = Sm.network ? ' (delivered ' + Sm.network.delivered + ', lost ' + Sm.network.lost +
      ', dropped ' + Sm.network.dropped + ')' : '';
    facts.push('messages ' + Sm.messages + net);
  }
  if (Sm.settle_time_s !== undefined) {
    var settled = Sm.settle_time_s === null ? 'never' : fmt(Sm.settle_time_s) + ' s';
    facts.push('settled at ' + settled);
  }
  if (Sm.least_separation) {
    var ls = Sm.least_separation;
    facts.push('least separation ' + fmt(ls.m) + ' m (UAVs ' + ls.agents.join(' and ') + ' at ' +
      fmt(ls.t_s) + ' s)');
  }
  if (Sm.deferred_decisions) facts.push('deferred decisions ' + Sm.deferred_decisions);
  if (Sm.failed_solves) facts.push('failed solves ' + Sm.failed_solves);
  (Sm.faults || []).forEach(function (f) {
    facts.push('fault: UAV ' + f.agent + ' ' + f.kind +
      (f.happened ? ' from ' + fmt(f.from_s) + ' s' : ' (after the flight)'));
  });
  (Sm.passages || []).forEach(function (p) {
    facts.push('passage of zone ' + p.zone + ': ' + fmt(p.entry_s) + '-' + fmt(p.exit_s) + ' s');
  });
  document.getElementById('facts').innerHTML = facts.map(escapeHtml).join(' &middot; ');

  function key(style, text) { return '<span class="k" style="' + style + '"></span>' + text; }
  var legend = ['<b>markers</b>'];
  D.conditions.forEach(function (c, k) {
    legend.push(key('background:' + condColor[k], 'solve: ' + escapeHtml(c)));
  });
  legend.push(key('border:2px solid #ff7f0e;background:none', 'escape turn'));
  legend.push(key('border:1px solid #777;border-radius:0;background:none', 'deferred'));
  legend.push(key('background:#d0d', 'fault'));
  legend.push('<b>links</b> (pairwise error)');
  legend.push(key('background:rgba(40,150,70,0.8)', '&le; ' + fmt(S.pairwise_threshold) + ' m'));
  legend.push(key('background:rgba(230,140,0,0.9)',
                  '&le; ' + fmt(3 * S.pairwise_threshold) + ' m'));
  legend.push(key('background:rgba(210,30,30,0.9)', 'beyond'));
  document.getElementById('legend').innerHTML = legend.join('<br>');

  // ---- start ---------------------------------------------------------------------------------
  resize();
  computePositions();
  fitFormation();
  render();

  /// The interface for scripts and tests (docs/viewer.md).
  window.etdmpcView = {
    ready: false,
    times: times,
    ids: D.ids,
    canvas: map,
    seek: seek,
    time: function () { return now; },
    play: function () { setPlaying(true); },
    pause: function () { setPlaying(false); },
    /// [x, y] of each UAV (record order) as drawn now, in metres.
    drawnPositions: function () {
      var out = [];
      for (var i = 0; i < N; i++) out.push([drawnX[i], drawnY[i]]);
      return out;
    },
    /// CSS pixels from the map canvas's top left corner.
    worldToPixel: worldToPixel,
    pixelToWorld: pixelToWorld,
    colorOf: function (i) { return colors[i].slice(); },
    follow: function (target) {
      follow = target === 'formation' || target === 'none' ? target : Number(target);
      syncFollow(); render();
    },
    zoom: function (pixelsPerMetre) { view.s = pixelsPerMetre; render(); },
    fitFormation: function () { fitFormation(); render(); },
    fitFlight: function () { fitFlight(); render(); },
    /// Milliseconds from the start of navigation to the end of the first frame, and those of
    /// them spent in this script (reading the data, setting up, drawing).
    firstFrameMs: performance.now(),
    scriptMs: performance.now() - scriptStart
  };
  window.etdmpcView.ready = true;
  setTimeout(listUavs, 0);
})();
