// The uavfarm episode viewer: tables, an episode grid and episode pages over the documents
// of coordinator/viewer/viewer_data.h (an episode is the export's "uavfarm.episode.v1" object,
// docs/reports.md) — fetched from the API when served by `uavfarm view`,
// read from data/*.js when written as a static site. Replies and code come from LLMs: they
// are always inserted as text, never as HTML.
'use strict';

const STATIC = window.UAVFARM_STATIC || null;
const POLL_MS = 3000;
let pollTimer = null;

// ---------------------------------------------------------------------------------------------
// Data.

function getJson(path) {
  return fetch(path, {cache: 'no-store'}).then((r) =>
    r.json().then((body) => {
      if (!r.ok) throw new Error(body.error || ('HTTP ' + r.status));
      return body;
    }));
}

const episodeWaiters = {};
window.UAVFARM_EPISODE_LOADED = (doc) => {
  const waiter = episodeWaiters[doc.episode_id];
  if (waiter) {
    delete episodeWaiters[doc.episode_id];
    waiter(doc);
  }
};

// In a static site an episode is a script named by its hash id; keys are looked up in the lists.
function staticEpisodeId(query) {
  for (const cap of Object.keys(STATIC.lists)) {
    for (const row of STATIC.lists[cap].episodes) {
      if (row.key === query || row.episode_id === query ||
          (query.length >= 6 && row.episode_id.startsWith(query))) {
        return row.episode_id;
      }
    }
  }
  return null;
}

const api = {
  run() {
    return STATIC ? Promise.resolve(STATIC.run) : getJson('api/run');
  },
  list(cap) {
    if (!STATIC) return getJson('api/episodes?cap=' + encodeURIComponent(cap));
    const list = STATIC.lists[String(cap)];
    return list ? Promise.resolve(list) : Promise.reject(new Error('no episodes at cap ' + cap));
  },
  episode(query) {
    if (!STATIC) return getJson('api/episode?id=' + encodeURIComponent(query));
    const id = staticEpisodeId(query);
    if (!id) return Promise.reject(new Error('no episode ' + query));
    return new Promise((resolve, reject) => {
      episodeWaiters[id] = resolve;
      const script = document.createElement('script');
      script.src = 'data/episodes/' + id + '.js';
      script.onerror = () => reject(new Error('cannot load ' + script.src));
      document.body.appendChild(script);
    });
  },
};

// ---------------------------------------------------------------------------------------------
// DOM helpers: text only, so nothing from a reply is ever parsed as HTML.

function el(tag, attrs, ...children) {
  const node = document.createElement(tag);
  for (const [name, value] of Object.entries(attrs || {})) {
    if (value === null || value === undefined || value === false) continue;
    if (name === 'class') node.className = value;
    else if (name.startsWith('on')) node.addEventListener(name.slice(2), value);
    else node.setAttribute(name, value);
  }
  for (const child of children.flat()) {
    if (child === null || child === undefined || child === false) continue;
    node.appendChild(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

const SVG_NS = 'http://www.w3.org/2000/svg';
function svg(tag, attrs, ...children) {
  const node = document.createElementNS(SVG_NS, tag);
  for (const [name, value] of Object.entries(attrs || {})) node.setAttribute(name, value);
  for (const child of children.flat()) {
    if (child === null || child === undefined) continue;
    node.appendChild(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

function pct(x) { return x === null || x === undefined ? '–' : (100 * x).toFixed(1) + '%'; }
function fixed(x, d) { return x === null || x === undefined ? '–' : Number(x).toFixed(d); }
function vec(a) { return '[' + a.map((v, i) => (i === 3 ? v.toFixed(0) : v.toFixed(1))).join(', ') + ']'; }

function outcomeClass(row) {
  if (row.status === 'failed') return 'failed';
  if (row.completeness === null || row.completeness === undefined) return 'pending';
  if (row.success) return 'ok';
  return row.completeness > 0 ? 'partial' : 'bad';
}

function parseQuery(text) {
  const params = {};
  for (const [k, v] of new URLSearchParams(text || '')) params[k] = v;
  return params;
}

function episodeHref(key) { return '#/episode?id=' + encodeURIComponent(key); }

function setMain(...children) {
  const main = document.getElementById('main');
  main.replaceChildren(...children);
}

function showError(error) {
  setMain(el('p', {class: 'error'}, 'Error: ' + error.message));
}

// ---------------------------------------------------------------------------------------------
// Overview: the run and the report's tables, each cell linked to its episodes.

function renderTable(table) {
  const head = [];
  const groups = table.columns.map((c) => c.group || '');
  if (groups.some((g) => g)) {
    const cells = [];
    for (let i = 0; i < groups.length;) {
      let span = 1;
      while (i + span < groups.length && groups[i + span] === groups[i]) span++;
      cells.push(el('th', {colspan: span, class: 'text'}, groups[i]));
      i += span;
    }
    head.push(el('tr', {}, cells));
  }
  head.push(el('tr', {}, table.columns.map((c, i) => el('th', {class: i === 0 ? 'text' : ''}, c.header))));
  const body = table.rows.map((row) => el('tr', {}, row.cells.map((cell) => {
    if (!cell) return el('td', {});
    const text = cell.kind === 'text' ? cell.text : cell.formatted;
    const content = cell.episodes ? el('a', {href: '#/episodes?' + cell.episodes}, text) : text;
    const td = el('td', {class: cell.kind === 'text' ? 'text' : ''},
                  cell.emphasis ? el('strong', {}, content) : content);
    return td;
  })));
  return el('div', {class: 'card', id: 'table-' + table.label},
    el('h3', {}, table.provenance ? table.provenance + ': ' + table.title : table.title),
    el('table', {}, el('thead', {}, head), el('tbody', {}, body)),
    (table.notes || []).map((n) => el('p', {class: 'muted small'}, n)));
}

// The synthetic provider's replies test the farm; they are never evidence about a model, and a
// page that shows them says so first, as every report does.
function syntheticBanner(what) {
  return el('p', {class: 'banner', id: 'synthetic-banner'}, 'SYNTHETIC LLM — ', what,
    ' came from the synthetic provider, a seeded error model that tests the farm: never evidence about a model.');
}

function runHeader(run) {
  const c = run.counts;
  const finished = c.done + c.failed + c.cancelled;
  return el('div', {},
    run.report && run.report.synthetic ? syntheticBanner("This run's replies") : null,
    el('h1', {}, run.name || run.sweep_id, ' ', el('span', {class: 'badge ' + run.state}, run.state)),
    el('p', {class: 'muted'}, 'Sweep ', run.sweep_id, ' — ', finished, ' of ', c.total,
       ' episodes finished (', c.done, ' done, ', c.failed, ' failed, ', c.running, ' running, ',
       c.pending, ' pending); headline cap ', run.headline_cap),
    el('div', {class: 'progress'}, el('div', {style: 'width:' + (c.total ? 100 * finished / c.total : 0) + '%'})));
}

function renderOverview(run) {
  document.getElementById('run-title').textContent = (run.name || '') + ' · ' + run.sweep_id;
  const parts = [runHeader(run)];
  if (!run.report) {
    parts.push(el('p', {class: 'muted'}, 'No episode has a result yet.'));
  } else {
    parts.push(el('pre', {}, run.report.headline));
    for (const table of run.report.tables) parts.push(renderTable(table));
  }
  setMain(...parts);
}

// ---------------------------------------------------------------------------------------------
// Episodes: filters, a grid of method × task × repetition coloured by outcome, and the list.

function matches(row, f) {
  if (f.method && row.method !== f.method) return false;
  if (f.suite && row.suite !== f.suite) return false;
  if (f.task && row.task !== f.task) return false;
  if (f.config !== undefined && f.config !== '' && row.config !== f.config) return false;
  if (f.failed === '1' && (row.success || (row.status !== 'done' && row.status !== 'failed'))) return false;
  return true;
}

function filterBar(run, f, tasks) {
  const update = (name, value) => {
    const next = Object.assign({}, f, {[name]: value});
    for (const k of Object.keys(next)) if (next[k] === '' || next[k] === undefined) delete next[k];
    location.hash = '#/episodes?' + new URLSearchParams(next).toString();
  };
  const select = (name, label, values) => el('label', {}, label,
    el('select', {name, onchange: (e) => update(name, e.target.value)},
      el('option', {value: ''}, 'all'),
      values.map((v) => el('option', {value: v, selected: String(f[name] || '') === String(v) ? 'selected' : null}, v))));
  return el('div', {class: 'card filters'},
    select('method', 'Method', run.methods), select('suite', 'Suite', run.suites),
    select('config', 'Config', run.configs), select('task', 'Task', tasks),
    el('label', {}, 'Cap', el('select', {name: 'cap', onchange: (e) => update('cap', e.target.value)},
      run.caps.map((c) => el('option', {value: c, selected: Number(f.cap ?? run.headline_cap) === c ? 'selected' : null}, c)))),
    el('label', {}, el('input', {type: 'checkbox', name: 'failed', checked: f.failed === '1' ? 'checked' : null,
      onchange: (e) => update('failed', e.target.checked ? '1' : '')}), 'not successful only'),
    el('span', {class: 'legend muted small'},
      el('span', {class: 'sq ok'}), ' success', el('span', {class: 'sq partial'}), ' partial',
      el('span', {class: 'sq bad'}), ' none', el('span', {class: 'sq failed'}), ' failed to run',
      el('span', {class: 'sq pending'}), ' no result'));
}

function renderGrid(rows) {
  const cards = [];
  const suites = [...new Set(rows.map((r) => r.suite))];
  for (const suite of suites) {
    const inSuite = rows.filter((r) => r.suite === suite);
    const tasks = [...new Set(inSuite.map((r) => r.task))];
    const lines = [...new Set(inSuite.map((r) => r.method + ' · config ' + r.config))];
    const head = el('tr', {}, el('th', {class: 'text'}, 'method · config'),
                    tasks.map((t) => el('th', {class: 'text'}, t.replace(/^.*\//, ''))));
    const body = lines.map((line) => el('tr', {}, el('td', {class: 'text'}, line), tasks.map((t) => {
      const cell = inSuite.filter((r) => r.task === t && r.method + ' · config ' + r.config === line);
      return el('td', {class: 'cell'}, cell.map((r) => el('a', {
        href: episodeHref(r.key), class: 'sq ' + outcomeClass(r),
        title: r.key + ' — ' + r.status + (r.completeness === null ? '' : ', completeness ' + fixed(r.completeness, 3))})));
    })));
    cards.push(el('div', {class: 'card grid'}, el('h3', {}, suite),
                  el('table', {}, el('thead', {}, head), el('tbody', {}, body))));
  }
  return cards;
}

function renderList(rows) {
  const head = el('tr', {}, ['Key', 'Status', 'Completeness', 'SR', 'Iterations', 'Tokens', 'Cost (USD)', 'Failure']
    .map((h, i) => el('th', {class: i === 0 || i === 7 ? 'text' : ''}, h)));
  const body = rows.map((r) => el('tr', {},
    el('td', {class: 'text'}, el('a', {href: episodeHref(r.key)}, r.key)),
    el('td', {}, r.status), el('td', {}, fixed(r.completeness, 3)),
    el('td', {}, r.success === null ? '–' : (r.success ? '1' : '0')), el('td', {}, r.iterations),
    el('td', {}, r.tokens === null ? '–' : r.tokens), el('td', {}, fixed(r.cost_usd, 4)),
    el('td', {class: 'text'}, r.failure)));
  return el('div', {class: 'card'}, el('table', {id: 'episode-list'}, el('thead', {}, head), el('tbody', {}, body)));
}

function renderEpisodes(run, list, f) {
  const rows = list.episodes.filter((r) => matches(r, f));
  const tasks = [...new Set(list.episodes.filter((r) => !f.suite || r.suite === f.suite).map((r) => r.task))];
  setMain(runHeader(run), filterBar(run, f, tasks),
    el('p', {class: 'muted'}, rows.length, ' of ', list.sweep_episodes, ' episodes at cap ', list.cap),
    ...renderGrid(rows), renderList(rows));
}

// ---------------------------------------------------------------------------------------------
// One episode: timeline, code with highlighting and diff, flight figures, observation, verdict,
// actions.

const PY_TOKEN = /(#.*$)|("""[\s\S]*?"""|'''[\s\S]*?'''|"(?:\\.|[^"\\])*"|'(?:\\.|[^'\\])*')|\b(and|as|break|class|continue|def|elif|else|except|False|finally|for|from|if|import|in|is|lambda|None|not|or|pass|raise|return|True|try|while|with|yield)\b|\b(\d+(?:\.\d*)?(?:e[+-]?\d+)?)\b|\b([A-Za-z_]\w*)(?=\s*\()/gm;

function highlightLine(line) {
  const out = [];
  let last = 0;
  PY_TOKEN.lastIndex = 0;
  for (let m; (m = PY_TOKEN.exec(line)) !== null;) {
    if (m[0] === '') { PY_TOKEN.lastIndex++; continue; }
    if (m.index > last) out.push(line.slice(last, m.index));
    const cls = m[1] ? 'com' : m[2] ? 'str' : m[3] ? 'kw' : m[4] ? 'num' : 'call';
    out.push(el('span', {class: cls}, m[0]));
    last = m.index + m[0].length;
  }
  if (last < line.length) out.push(line.slice(last));
  return out;
}

function codeBlock(code) {
  const lines = code.split('\n');
  return el('pre', {class: 'code'}, lines.map((line, i) =>
    el('div', {}, el('span', {class: 'ln'}, i + 1), highlightLine(line))));
}

// Line diff by longest common subsequence (code is at most a few hundred lines).
function diffLines(a, b) {
  const n = a.length, m = b.length;
  const lcs = Array.from({length: n + 1}, () => new Int32Array(m + 1));
  for (let i = n - 1; i >= 0; i--) {
    for (let j = m - 1; j >= 0; j--) {
      lcs[i][j] = a[i] === b[j] ? lcs[i + 1][j + 1] + 1 : Math.max(lcs[i + 1][j], lcs[i][j + 1]);
    }
  }
  const out = [];
  let i = 0, j = 0;
  while (i < n || j < m) {
    if (i < n && j < m && a[i] === b[j]) { out.push([' ', a[i]]); i++; j++; }
    else if (j < m && (i === n || lcs[i][j + 1] >= lcs[i + 1][j])) { out.push(['+', b[j]]); j++; }
    else { out.push(['-', a[i]]); i++; }
  }
  return out;
}

function diffBlock(before, after) {
  return el('pre', {class: 'code diff'}, diffLines(before.split('\n'), after.split('\n')).map(([op, line]) =>
    el('div', {class: op === '+' ? 'add' : op === '-' ? 'del' : ''}, el('span', {class: 'ln'}, op), highlightLine(line))));
}

// The flown path as points [x, y, z, yaw, t]: where the first skill call started, then where
// each one ended.
function flightPoints(it) {
  const calls = it.flight.skill_calls;
  if (!calls.length) return [];
  return [calls[0].before.concat([calls[0].t_start])].concat(calls.map((c) => c.after.concat([c.t_end])));
}

// The iteration's action rows: the flown actions in flight order, numbered, then the expected
// transitions nothing matched; null when the scoring settings did not resolve.
function actionRows(it) {
  if (!it.actions) return null;
  let n = 0;
  return it.actions.map((a) => Object.assign({number: a.flown ? ++n : null}, a));
}

// The ground truth as a path from the flight's start: its waypoints and headings.
function truthPath(ep, it) {
  const pts = flightPoints(it);
  const start = pts.length ? pts[0] : [0, 0, -10, 0];  // The published start.
  const out = [[start[0], start[1], start[2], start[3]]];
  let [x, y, z, yaw] = start;
  for (const a of ep.task.ground_truth) {
    x += a[0]; y += a[1]; z += a[2]; yaw = (yaw + a[3] + 360) % 360;
    out.push([x, y, z, yaw]);
  }
  return out;
}

// Top-down figure, North up and East right, to scale; heading arrows at the end of every skill
// call (flown) and at every expected waypoint (ground truth); numbered actions.
function topDownFigure(ep, it) {
  const W = 460, H = 440, PAD = 36;
  const flown = flightPoints(it);
  const rows = actionRows(it) || [];
  const truth = truthPath(ep, it);
  const all = flown.concat(truth);
  let minE = Math.min(...all.map((p) => p[1])), maxE = Math.max(...all.map((p) => p[1]));
  let minN = Math.min(...all.map((p) => p[0])), maxN = Math.max(...all.map((p) => p[0]));
  const span = Math.max(maxE - minE, maxN - minN, 4);
  const cx = (minE + maxE) / 2, cy = (minN + maxN) / 2;
  const scale = Math.min(W, H - 40) - 2 * PAD;
  const sx = (e) => W / 2 + (e - cx) / span * scale;
  const sy = (n) => (H - 40) / 2 + 4 - (n - cy) / span * scale;
  const arrowLen = 12;
  const arrow = (p, color) => {
    const rad = p[3] * Math.PI / 180;
    const x1 = sx(p[1]), y1 = sy(p[0]);
    const x2 = x1 + arrowLen * Math.sin(rad), y2 = y1 - arrowLen * Math.cos(rad);
    return svg('line', {x1, y1, x2, y2, stroke: color, 'stroke-width': 2, 'marker-end': 'url(#head-' + color.slice(1) + ')'});
  };
  const marker = (color) => svg('marker', {id: 'head-' + color.slice(1), viewBox: '0 0 6 6', refX: 3, refY: 3,
    markerWidth: 5, markerHeight: 5, orient: 'auto-start-reverse'}, svg('path', {d: 'M0,0 L6,3 L0,6 z', fill: color}));
  // Labels of points that (nearly) coincide are stacked instead of printed over each other, and
  // kept inside the figure.
  const placed = [];
  const label = (x, y, text, attrs) => {
    x = Math.max(4, Math.min(W - 24, x));
    y = Math.max(12, Math.min(H - 44, y));
    while (placed.some((p) => Math.abs(p[0] - x) < 22 && Math.abs(p[1] - y) < 11)) y += 12;
    placed.push([x, y]);
    return svg('text', Object.assign({x, y, 'font-size': 11}, attrs), text);
  };
  const parts = [svg('defs', {}, marker('#0b62a4'), marker('#8a8f98'))];
  parts.push(svg('rect', {x: 0, y: 0, width: W, height: H, fill: '#fff'}));
  parts.push(svg('polyline', {points: truth.map((p) => sx(p[1]) + ',' + sy(p[0])).join(' '), fill: 'none',
    stroke: '#8a8f98', 'stroke-width': 2, 'stroke-dasharray': '6 4'}));
  truth.slice(1).forEach((p, k) => {
    parts.push(arrow(p, '#8a8f98'));
    const missed = rows.some((r) => r.status === 'missed' && r.expected_index === k + 1);
    parts.push(svg('rect', {x: sx(p[1]) - 5, y: sy(p[0]) - 5, width: 10, height: 10, fill: missed ? '#d55e00' : '#8a8f98'}));
    parts.push(label(sx(p[1]) + 8, sy(p[0]) + 14, 'E' + (k + 1), {fill: '#5a5f68'}));
  });
  if (flown.length) {
    parts.push(svg('polyline', {points: flown.map((p) => sx(p[1]) + ',' + sy(p[0])).join(' '), fill: 'none',
      stroke: '#0b62a4', 'stroke-width': 2.5}));
    for (const call of it.flight.skill_calls) parts.push(arrow(call.after, '#0b62a4'));
  }
  rows.forEach((row) => {
    if (!row.after) return;
    const bad = row.status === 'mismatch';
    parts.push(svg('circle', {cx: sx(row.after[1]), cy: sy(row.after[0]), r: 6, fill: bad ? '#d55e00' : '#0b62a4'}));
    parts.push(label(sx(row.after[1]) - 16, sy(row.after[0]) - 8, String(row.number),
      {'font-weight': bad ? 700 : 400, fill: bad ? '#d55e00' : '#0b62a4'}));
  });
  parts.push(svg('text', {x: 8, y: H - 22, 'font-size': 11, fill: '#5a5f68'},
    'Seen from above: North up, East right, ' + span.toFixed(0) + ' m across.'));
  parts.push(svg('text', {x: 8, y: H - 8, 'font-size': 11, fill: '#5a5f68'},
    'Blue: flown, arrows = heading; grey dashed: expected (E1…); orange: mismatch.'));
  parts.push(svg('text', {x: W - 18, y: 20, 'font-size': 12, 'font-weight': 700, fill: '#5a5f68'}, 'N'));
  parts.push(svg('line', {x1: W - 14, y1: 40, x2: W - 14, y2: 24, stroke: '#5a5f68', 'stroke-width': 1.5}));
  return svg('svg', {width: W, height: H, viewBox: '0 0 ' + W + ' ' + H, class: 'fig', id: 'fig-topdown',
    role: 'img', 'aria-label': 'flight path seen from above'}, parts);
}

// Altitude (−z) over simulated time, with the expected altitudes as dashed levels.
function altitudeFigure(ep, it) {
  const W = 460, H = 260, L = 44, R = 12, T = 12, B = 40;
  const flown = flightPoints(it);
  const truth = truthPath(ep, it);
  const alts = flown.map((p) => -p[2]).concat(truth.map((p) => -p[2]));
  let lo = Math.min(...alts), hi = Math.max(...alts);
  if (hi - lo < 2) { lo -= 1; hi += 1; }
  const tMax = Math.max(1, ...flown.map((p) => p[4]));
  const sx = (t) => L + t / tMax * (W - L - R);
  const sy = (a) => T + (hi - a) / (hi - lo) * (H - T - B);
  const parts = [svg('rect', {x: 0, y: 0, width: W, height: H, fill: '#fff'}),
    svg('line', {x1: L, y1: H - B, x2: W - R, y2: H - B, stroke: '#5a5f68'}),
    svg('line', {x1: L, y1: T, x2: L, y2: H - B, stroke: '#5a5f68'})];
  for (const a of [lo, (lo + hi) / 2, hi]) {
    parts.push(svg('text', {x: L - 6, y: sy(a) + 4, 'font-size': 11, 'text-anchor': 'end', fill: '#5a5f68'}, a.toFixed(1)));
  }
  parts.push(svg('text', {x: W - R, y: H - B + 16, 'font-size': 11, 'text-anchor': 'end', fill: '#5a5f68'}, tMax.toFixed(0) + ' s'));
  parts.push(svg('text', {x: L, y: H - B + 16, 'font-size': 11, fill: '#5a5f68'}, '0 s'));
  const levels = [...new Set(truth.map((p) => (-p[2]).toFixed(2)))];
  for (const level of levels) {
    parts.push(svg('line', {x1: L, y1: sy(Number(level)), x2: W - R, y2: sy(Number(level)), stroke: '#8a8f98',
      'stroke-dasharray': '6 4'}));
  }
  if (flown.length) {
    parts.push(svg('polyline', {points: flown.map((p) => sx(p[4]) + ',' + sy(-p[2])).join(' '), fill: 'none',
      stroke: '#0b62a4', 'stroke-width': 2.5}));
  }
  parts.push(svg('text', {x: 8, y: H - 6, 'font-size': 11, fill: '#5a5f68'},
    'Altitude (m, −z) over simulated time; dashed: expected altitudes.'));
  return svg('svg', {width: W, height: H, viewBox: '0 0 ' + W + ' ' + H, class: 'fig', id: 'fig-altitude',
    role: 'img', 'aria-label': 'altitude over time'}, parts);
}

function actionsTable(ep, it) {
  const rows = actionRows(it);
  if (!rows) return el('p', {class: 'error'}, 'The episode\'s scoring settings do not resolve: no action table.');
  const matched = rows.filter((r) => r.status === 'matched').length;
  return el('div', {},
    el('p', {}, matched, ' of ', ep.task.ground_truth.length, ' expected actions matched (completeness ',
       fixed(it.completeness, 3), ')'),
    el('table', {id: 'actions'},
      el('thead', {}, el('tr', {}, ['#', 'Flown [dx, dy, dz, dyaw]', 'Expected', 'Verdict']
        .map((h, i) => el('th', {class: i ? 'text' : ''}, h)))),
      el('tbody', {}, rows.map((r) => el('tr', {},
        el('td', {}, r.number === null ? '' : r.number), el('td', {class: 'text'}, r.flown ? vec(r.flown) : '–'),
        el('td', {class: 'text'}, r.expected ? vec(r.expected) + ' (E' + r.expected_index + ')' : '–'),
        el('td', {class: 'text status-' + r.status},
           r.status + (r.matched_expected && r.matched_expected !== r.number ? ' (expected ' + r.matched_expected + ')' : '')))))));
}

function iterationClass(it) {
  return it.success ? 'ok' : it.completeness > 0 ? 'partial' : 'bad';
}

function renderEpisode(ep, params) {
  const byCap = ep.caps.length ? ep.caps[ep.caps.length - 1] : null;
  const chosen = params.it !== undefined ? Number(params.it) : (byCap ? byCap.final_iteration : 0);
  const it = ep.iterations.find((x) => x.iteration === chosen) || ep.iterations[ep.iterations.length - 1];
  const link = (k) => '#/episode?' + new URLSearchParams(Object.assign({}, params, {id: ep.key, it: k})).toString();
  const header = el('div', {},
    ep.synthetic ? syntheticBanner("This episode's replies") : null,
    el('h1', {id: 'episode-key'}, ep.key, ' ', el('span', {class: 'badge ' + ep.status}, ep.status)),
    el('p', {class: 'muted'}, 'id ', ep.episode_id, ' · sweep ', ep.sweep_id, ' · method ', ep.method,
       ' · configuration ', ep.config.name, ep.config.parts.length ? ' (' + ep.config.parts.join(', ') + ')' : '',
       ' · cap ', ep.iteration_cap, ' · ', ep.attempts, ' attempt(s)'),
    el('p', {}, el('strong', {}, 'Task ', ep.task.id, ': '), ep.task.text),
    ep.failure ? el('p', {class: 'error'}, 'Failure: ', ep.failure) : null,
    el('table', {}, el('thead', {}, el('tr', {}, ['Cap', 'Completeness', 'Correct', 'SR', 'From iteration', 'Tokens', 'Cost (USD)', 'LLM time (s)']
      .map((h) => el('th', {}, h)))),
      el('tbody', {}, ep.caps.map((c) => el('tr', {}, el('td', {}, c.cap), el('td', {}, fixed(c.completeness, 3)),
        el('td', {}, c.correct + ' / ' + c.expected), el('td', {}, c.success ? '1' : '0'),
        el('td', {}, el('a', {href: link(c.final_iteration)}, c.final_iteration)), el('td', {}, c.tokens),
        el('td', {}, fixed(c.cost_usd, 4)), el('td', {}, fixed(c.latency_s, 2)))))));
  if (!it) {
    setMain(header, el('p', {class: 'muted'}, 'No iterations recorded yet.'));
    return;
  }
  const timeline = el('div', {class: 'timeline card', id: 'timeline'}, ep.iterations.map((x) =>
    el('a', {href: link(x.iteration), class: iterationClass(x) + (x === it ? ' selected' : '')},
      'Iteration ', x.iteration, ' · ', fixed(x.completeness, 2), x.verdict ? ' · ' + x.verdict : '')));
  const previous = ep.iterations.find((x) => x.iteration === it.iteration - 1);
  const showDiff = params.diff === '1' && previous;
  const codeCard = el('div', {class: 'card', id: 'code'},
    el('h3', {}, 'Code of iteration ', it.iteration, ' ',
      previous ? el('a', {class: 'small', href: '#/episode?' + new URLSearchParams(Object.assign({}, params,
        {id: ep.key, it: it.iteration, diff: showDiff ? '0' : '1'})).toString()},
        showDiff ? '(show code)' : '(diff against iteration ' + previous.iteration + ')') : null),
    it.extraction_error ? el('p', {class: 'error'}, 'No code extracted: ', it.extraction_error)
      : showDiff ? diffBlock(previous.code, it.code) : codeBlock(it.code),
    it.flight.error ? el('p', {class: 'error'}, 'Interpreter error', it.flight.error_line ? ' (line ' + it.flight.error_line + ')' : '', ': ', it.flight.error) : null,
    it.flight.log ? el('div', {}, el('h3', {}, 'Print output'), el('pre', {}, it.flight.log)) : null);
  const evaluated = it.verdict !== null;
  setMain(header, timeline,
    el('div', {class: 'figs'}, el('div', {class: 'card'}, el('h3', {}, 'Flight'), topDownFigure(ep, it),
      el('p', {class: 'muted small'}, it.flight.skill_calls.length, ' skill calls, ', fixed(it.flight.sim_time_s, 1), ' s simulated',
         it.flight.collided ? ', COLLIDED' : '')),
      el('div', {class: 'card'}, el('h3', {}, 'Altitude'), altitudeFigure(ep, it))),
    codeCard,
    el('div', {class: 'card', id: 'observation'}, el('h3', {}, 'Observation (what the evaluator saw)'),
      el('pre', {}, it.observation || '(none)')),
    evaluated ? el('div', {class: 'card', id: 'evaluator'}, el('h3', {}, 'Evaluator'),
      el('p', {}, 'Verdict: ', el('span', {class: it.verdict === 'YES' ? 'verdict-yes' : 'verdict-no'}, it.verdict),
         it.verdict_note ? ' (' + it.verdict_note + ')' : '', ' · ', it.evaluator_model || 'model not reported',
         ' · finish ', it.evaluator_truncated ? 'length (CUT OFF)' : (it.evaluator_finish_reason || 'not reported')),
      el('pre', {}, it.evaluator_reply),
      it.verdict === 'NO' ? el('div', {}, el('h3', {}, 'Feedback to the generator'), el('pre', {}, it.feedback)) : null) : null,
    el('div', {class: 'card'}, el('h3', {}, 'Actions against the ground truth'), actionsTable(ep, it)),
    el('details', {class: 'card'}, el('summary', {}, 'Generator reply (', it.generator_model || 'model not reported', ', ',
      it.generator_usage.prompt_tokens, ' in / ', it.generator_usage.completion_tokens, ' out, finish ',
      it.generator_truncated ? 'length (CUT OFF)' : (it.generator_finish_reason || 'not reported'), ')'),
      el('pre', {}, it.generator_reply),
      el('p', {class: 'muted small'}, 'Prompt messages (hashes): ', it.prompt_hashes.map((h) => h.slice(0, 12)).join(' '),
         ' · cost $', fixed(it.cost_usd, 6), ' · LLM ', fixed(it.latency_s, 2), ' s · wall ', fixed(it.wall_s, 2), ' s')));
}

// ---------------------------------------------------------------------------------------------
// Routing and refresh.

function route() {
  clearTimeout(pollTimer);
  const hash = location.hash || '#/';
  const q = hash.indexOf('?');
  const path = q < 0 ? hash.slice(1) : hash.slice(1, q);
  const params = parseQuery(q < 0 ? '' : hash.slice(q + 1));
  const follow = (run) => {
    // A running sweep's page follows it; a finished one's never changes.
    if (!STATIC && run.state === 'running') pollTimer = setTimeout(route, POLL_MS);
  };
  if (path === '/episodes') {
    api.run().then((run) => {
      const cap = params.cap !== undefined ? Number(params.cap) : run.headline_cap;
      return api.list(cap).then((list) => { renderEpisodes(run, list, params); follow(run); });
    }).catch(showError);
  } else if (path === '/episode' && params.id) {
    Promise.all([api.run(), api.episode(params.id)]).then(([run, ep]) => {
      document.getElementById('run-title').textContent = (run.name || '') + ' · ' + run.sweep_id;
      renderEpisode(ep, params);
      if (ep.status !== 'done' && ep.status !== 'failed') follow(run);
    }).catch(showError);
  } else {
    api.run().then((run) => { renderOverview(run); follow(run); }).catch(showError);
  }
}

window.addEventListener('hashchange', route);
route();
