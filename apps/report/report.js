// The study report of etdmpc suite, sweep, merge and compare (docs/suite-format.md, "Report"):
// the summary's tables, sortable by a click on a column's header, and its figures drawn as SVG
// from the same data. Plain DOM and SVG, no libraries: the page must work offline and from a
// file. The data element holds what bench/study_report.cpp wrote (schema etdmpc.report/1);
// window.etdmpcReport is the interface scripts and tests use.
(function () {
  'use strict';

  var errorBox = document.getElementById('error');
  function fail(message) {
    errorBox.style.display = 'block';
    errorBox.textContent = 'The report cannot be shown: ' + message;
  }
  window.addEventListener('error', function (e) { fail(e.message); });

  var D = JSON.parse(document.getElementById('etdmpc-report').textContent);
  if (D.schema !== 'etdmpc.report/1') {
    fail('its data is ' + D.schema + ', this page reads etdmpc.report/1');
    return;
  }
  var S = D.summary;
  var main = document.getElementById('main');
  var PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#e377c2',
                 '#17becf', '#bcbd22', '#7f7f7f', '#393b79', '#637939', '#843c39', '#7b4173'];

  // ---- helpers -------------------------------------------------------------------------------
  function el(tag, attrs, children) {
    var e = document.createElement(tag);
    for (var k in attrs || {}) {
      if (k === 'text') e.textContent = attrs[k]; else e.setAttribute(k, attrs[k]);
    }
    (children || []).forEach(function (c) { if (c) e.appendChild(c); });
    return e;
  }
  var NS = 'http://www.w3.org/2000/svg';
  function svgEl(tag, attrs, parent) {
    var e = document.createElementNS(NS, tag);
    for (var k in attrs || {}) {
      if (k === 'text') e.textContent = attrs[k]; else e.setAttribute(k, attrs[k]);
    }
    if (parent) parent.appendChild(e);
    return e;
  }
  function isNum(x) { return typeof x === 'number' && isFinite(x); }
  /// A value as the tables show it: 4 significant digits, whole numbers as they are.
  function fmt(v) {
    if (v === null || v === undefined) return '\u2014';
    if (typeof v === 'boolean') return v ? 'yes' : 'no';
    if (Array.isArray(v)) return '[' + v.map(fmt).join(', ') + ']';
    if (typeof v !== 'number') return String(v);
    if (Number.isInteger(v) && Math.abs(v) < 1e15) return String(v);
    var a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential(2);
    return String(Number(v.toPrecision(4)));
  }
  function median(xs) {
    var s = xs.slice().sort(function (a, b) { return a - b; });
    return s.length ? s[(s.length - 1) >> 1] : null;  // nearest rank, the lower middle
  }
  function uniq(xs) {
    var seen = {}, out = [];
    xs.forEach(function (x) {
      var k = JSON.stringify(x);
      if (!seen[k]) { seen[k] = 1; out.push(x); }
    });
    return out;
  }
  function tableById(id) {
    for (var k = 0; k < D.tables.length; k++) if (D.tables[k].id === id) return D.tables[k];
    return null;
  }
  /// The rows of a table as objects keyed by column.
  function records(id) {
    var t = tableById(id);
    if (!t) return [];
    return t.rows.map(function (r) {
      var o = {};
      t.columns.forEach(function (c, k) { o[c] = r[k]; });
      return o;
    });
  }
  function section(id, title, note) {
    var s = el('section', { id: 'section-' + id }, [el('h2', { text: title })]);
    if (note) s.appendChild(el('p', { class: 'note', text: note }));
    main.appendChild(s);
    document.getElementById('contents').appendChild(el('a', { href: '#section-' + id,
                                                              text: title }));
    return s;
  }

  // ---- sortable tables -----------------------------------------------------------------------
  function compareValues(a, b) {
    var na = a === null || a === undefined, nb = b === null || b === undefined;
    if (na || nb) return na === nb ? 0 : (na ? 1 : -1);  // blanks last either way (see below)
    if (Array.isArray(a)) a = a[0];
    if (Array.isArray(b)) b = b[0];
    if (typeof a === 'boolean') a = a ? 1 : 0;
    if (typeof b === 'boolean') b = b ? 1 : 0;
    if (typeof a === 'number' && typeof b === 'number') return a - b;
    return String(a).localeCompare(String(b), undefined, { numeric: true });
  }
  var tableState = {};  // id -> {table, tbody, order (row indices as shown), column, descending}
  function drawBody(state) {
    var t = state.table, tbody = state.tbody;
    while (tbody.firstChild) tbody.removeChild(tbody.firstChild);
    var replay = t.columns.indexOf('replay');
    state.order.forEach(function (r) {
      var tr = el('tr');
      t.rows[r].forEach(function (v, c) {
        var td;
        if (c === replay && typeof v === 'string') {
          td = el('td', { class: 'text' }, [el('a', { href: v, class: 'replay', text: 'replay' })]);
        } else {
          td = el('td', { text: fmt(v) });
          if (v === null || v === undefined) td.className = 'null';
          else if (typeof v === 'string') td.className = 'text';
        }
        tr.appendChild(td);
      });
      tbody.appendChild(tr);
    });
  }
  function sortBy(id, column, descending) {
    var state = tableState[id];
    var c = state.table.columns.indexOf(column);
    if (c < 0) throw new Error('table ' + id + ' has no column ' + column);
    var rows = state.table.rows;
    state.order = rows.map(function (_, k) { return k; });
    state.order.sort(function (i, j) {
      var a = rows[i][c], b = rows[j][c];
      var blankA = a === null || a === undefined, blankB = b === null || b === undefined;
      if (blankA || blankB) return blankA === blankB ? i - j : (blankA ? 1 : -1);
      var d = compareValues(a, b);
      if (descending) d = -d;
      return d !== 0 ? d : i - j;  // stable
    });
    state.column = column;
    state.descending = !!descending;
    state.heads.forEach(function (th, k) {
      th.className = k === c ? (descending ? 'sorted-down' : 'sorted-up') : '';
    });
    drawBody(state);
  }
  function renderTable(t, parent) {
    var heads = t.columns.map(function (c) {
      var th = el('th', { text: c, title: 'Sort by ' + c + ' (click again: the other way)' });
      th.addEventListener('click', function () {
        var s = tableState[t.id];
        sortBy(t.id, c, s.column === c ? !s.descending : false);
      });
      return th;
    });
    var tbody = el('tbody');
    var table = el('table', { id: 'table-' + t.id },
                   [el('thead', {}, [el('tr', {}, heads)]), tbody]);
    parent.appendChild(el('div', { class: 'scroll' }, [table]));
    tableState[t.id] = { table: t, tbody: tbody, heads: heads, column: null, descending: false,
                         order: t.rows.map(function (_, k) { return k; }) };
    drawBody(tableState[t.id]);
  }

  // ---- figures -------------------------------------------------------------------------------
  function ticks(lo, hi, log) {
    var out = [];
    if (log) {
      // Decades; within less than two of them, 1, 2 and 5 times each; within less still,
      // linear ticks.
      [[1], [1, 2, 5]].some(function (steps) {
        out = [];
        for (var e = Math.floor(Math.log10(lo)); e <= Math.ceil(Math.log10(hi)); e++) {
          steps.forEach(function (m) {
            var v = m * Math.pow(10, e);
            if (v >= lo * 0.999 && v <= hi * 1.001) out.push(Number(v.toPrecision(12)));
          });
        }
        return out.length >= 3;
      });
      if (out.length < 2) return ticks(lo, hi, false);
      var every = Math.ceil(out.length / 7);  // no more than 7 labelled decades
      return out.filter(function (_, k) { return k % every === 0; });
    }
    var step = Math.pow(10, Math.floor(Math.log10((hi - lo) / 5 || 1)));
    [1, 2, 5, 10].some(function (m) {
      if ((hi - lo) / (step * m) <= 6) { step *= m; return true; }
      return false;
    });
    for (var x = Math.ceil(lo / step) * step; x <= hi + step * 1e-9; x += step) {
      out.push(Number(x.toPrecision(12)));
    }
    return out;
  }
  function range(values, log) {
    var v = values.filter(function (x) { return isNum(x) && (!log || x > 0); });
    if (!v.length) return log ? [0.1, 1] : [0, 1];
    var lo = Math.min.apply(null, v), hi = Math.max.apply(null, v);
    if (log) {
      if (lo === hi) { lo /= 2; hi *= 2; }
      return [lo / 1.3, hi * 1.3];
    }
    if (lo === hi) { lo -= 0.5; hi += 0.5; }
    var pad = (hi - lo) * 0.05;
    return [lo - pad, hi + pad];
  }
  /// A scatter/line plot: opts {x: {label, log}, y: {label, log}, series: [{name, colour, line,
  /// points: [{x, y, hollow, title, href, big}]}], hlines: [{y, label}], caption}. A point whose
  /// value a log axis cannot show (<= 0) sits on the axis' low end as a triangle.
  function plot(opts) {
    var named = opts.series.filter(function (s) { return s.name; });
    var W = opts.width || 560, R = 14, T = 12, B = 44, L = 64;
    var H = (opts.height || 360) + 14 * Math.ceil(named.length / 3);  // the legend below
    var xs = [], ys = [];
    opts.series.forEach(function (s) {
      s.points.forEach(function (p) { xs.push(p.x); ys.push(p.y); });
    });
    (opts.hlines || []).forEach(function (h) { ys.push(h.y); });
    var xr = range(xs, opts.x.log), yr = range(ys, opts.y.log);
    var P = (opts.height || 360) - B;  // the plot area's bottom edge
    function sx(v) {
      var a = opts.x.log ? Math.log10 : function (z) { return z; };
      if (opts.x.log && !(v > 0)) v = xr[0];
      return L + (a(v) - a(xr[0])) / (a(xr[1]) - a(xr[0])) * (W - L - R);
    }
    function sy(v) {
      var a = opts.y.log ? Math.log10 : function (z) { return z; };
      if (opts.y.log && !(v > 0)) v = yr[0];
      return P - (a(v) - a(yr[0])) / (a(yr[1]) - a(yr[0])) * (P - T);
    }
    var svg = svgEl('svg', { width: W, height: H, viewBox: '0 0 ' + W + ' ' + H });
    var axis = svgEl('g', { class: 'axis' }, svg);
    ticks(xr[0], xr[1], opts.x.log).forEach(function (v) {
      svgEl('line', { x1: sx(v), x2: sx(v), y1: T, y2: P, class: 'grid' }, axis);
      svgEl('text', { x: sx(v), y: P + 14, 'text-anchor': 'middle', text: fmt(v) }, axis);
    });
    ticks(yr[0], yr[1], opts.y.log).forEach(function (v) {
      svgEl('line', { x1: L, x2: W - R, y1: sy(v), y2: sy(v), class: 'grid' }, axis);
      svgEl('text', { x: L - 4, y: sy(v) + 4, 'text-anchor': 'end', text: fmt(v) }, axis);
    });
    svgEl('rect', { x: L, y: T, width: W - L - R, height: P - T, fill: 'none',
                    stroke: '#888' }, axis);
    svgEl('text', { x: (L + W - R) / 2, y: P + 36, 'text-anchor': 'middle',
                    text: opts.x.label + (opts.x.log ? ' (log)' : '') }, svg);
    svgEl('text', { x: 12, y: (T + P) / 2, 'text-anchor': 'middle',
                    transform: 'rotate(-90 12 ' + (T + P) / 2 + ')',
                    text: opts.y.label + (opts.y.log ? ' (log)' : '') }, svg);
    (opts.hlines || []).forEach(function (h) {
      svgEl('line', { x1: L, x2: W - R, y1: sy(h.y), y2: sy(h.y), stroke: '#555',
                      'stroke-dasharray': '5 3' }, svg);
      svgEl('text', { x: W - R - 4, y: sy(h.y) - 4, 'text-anchor': 'end', text: h.label }, svg);
    });
    opts.series.forEach(function (s) {
      var pts = s.points.filter(function (p) { return isNum(p.x) && isNum(p.y); });
      if (s.line && pts.length > 1) {
        svgEl('polyline', { points: pts.map(function (p) { return sx(p.x) + ',' + sy(p.y); })
                                        .join(' '),
                            fill: 'none', stroke: s.colour, 'stroke-width': s.width || 1.5,
                            'stroke-dasharray': s.dash || '' }, svg);
      }
      if (s.markers === false) return;
      pts.forEach(function (p) {
        var parent = svg;
        if (p.href) parent = svgEl('a', { href: p.href }, svg);
        var clipped = (opts.x.log && !(p.x > 0)) || (opts.y.log && !(p.y > 0));
        var r = p.big ? 7 : 3.5, x = sx(p.x), y = sy(p.y), mark;
        if (clipped) {
          mark = svgEl('path', { d: 'M' + (x - r) + ',' + (y - r) + 'L' + (x + r) + ',' +
                                    (y - r) + 'L' + x + ',' + (y + r) + 'Z' }, parent);
        } else {
          mark = svgEl('circle', { cx: x, cy: y, r: r }, parent);
        }
        mark.setAttribute('fill', p.hollow || p.big ? 'none' : s.colour);
        mark.setAttribute('stroke', s.colour);
        mark.setAttribute('stroke-width', p.big ? 2 : 1.2);
        if (p.title) svgEl('title', { text: p.title }, mark);
        if (p.label) {
          var right = x + 5 + 6 * String(p.label).length > W - R;  // would leave the plot
          svgEl('text', { x: right ? x - 5 : x + 5, y: y - 5, text: p.label, 'font-size': 10,
                          'text-anchor': right ? 'end' : 'start' }, parent);
        }
      });
    });
    // The legend under the plot, three names a line.
    var column = (W - L) / 3;
    named.forEach(function (s, k) {
      var x = L + column * (k % 3), y = P + 54 + 14 * Math.floor(k / 3);
      svgEl('rect', { x: x, y: y - 8, width: 9, height: 9, fill: s.colour }, svg);
      var chars = Math.floor((column - 16) / 6);
      svgEl('text', { x: x + 13, y: y, text: s.name.length > chars ? s.name.slice(0, chars - 1) +
                      '\u2026' : s.name }, svg);
    });
    return figure(svg, opts.caption);
  }
  function figure(svg, caption) {
    return el('figure', {}, [svg, caption ? el('figcaption', { text: caption }) : null]);
  }
  var STOPS = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  function colourAt(f) {
    f = Math.max(0, Math.min(1, f)) * (STOPS.length - 1);
    var k = Math.min(STOPS.length - 2, Math.floor(f)), w = f - k;
    var c = STOPS[k].map(function (a, i) { return Math.round(a + w * (STOPS[k + 1][i] - a)); });
    return { fill: 'rgb(' + c.join(',') + ')', text: f > 2.2 ? '#000' : '#fff' };
  }
  /// A heat map: opts {rows, cols (labels), value(r, c) -> number|null, log, lo, hi, caption,
  /// xlabel, ylabel}.
  function heatmap(opts) {
    function all() {
      var v = [];
      opts.rows.forEach(function (_, r) {
        opts.cols.forEach(function (_, c) {
          var x = opts.value(r, c);
          if (isNum(x) && (!opts.log || x > 0)) v.push(x);
        });
      });
      return v;
    }
    function lo0() {
      var v = all();
      if (opts.log && v.length) return Math.min.apply(null, v);
      return opts.lo !== undefined ? opts.lo : Math.min.apply(null, v.concat([0]));
    }
    function hi0() {
      var v = all();
      if (opts.log && v.length) return Math.max.apply(null, v);
      return opts.hi !== undefined ? opts.hi : Math.max.apply(null, v.concat([1]));
    }
    var cw = Math.max(40, Math.min(70, 560 / Math.max(1, opts.cols.length)));
    var ch = 20;
    var left = 14 + 6.6 * Math.max.apply(null, opts.rows.map(function (r) {
      return String(r).length; }).concat([4]));
    left = Math.min(left, 260);
    var top = 12 + 5.5 * Math.min(48, Math.max.apply(null, opts.cols.map(function (c) {
      return String(c).length; }).concat([4])));
    // Room on the right for the last column's label, rotated up to the right, and for the
    // colour scale's line under the map.
    var scale = (opts.label || '') + ': ' + fmt(lo0()) + ' (dark) to ' + fmt(hi0()) +
                ' (light)' + (opts.log ? ', log scale' : '');
    var W = Math.max(left + cw * opts.cols.length + Math.max(0, 0.85 * (top - 12) - cw / 2),
                     left + 6 * scale.length + 10);
    var H = top + ch * opts.rows.length + 28;
    var svg = svgEl('svg', { width: W, height: H, viewBox: '0 0 ' + W + ' ' + H });
    var lo = lo0(), hi = hi0();
    function position(v) {
      if (opts.log) {
        return hi > lo ? (Math.log10(v) - Math.log10(lo)) / (Math.log10(hi) - Math.log10(lo)) : 0.5;
      }
      return hi > lo ? (v - lo) / (hi - lo) : 0.5;
    }
    opts.cols.forEach(function (c, k) {
      var x = left + cw * (k + 0.5);
      svgEl('text', { x: x, y: top - 4, transform: 'rotate(-40 ' + x + ' ' + (top - 4) + ')',
                      text: String(c).length > 48 ? String(c).slice(0, 47) + '\u2026' : c }, svg);
    });
    opts.rows.forEach(function (row, r) {
      var y = top + ch * r;
      svgEl('text', { x: left - 4, y: y + 14, 'text-anchor': 'end',
                      text: String(row).length > 40 ? String(row).slice(0, 39) + '\u2026' : row },
             svg);
      opts.cols.forEach(function (_, c) {
        var v = opts.value(r, c);
        var ok = isNum(v) && (!opts.log || v > 0);
        var colour = ok ? colourAt(position(v)) : { fill: '#e4e4e4', text: '#777' };
        svgEl('rect', { x: left + cw * c, y: y, width: cw - 1, height: ch - 1,
                        fill: colour.fill }, svg);
        svgEl('text', { x: left + cw * (c + 0.5), y: y + 14, 'text-anchor': 'middle',
                        style: 'fill: ' + colour.text,
                        text: v === null || v === undefined ? '\u2014' : fmt(v) }, svg);
      });
    });
    svgEl('text', { x: left, y: H - 8, text: scale }, svg);
    return figure(svg, opts.caption);
  }
  function figures(parent) {
    var box = el('div', { class: 'figures' });
    parent.appendChild(box);
    return box;
  }
  function picker(parent, label, options, onchange) {
    var select = el('select');
    options.forEach(function (o) { select.appendChild(el('option', { value: o, text: o })); });
    select.addEventListener('change', function () { onchange(select.value); });
    parent.appendChild(el('label', { class: 'pick' }, [document.createTextNode(label + ' '),
                                                        select]));
    return select;
  }

  // ---- per study -----------------------------------------------------------------------------
  function suiteFigures() {
    var s = section('figures', 'Figures');
    var rows = records('families');
    var families = uniq(rows.map(function (r) { return r.family; }));
    var pairs = uniq(rows.map(function (r) { return r.configuration; }));
    function cellOf(f, p) {
      for (var k = 0; k < rows.length; k++) {
        if (rows[k].family === families[f] && rows[k].configuration === pairs[p]) return rows[k];
      }
      return null;
    }
    var box = figures(s);
    box.appendChild(heatmap({
      rows: families, cols: pairs, lo: 0, hi: 1, label: 'share settled',
      value: function (f, p) { var r = cellOf(f, p); return r ? r.settled_share : null; },
      caption: 'Share of runs that settle by ' + fmt(S.settle_by_s) + ' s and stay within ' +
               'their thresholds in the steady window, family x configuration / controller.'
    }));
    box.appendChild(heatmap({
      rows: families, cols: pairs, lo: 0, hi: 1, label: 'solves saved',
      value: function (f, p) {
        var r = cellOf(f, p);
        return r && isNum(r.median_solve_fraction) ? 1 - r.median_solve_fraction : null;
      },
      caption: 'Solves saved: 1 - the median solve fraction (solves / time-triggered solves).'
    }));
    if (rows.some(function (r) { return r.passage_runs > 0; })) {
      box.appendChild(heatmap({
        rows: families, cols: pairs, lo: 0, hi: 1, label: 'share rejoined',
        value: function (f, p) {
          var r = cellOf(f, p);
          return r && r.passage_runs > 0 ? r.rejoined / r.passage_runs : null;
        },
        caption: 'Of the runs with a passage plan, the share that rejoined within the ' +
                 'thresholds after the last passage (\u2014: no passage).'
      }));
      box.appendChild(heatmap({
        rows: families, cols: pairs, lo: 0, hi: 1, label: 'share within through passages',
        value: function (f, p) {
          var r = cellOf(f, p);
          return r && r.passage_runs > 0 ? r.passages_within_thresholds / r.passage_runs : null;
        },
        caption: 'Of the runs with a passage plan, the share whose errors stayed within the ' +
                 'thresholds through every passage.'
      }));
    }
    var runs = records('runs');
    var series = pairs.map(function (p, k) {
      return { name: p, colour: PALETTE[k % PALETTE.length], points: [] };
    });
    runs.forEach(function (r) {
      var k = pairs.indexOf(r.configuration + ' / ' + r.controller);
      if (k < 0) return;
      var settled = isNum(r.settle_time_s) && r.settle_time_s <= S.settle_by_s &&
                    isNum(r['centroid_error_m.max_steady']) &&
                    r['centroid_error_m.max_steady'] <= r['thresholds_m.centroid'] &&
                    isNum(r['pairwise_error_m.max_steady']) &&
                    r['pairwise_error_m.max_steady'] <= r['thresholds_m.pairwise'];
      series[k].points.push({ x: r.solve_fraction, y: r['pairwise_error_m.max_steady'],
                              hollow: !settled, href: r.replay || undefined,
                              title: r.scenario + ', ' + r.configuration + ' / ' + r.controller +
                                     ', seed ' + r.seed + (r.replay ? ' (click: replay)' : '') });
    });
    box.appendChild(plot({
      x: { label: 'solve fraction' }, y: { label: 'steady pairwise max (m)', log: true },
      series: series,
      caption: 'Every run: its steady pairwise maximum against its solve fraction; hollow: did ' +
               'not settle. A point with a kept record links to its replay.'
    }));
    if (runs.some(function (r) { return r.configuration_group; })) triggerFigures(runs);
  }

  /// The trigger study's curves (tools/plot_triggers.py): one point per configuration x
  /// controller, its runs pooled; the error of a run is max(centre / judge, pairwise / judge).
  function triggerFigures(runs) {
    var s = section('trigger', 'Trigger study: solves against the error held',
                    'A policy is a configuration group (its thresholds varied) or a single ' +
                    'configuration. A point: the median solve fraction of its runs against ' +
                    'their worst (or median) error, max(centre max / centre threshold, ' +
                    'pairwise max / pairwise threshold): 1 is on the thresholds.');
    var families = ['all'].concat(uniq(runs.map(function (r) { return r.family; })));
    var state = { family: 'all', statistic: 'worst' };
    var box = el('div', { class: 'figures' });
    picker(s, 'family', families, function (v) { state.family = v; draw(); });
    picker(s, 'error', ['worst', 'median'], function (v) { state.statistic = v; draw(); });
    s.appendChild(box);
    function draw() {
      while (box.firstChild) box.removeChild(box.firstChild);
      var keys = [], by = {};
      runs.forEach(function (r) {
        if (state.family !== 'all' && r.family !== state.family) return;
        var key = r.configuration + ' / ' + r.controller;
        if (!by[key]) { by[key] = []; keys.push(key); }
        by[key].push(r);
      });
      var policies = [], lines = {};
      keys.forEach(function (key) {
        var rs = by[key], first = rs[0];
        var errors = rs.map(function (r) {
          return Math.max(r['centroid_error_m.max_steady'] / r['thresholds_m.centroid'],
                          r['pairwise_error_m.max_steady'] / r['thresholds_m.pairwise']);
        }).filter(isNum);
        var policy = first.configuration_group || first.configuration;
        if (!lines[policy]) { lines[policy] = []; policies.push(policy); }
        var varied = Object.keys(first).filter(function (c) { return c.indexOf('varied.') === 0; })
                                       .sort().map(function (c) { return first[c]; });
        lines[policy].push({
          x: median(rs.map(function (r) { return r.solve_fraction; })),
          y: state.statistic === 'worst' ? Math.max.apply(null, errors) : median(errors),
          order: varied, title: key + ': ' + rs.length + ' runs'
        });
      });
      var series = policies.map(function (p, k) {
        var pts = lines[p].sort(function (a, b) { return compareValues(a.order, b.order); });
        return { name: p, colour: PALETTE[k % PALETTE.length], line: true, points: pts };
      });
      box.appendChild(plot({
        width: 620, height: 400,
        x: { label: 'median solve fraction' },
        y: { label: state.statistic + ' error / threshold', log: true },
        series: series, hlines: [{ y: 1, label: 'on the thresholds' }],
        caption: 'Each policy through its thresholds (family: ' + state.family + ').'
      }));
    }
    draw();
  }

  function sweepFigures() {
    var s = section('figures', 'Figures');
    var cells = records('cells');
    var normalised = S.gap === 'normalised';
    var gapKey = normalised ? 'library.median_normalised_gap' : 'library.median_gap';
    // The compromise's closed-loop criterion (bench/sweep_summary.cpp): every closed loop's
    // median errors within the summary's thresholds; the loops are found by their columns.
    var centroidKeys = tableById('cells').columns.filter(function (c) {
      return /median_centroid_error_m$/.test(c);
    });
    var th = S.thresholds || {};
    function loopsMet(c) {
      return centroidKeys.every(function (k) {
        var p = k.replace(/centroid_error_m$/, 'pairwise_error_m');
        return isNum(c[k]) && c[k] <= th.centroid_m && isNum(c[p]) && c[p] <= th.pairwise_m;
      });
    }
    var withinKeys = centroidKeys;
    var box = figures(s);
    var lib = cells.filter(function (c) { return isNum(c['library.median_seconds']); });
    function name(c) { return c['settings.particles'] + '\u00d7' + c['settings.iterations']; }
    var points = lib.map(function (c) {
      var met = loopsMet(c);
      return { x: c['library.median_seconds'], y: c[gapKey], label: name(c),
               hollow: withinKeys.length > 0 && !met, big: c.compromise === 'compromise',
               title: 'cell ' + c.cell + ': M=' + c['settings.particles'] + ', NIT=' +
                      c['settings.iterations'] + (c.compromise ? ' (' + c.compromise + ')' : '') };
    });
    var front = lib.filter(function (c) { return c.pareto; })
                   .sort(function (a, b) { return a['library.median_seconds'] -
                                                  b['library.median_seconds']; })
                   .map(function (c) { return { x: c['library.median_seconds'], y: c[gapKey] }; });
    if (lib.length) {
      box.appendChild(plot({
        width: 620, height: 420,
        x: { label: 'median solve seconds', log: true },
        y: { label: 'median ' + (normalised ? 'normalised ' : 'relative ') + 'gap', log: true },
        series: [{ name: 'cells', colour: withinKeys.length ? '#1f77b4' : '#888',
                   points: points },
                 { name: 'Pareto front', colour: '#d62728', line: true, markers: false,
                   dash: '4 2', points: front }],
        hlines: isNum(S.gap_tolerance) ? [{ y: S.gap_tolerance, label: 'gap tolerance' }] : [],
        caption: 'Quality against time, every cell M\u00d7NIT; the Pareto front dashed; the ' +
                 'compromise circled large. ' + (withinKeys.length ? 'Hollow: the closed loop ' +
                 'missed its thresholds. ' : '') + 'A gap <= 0 sits on the bottom as a triangle.'
      }));
    }
    var combos = uniq(cells.map(function (c) {
      return 'w=' + c['settings.inertia'] + ', c1=' + c['settings.cognitive'] + ', c2=' +
             c['settings.social'];
    }));
    var comboBox = el('div', { class: 'figures' });
    var combo = combos[0];
    if (combos.length > 1) picker(s, 'w, c1, c2', combos, function (v) { combo = v; draw(); });
    s.appendChild(comboBox);
    function draw() {
      while (comboBox.firstChild) comboBox.removeChild(comboBox.firstChild);
      var mine = cells.filter(function (c) {
        return 'w=' + c['settings.inertia'] + ', c1=' + c['settings.cognitive'] + ', c2=' +
               c['settings.social'] === combo;
      });
      var ms = uniq(mine.map(function (c) { return c['settings.particles']; }))
                 .sort(function (a, b) { return a - b; });
      var nits = uniq(mine.map(function (c) { return c['settings.iterations']; }))
                   .sort(function (a, b) { return a - b; });
      function at(m, n, key) {
        for (var k = 0; k < mine.length; k++) {
          var c = mine[k];
          if (c['settings.particles'] === ms[m] && c['settings.iterations'] === nits[n]) {
            return c[key];
          }
        }
        return null;
      }
      var maps = [[gapKey, 'median gap', true], ['library.median_seconds', 'median solve s', true]];
      tableById('cells').columns.forEach(function (c) {
        if (/median_(centroid|pairwise)_error_m$/.test(c)) maps.push([c, c, false]);
      });
      maps.forEach(function (m) {
        comboBox.appendChild(heatmap({
          rows: ms.map(function (v) { return 'M=' + v; }),
          cols: nits.map(function (v) { return 'NIT=' + v; }),
          log: m[2], label: m[1],
          value: function (r, c) { return at(r, c, m[0]); },
          caption: m[0] + ' over M x NIT (' + combo + ').'
        }));
      });
    }
    if (cells.length) draw();
  }

  function compareFigures() {
    var s = section('figures', 'Figures');
    var normalised = S.gap === 'normalised';
    var gapKey = normalised ? 'median_normalised_gap' : 'median_gap';
    var backends = records('backends');
    var box = figures(s);
    box.appendChild(plot({
      width: 600, height: 400,
      x: { label: 'solve seconds, median (p50)', log: true },
      y: { label: 'median ' + (normalised ? 'normalised ' : 'relative ') + 'gap', log: true },
      series: backends.map(function (b, k) {
        return { name: b.label, colour: PALETTE[k % PALETTE.length],
                 points: [{ x: b.seconds_p50, y: b[gapKey], label: b.label,
                            title: b.label + ': success rate ' + fmt(b.success_rate) }] };
      }),
      caption: 'Each backend over every run on the library: the median gap against the median ' +
               'solve time. A gap <= 0 sits on the bottom as a triangle.'
    }));
    var problems = records('problems');
    var names = uniq(problems.map(function (p) { return p.problem; }));
    var labels = backends.map(function (b) { return b.label; });
    function at(b, p, key) {
      for (var k = 0; k < problems.length; k++) {
        if (problems[k].backend === labels[b] && problems[k].problem === names[p]) {
          return problems[k][key];
        }
      }
      return null;
    }
    box.appendChild(heatmap({
      rows: labels, cols: names, log: true, label: 'median gap',
      value: function (b, p) {
        var v = at(b, p, gapKey);
        return v === null || v === undefined ? at(b, p, 'median_gap') : v;
      },
      caption: 'The median gap per backend and problem (the relative gap where the normalised ' +
               'one is not defined).'
    }));
    box.appendChild(heatmap({
      rows: labels, cols: names, log: true, label: 'p50 seconds',
      value: function (b, p) { return at(b, p, 'seconds_p50'); },
      caption: 'The median solve time per backend and problem.'
    }));
  }

  // ---- the page ------------------------------------------------------------------------------
  var kinds = { suite: 'suite', sweep: 'sweep', compare: 'comparison' };
  document.title = 'etdmpc ' + (kinds[D.kind] || D.kind) + ' report: ' + D.name;
  document.getElementById('title').textContent = document.title;
  document.getElementById('description').textContent = D.description || '';
  var facts = ['from ' + D.source];
  Object.keys(S).forEach(function (k) {
    var v = S[k];
    if (k === 'schema' || k === 'name' || k === 'description') return;
    if (v === null || typeof v !== 'object' || (Array.isArray(v) && v.every(function (x) {
      return x === null || typeof x !== 'object'; }) && v.length <= 12)) {
      facts.push(k + ': ' + fmt(v));
    }
  });
  document.getElementById('facts').textContent = facts.join(' \u00b7 ');
  if (D.kind === 'suite') suiteFigures();
  else if (D.kind === 'sweep') sweepFigures();
  else if (D.kind === 'compare') compareFigures();
  D.tables.forEach(function (t) {
    var s = section(t.id, t.title + ' (' + t.rows.length + ' rows)');
    renderTable(t, s);
  });

  window.etdmpcReport = {
    ready: true,
    kind: D.kind,
    data: D,
    tables: function () { return D.tables.map(function (t) { return t.id; }); },
    /// The table's cells as shown, row by row (the text of each cell).
    shown: function (id) {
      var rows = document.getElementById('table-' + id).tBodies[0].rows;
      return Array.prototype.map.call(rows, function (tr) {
        return Array.prototype.map.call(tr.cells, function (td) { return td.textContent; });
      });
    },
    /// The row indices into the table's data in the order shown.
    order: function (id) { return tableState[id].order.slice(); },
    sortBy: sortBy
  };
})();
