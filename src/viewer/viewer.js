// veer's web viewer (DESIGN §6.4). Plain JavaScript, no library and no build step: it loads a
// request, asks veer to plan it, and draws the answer in the plan's local frame (metres east
// and north). Everything it fetches is same-origin.
'use strict';

const SVG = 'http://www.w3.org/2000/svg';
const COLORS = {
  global: '#8a8f99', local: '#1f5fbf', initial: '#d98c00', window: '#9b59b6',
  obstacle: '#444', threat: '#b3261e', margin: '#e06666', predicted: '#c0392b',
  track: '#2c3e50', uav: '#1f5fbf', trail: '#27ae60', volume: '#7a3db8',
};

const state = {
  request: null,    // the request as sent
  geo: false,       // a geographic request (degrees)
  response: null,   // the whole answer
  local: null,      // its PlanResponse (the answer itself, or a geographic answer's `local`)
  origin: null,     // a geographic answer's origin
  confidence: 2,    // k of the k·σ margin
  safety: 0,        // the UAV's safety distance
  obstacles: [],    // what is drawn per obstacle: {id, world, relative, track, result, window}
  volumes: [],      // the answer's own F3548 volumes: {outline, window}
  globalPath: [],   // [[x, y]]
  replay: null,     // a simulation replay
  t: 0, tMin: 0, tMax: 0,
  view: { cx: 0, cy: 0, scale: 1 },
  playing: null,
};

const $ = (id) => document.getElementById(id);

function el(name, attrs, parent) {
  const e = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

function html(name, attrs, text) {
  const e = document.createElement(name);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

const fmt = (v, d = 1) => (v === null || v === undefined || !Number.isFinite(v) ? '–' : v.toFixed(d));
// A probability: 0 as 0, else two significant digits in scientific notation.
const sci = (v) => (v === null || v === undefined || !Number.isFinite(v) ? '–' : (v === 0 ? '0' : v.toExponential(1)));

// ---------------------------------------------------------------- degrees to metres

// A local tangent plane about `o` on WGS84 (meridional and prime-vertical radii at the
// origin): within a few kilometres it is within centimetres of veer's azimuthal-equidistant
// frame, which is all a drawing needs. The plan's own points come from the answer in metres.
function projector(o) {
  const a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
  const lat0 = o.latitude_deg * Math.PI / 180;
  const s = Math.sin(lat0);
  const w = Math.sqrt(1 - e2 * s * s);
  const n = a / w, m = a * (1 - e2) / (w * w * w);
  return (lat, lon) => [
    (lon - o.longitude_deg) * Math.PI / 180 * n * Math.cos(lat0),
    (lat - o.latitude_deg) * Math.PI / 180 * m,
  ];
}

// ---------------------------------------------------------------- loading

function isGeo(req) {
  const p = (req.global_path || [])[0];
  return Boolean(req.qgc_plan || req.obstacles_geojson || (p && 'latitude_deg' in p));
}

function showRequest(req) {
  $('request').value = JSON.stringify(req, null, 2);
}

// Reads any file the viewer knows: a scenario (`request` inside), a request, a `.plan`, a
// GeoJSON FeatureCollection (added to the geographic request in the editor), or a replay.
function loadText(text, name) {
  let doc;
  try {
    doc = JSON.parse(text);
  } catch (e) {
    showProblem({ title: `${name}: not JSON`, detail: String(e.message) });
    return;
  }
  clearProblem();
  if (doc && doc.kind === 'veer-simulation-replay') {
    $('request').dataset.from = name;
    showReplay(doc);
    return;
  }
  if (doc && doc.fileType === 'Plan') {
    // The mission's cruise speed where it has one; the safety distance is the operator's to set.
    const speed = (doc.mission && doc.mission.cruiseSpeed) || 10;
    showRequest({ qgc_plan: doc, obstacles: [], uav: { speed, safety_distance: 10 } });
    return;
  }
  if (doc && doc.type === 'FeatureCollection') {
    let req;
    try { req = JSON.parse($('request').value); } catch (_) { req = null; }
    if (!req || !isGeo(req)) {
      showProblem({ title: `${name}: GeoJSON obstacles need a geographic request`,
        detail: 'Load a request in degrees (or a .plan) first, then drop the GeoJSON.' });
      return;
    }
    req.obstacles_geojson = doc;
    showRequest(req);
    return;
  }
  showRequest(doc && doc.request ? doc.request : doc);
}

async function loadScenarioList() {
  const resp = await fetch('/viewer/scenarios');
  if (!resp.ok) return;
  const names = await resp.json();
  for (const n of names) $('scenario').appendChild(html('option', { value: n }, n));
}

async function loadScenario(name) {
  if (!name) return;
  const resp = await fetch(`/viewer/scenarios/${encodeURIComponent(name)}`);
  loadText(await resp.text(), name);
  $('request').dataset.from = name;
}

// ---------------------------------------------------------------- planning

async function plan() {
  let req;
  try {
    req = JSON.parse($('request').value);
  } catch (e) {
    showProblem({ title: 'The request is not JSON', detail: String(e.message) });
    return;
  }
  const geo = isGeo(req);
  const sent = JSON.parse(JSON.stringify(req));
  // A geographic answer carries its global path as GeoJSON: the viewer draws it from there.
  if (geo) sent.outputs = Array.from(new Set([...(sent.outputs || []), 'geojson']));
  const headers = { 'content-type': 'application/json' };
  const token = $('token').value.trim();
  if (token) headers.authorization = `Bearer ${token}`;
  $('busy').hidden = false;
  $('plan').disabled = true;
  try {
    const resp = await fetch(geo ? '/v1/geo/plan' : '/v1/plan',
      { method: 'POST', headers, body: JSON.stringify(sent) });
    const text = await resp.text();
    let body = null;
    try { body = JSON.parse(text); } catch (_) { body = null; }
    if (!resp.ok) {
      showProblem(body && typeof body === 'object' ? body : { title: `${resp.status}`, detail: text },
        resp.status, resp.headers.get('retry-after'));
      return;
    }
    clearProblem();
    show(sent, geo, body);
  } catch (e) {
    showProblem({ title: 'veer did not answer', detail: String(e.message) });
  } finally {
    $('busy').hidden = true;
    $('plan').disabled = false;
  }
}

function clearProblem() {
  $('problem').hidden = true;
  $('problem').replaceChildren();
}

// An error answer, readably: its status, title and detail, and every field it names.
function showProblem(p, status, retryAfter) {
  const box = $('problem');
  box.replaceChildren();
  const head = status ? `${status} ${p.title || ''}` : (p.title || 'Error');
  box.appendChild(html('h2', {}, head));
  box.dataset.status = status ? String(status) : '';
  if (p.detail) box.appendChild(html('p', {}, p.detail));
  if (status === 401) box.appendChild(html('p', {}, 'Give an API token above: access control is on.'));
  if (status === 429 || status === 503) {
    box.appendChild(html('p', {}, `veer is busy; try again${retryAfter ? ` in ${retryAfter} s` : ''}.`));
  }
  if (Array.isArray(p.errors) && p.errors.length) {
    const ul = html('ul', { id: 'field-errors' });
    for (const e of p.errors) {
      const li = html('li', { 'data-field': e.field || '' });
      li.appendChild(html('code', {}, e.field || '(request)'));
      li.appendChild(document.createTextNode(`: ${e.message || ''}`));
      ul.appendChild(li);
    }
    box.appendChild(ul);
  }
  box.hidden = false;
}

// ---------------------------------------------------------------- the answer's geometry

function polygonXY(poly) {
  return (poly || []).map((p) => [p.x, p.y]);
}

// What to draw of each obstacle of a local request: its polygon in world coordinates (static)
// or about its reference point (tracked, or with an intent), its track and its answer.
function localObstacles(req, local) {
  return (req.obstacles || []).map((o, i) => {
    const id = o.id || `obstacle-${i}`;
    const moving = (o.track && o.track.length) || (o.intent && o.intent.length);
    return {
      id,
      world: moving ? null : polygonXY(o.polygon),
      relative: moving ? polygonXY(o.polygon) : null,
      track: (o.track || []).map((f) => [f.x, f.y]),
      result: local.obstacles.find((r) => r.id === id),
    };
  });
}

function circle(r, n = 24) {
  return Array.from({ length: n }, (_, k) => [r * Math.cos(2 * Math.PI * k / n), r * Math.sin(2 * Math.PI * k / n)]);
}

// The same for a geographic request, projected about the answer's origin.
function geoObstacles(req, resp) {
  const to = projector(resp.origin);
  const local = resp.local;
  const out = (req.obstacles || []).map((o, i) => {
    const id = o.id || `obstacle-${i}`;
    const track = (o.track || []).map((f) => to(f.latitude_deg, f.longitude_deg));
    const intent = (o.intent || []).map((q) => to(q.latitude_deg, q.longitude_deg));
    const moving = track.length || intent.length;
    const reference = track.length ? track[track.length - 1] : (intent[0] || [0, 0]);
    let outline = null;
    if (o.footprint && o.footprint.radius_m) outline = circle(o.footprint.radius_m);
    else if (o.footprint && o.footprint.polygon) outline = polygonXY(o.footprint.polygon);
    else if (o.polygon && o.polygon.length) {
      const w = o.polygon.map((p) => to(p.latitude_deg, p.longitude_deg));
      outline = moving ? w.map(([x, y]) => [x - reference[0], y - reference[1]]) : w;
      if (!moving) return { id, world: outline, relative: null, track, result: local.obstacles.find((r) => r.id === id) };
    }
    return { id, world: moving ? null : outline, relative: moving ? outline : null, track,
      result: local.obstacles.find((r) => r.id === id) };
  });
  // Obstacles from GeoJSON and geofences: drawn as the answer's GeoJSON has them.
  const known = new Set(out.map((o) => o.id));
  for (const f of (resp.geojson && resp.geojson.features) || []) {
    const pr = f.properties || {};
    if (pr.kind !== 'obstacle' || known.has(pr.id) || !f.geometry || f.geometry.type !== 'Polygon') continue;
    const ring = f.geometry.coordinates[0].map(([lon, lat]) => to(lat, lon));
    out.push({ id: pr.id, world: ring, relative: null, track: [], result: local.obstacles.find((r) => r.id === pr.id) });
  }
  // Other operators' intent volumes are there only in their windows.
  const windows = intentWindows(req, resp);
  for (const o of out) if (windows.has(o.id)) o.window = windows.get(o.id);
  return out;
}

// Seconds from a geographic answer's epoch to an F3548 `Time`.
function f3548Seconds(resp, time) {
  return (Date.parse(time.value) - Date.parse(resp.epoch)) / 1000;
}

// When each volume of the request's F3548 intents is there, by its obstacle id (DESIGN
// §9.7): Accepted and Activated intents fly `volumes`, the others `off_nominal_volumes`.
function intentWindows(req, resp) {
  const out = new Map();
  if (!resp.epoch) return out;
  (req.operational_intents || []).forEach((intent, i) => {
    const ref = intent.reference;
    const list = !ref || ref.state === 'Accepted' || ref.state === 'Activated' ? 'volumes' : 'off_nominal_volumes';
    ((intent.details || {})[list] || []).forEach((v, j) => {
      out.set(`${ref ? ref.id : `intent-${i}`}/${list}[${j}]`,
        [f3548Seconds(resp, v.time_start), f3548Seconds(resp, v.time_end)]);
    });
  });
  return out;
}

// The answer's own F3548 volumes in the plan's frame.
function ownVolumes(resp) {
  if (!resp.epoch) return [];
  const to = projector(resp.origin);
  return (resp.f3548_volumes || []).map((v) => ({
    outline: v.volume.outline_polygon.vertices.map((p) => to(p.lat, p.lng)),
    window: [f3548Seconds(resp, v.time_start), f3548Seconds(resp, v.time_end)],
  }));
}

function geoGlobalPath(req, resp) {
  const to = projector(resp.origin);
  const line = ((resp.geojson && resp.geojson.features) || []).find((f) => (f.properties || {}).kind === 'global_path');
  if (line && line.geometry && line.geometry.type === 'LineString') return line.geometry.coordinates.map(([lon, lat]) => to(lat, lon));
  return (req.global_path || []).map((p) => to(p.latitude_deg, p.longitude_deg));
}

function show(req, geo, resp) {
  state.replay = null;
  state.request = req;
  state.geo = geo;
  state.response = resp;
  state.local = geo ? resp.local : resp;
  state.origin = geo ? resp.origin : null;
  // The rule the answer was planned by: safety + k·σ up to the hard horizon, the safety
  // distance beyond it.
  const rule = state.local.safety || {};
  state.confidence = rule.confidence ?? ((req.tracking && req.tracking.confidence) || 2);
  state.safety = rule.safety_distance_m ?? (req.uav ? req.uav.safety_distance : 0);
  state.obstacles = geo ? geoObstacles(req, resp) : localObstacles(req, state.local);
  state.volumes = geo ? ownVolumes(resp) : [];
  state.globalPath = geo ? geoGlobalPath(req, resp) : (req.global_path || []).map((p) => [p.x, p.y]);
  const local = state.local;
  const path = local.path.length ? local.path : ((local.escape && local.escape.path) || []);
  const times = path.map((p) => p.t);
  for (const o of local.obstacles) for (const q of o.predicted) times.push(q.t);
  const start = (req.uav && req.uav.start_time) || 0;
  state.tMin = path.length ? path[0].t : start;
  state.tMax = path.length ? path[path.length - 1].t : Math.max(start, ...times);
  state.hardUntil = (path.length ? path[0].t : start) + (rule.hard_horizon_s ?? Infinity);
  setTimeRange();
  summary();
  windows();
  fit();
  draw();
}

// ---------------------------------------------------------------- time

function setTimeRange() {
  const s = $('time');
  s.min = String(state.tMin);
  s.max = String(state.tMax);
  // Any time: a prediction's own times must be reachable exactly.
  s.step = 'any';
  s.value = String(state.tMin);
  s.disabled = state.tMax <= state.tMin;
  $('play').disabled = s.disabled;
  state.t = state.tMin;
}

// Linear in time between the points `[t, ...]` of `pts`, held at the ends.
function interpolate(pts, t, get) {
  if (!pts.length) return null;
  if (t <= pts[0].t) return get(pts[0]);
  const last = pts[pts.length - 1];
  if (t >= last.t) return get(last);
  let i = 1;
  while (i < pts.length - 1 && pts[i].t < t) i += 1;
  const a = pts[i - 1], b = pts[i];
  const f = (t - a.t) / (b.t - a.t || 1);
  const va = get(a), vb = get(b);
  return va.map((v, k) => v + f * (vb[k] - v));
}

function uavAt(t) {
  const local = state.local;
  const path = local.path.length ? local.path : ((local.escape && local.escape.path) || []);
  return interpolate(path, t, (p) => [p.x, p.y]);
}

// Where obstacle `o` is at `t`: its outline in world coordinates and the k·σ margin.
function obstacleAt(o, t) {
  const pred = o.result ? o.result.predicted : [];
  if (!o.relative) {
    const s = pred.length ? interpolate(pred, t, (p) => [p.sigma]) : [0];
    return { outline: o.world || [], centre: pred.length ? interpolate(pred, t, (p) => [p.x, p.y]) : null, sigma: s[0] };
  }
  if (!pred.length) return { outline: [], centre: null, sigma: 0 };
  const [x, y, sigma, rot] = interpolate(pred, t, (p) => [p.x, p.y, p.sigma, p.rotation || 0]);
  const c = Math.cos(rot), s = Math.sin(rot);
  return { outline: o.relative.map(([u, v]) => [x + c * u - s * v, y + s * u + c * v]), centre: [x, y], sigma };
}

// The time of the closest approach of the answer's path to obstacle `o`'s prediction.
function closestTime(o) {
  const pred = o.result ? o.result.predicted : [];
  let best = [Infinity, state.tMin];
  for (const q of pred) {
    const u = uavAt(q.t);
    if (!u) continue;
    const d = Math.hypot(u[0] - q.x, u[1] - q.y);
    if (d < best[0]) best = [d, q.t];
  }
  return best[1];
}

function pointPolygonDistance(p, poly) {
  if (!poly.length) return Infinity;
  let inside = false, best = Infinity;
  for (let i = 0, j = poly.length - 1; i < poly.length; j = i, i += 1) {
    const [xi, yi] = poly[i], [xj, yj] = poly[j];
    if ((yi > p[1]) !== (yj > p[1]) && p[0] < (xj - xi) * (p[1] - yi) / (yj - yi) + xi) inside = !inside;
    const dx = xj - xi, dy = yj - yi;
    const l2 = dx * dx + dy * dy;
    const f = l2 ? Math.max(0, Math.min(1, ((p[0] - xi) * dx + (p[1] - yi) * dy) / l2)) : 0;
    best = Math.min(best, Math.hypot(p[0] - xi - f * dx, p[1] - yi - f * dy));
  }
  return inside ? -best : best;
}

// ---------------------------------------------------------------- drawing

// The mission: the global path and the answer's path (and a replay's flight). Obstacles
// and traffic far from it do not shrink the view; the ones outside it are marked at its
// edge (`edgeMarks`).
function bounds() {
  const pts = [...state.globalPath];
  if (state.local) {
    for (const p of state.local.path) pts.push([p.x, p.y]);
    if (state.local.escape) for (const p of state.local.escape.path) pts.push([p.x, p.y]);
  }
  if (state.replay) {
    pts.push(...state.replay.global_path);
    for (const f of state.replay.flown) pts.push([f[1], f[2]]);
  }
  if (!pts.length) return null;
  const box = (ps) => {
    const xs = ps.map((p) => p[0]), ys = ps.map((p) => p[1]);
    return [Math.min(...xs), Math.min(...ys), Math.max(...xs), Math.max(...ys)];
  };
  // And what lies near it: within half the mission's size around it.
  const m = box(pts);
  const near = 0.5 * Math.max(m[2] - m[0], m[3] - m[1], 1);
  const close = ([x, y]) => x >= m[0] - near && x <= m[2] + near && y >= m[1] - near && y <= m[3] + near;
  if (state.local) {
    for (const o of state.obstacles) {
      for (const p of [...(o.world || []), ...o.track]) if (close(p)) pts.push(p);
    }
  }
  return box(pts);
}

function fit() {
  const b = bounds();
  const svg = $('map');
  if (!b) return;
  const w = svg.clientWidth || 800, h = svg.clientHeight || 600;
  const span = Math.max(b[2] - b[0], b[3] - b[1], 1);
  state.view = { cx: (b[0] + b[2]) / 2, cy: (b[1] + b[3]) / 2, scale: 0.9 * Math.min(w, h) / span };
}

function toScreen([x, y]) {
  const svg = $('map');
  const w = svg.clientWidth || 800, h = svg.clientHeight || 600;
  return [w / 2 + (x - state.view.cx) * state.view.scale, h / 2 - (y - state.view.cy) * state.view.scale];
}

const pointsAttr = (pts) => pts.map(([x, y]) => `${x},${y}`).join(' ');

function world(svg) {
  const w = svg.clientWidth || 800, h = svg.clientHeight || 600;
  const { cx, cy, scale } = state.view;
  // World metres, y up: every shape below is drawn in the plan's own coordinates.
  return el('g', { id: 'world', transform: `matrix(${scale} 0 0 ${-scale} ${w / 2 - cx * scale} ${h / 2 + cy * scale})` }, svg);
}

const thin = { 'vector-effect': 'non-scaling-stroke', fill: 'none' };

function draw() {
  const svg = $('map');
  svg.replaceChildren();
  el('rect', { x: 0, y: 0, width: '100%', height: '100%', fill: '#fcfcfd' }, svg);
  if (state.replay) return drawReplay(svg);
  if (!state.local) return;
  drawTiles(svg);
  const g = world(svg);
  const local = state.local;
  el('polyline', { id: 'global-path', points: pointsAttr(state.globalPath), stroke: COLORS.global, 'stroke-width': 2, 'stroke-dasharray': '6 4', ...thin }, g);
  for (const [i, w] of local.windows.entries()) {
    el('line', { class: 'window', 'data-window': i, x1: w.entry.x, y1: w.entry.y, x2: w.exit.x, y2: w.exit.y, stroke: COLORS.window, 'stroke-width': 6, 'stroke-opacity': 0.35, ...thin }, g);
    el('polyline', { class: 'initial-detour', points: pointsAttr(w.initial_detour.map((p) => [p.x, p.y])), stroke: COLORS.initial, 'stroke-width': 2, 'stroke-dasharray': '2 3', ...thin }, g);
  }
  for (const [i, v] of state.volumes.entries()) {
    el('polygon', { class: 'own-volume', 'data-volume': i, points: pointsAttr(v.outline), fill: 'none', stroke: COLORS.volume, 'stroke-width': 1, 'stroke-dasharray': '4 3', 'vector-effect': 'non-scaling-stroke' }, g);
  }
  const dyn = el('g', { id: 'dynamic' }, g);
  for (const o of state.obstacles) {
    if (o.relative && o.track.length) {
      const [fx, fy] = o.track[o.track.length - 1];
      el('polygon', { class: 'as-given', 'data-id': o.id, points: pointsAttr(o.relative.map(([u, v]) => [fx + u, fy + v])), fill: 'none', stroke: COLORS.obstacle, 'stroke-width': 1, 'stroke-dasharray': '2 2', 'vector-effect': 'non-scaling-stroke' }, g);
    }
    if (o.track.length) {
      el('polyline', { class: 'track', points: pointsAttr(o.track), stroke: COLORS.track, 'stroke-width': 1.5, ...thin }, g);
      for (const p of o.track) el('circle', { cx: p[0], cy: p[1], r: 2 / state.view.scale, fill: COLORS.track }, g);
    }
    const pred = o.result ? o.result.predicted : [];
    if (o.relative && pred.length > 1) {
      el('polyline', { class: 'predicted', 'data-id': o.id, points: pointsAttr(pred.map((q) => [q.x, q.y])), stroke: COLORS.predicted, 'stroke-width': 1.5, 'stroke-dasharray': '5 3', ...thin }, g);
    }
  }
  // The answer's path, coloured by where each stretch comes from; its vertices exactly the
  // answer's, in `data-path`.
  const path = local.path;
  const line = el('polyline', { id: 'plan-path', points: pointsAttr(path.map((p) => [p.x, p.y])), 'data-path': JSON.stringify(path.map((p) => [p.x, p.y])), stroke: 'none', fill: 'none' }, g);
  line.setAttribute('data-status', local.status);
  for (let i = 1; i < path.length; i += 1) {
    const a = path[i - 1], b = path[i];
    const detour = a.source === 'local' || b.source === 'local';
    el('line', { class: detour ? 'stretch local' : 'stretch global', x1: a.x, y1: a.y, x2: b.x, y2: b.y, stroke: detour ? COLORS.local : COLORS.global, 'stroke-width': detour ? 3 : 2.5, ...thin }, g);
  }
  if (local.escape && local.escape.path.length) {
    el('polyline', { id: 'escape-path', points: pointsAttr(local.escape.path.map((p) => [p.x, p.y])), stroke: COLORS.threat, 'stroke-width': 2, 'stroke-dasharray': '8 3', ...thin }, g);
  }
  const overlay = el('g', { id: 'overlay' }, svg);
  // Where the hard tier ends along the path: k·σ is kept up to here, a risk budget after.
  const hardAt = path.length && state.hardUntil < path[path.length - 1].t ? uavAt(state.hardUntil) : null;
  if (hardAt) {
    const [hx, hy] = toScreen(hardAt);
    el('circle', { id: 'hard-horizon', cx: hx, cy: hy, r: 7, fill: 'none', stroke: COLORS.window, 'stroke-width': 2.5, 'data-x': hardAt[0], 'data-y': hardAt[1], 'data-t': state.hardUntil }, overlay);
    const tag = el('text', { x: hx + 9, y: hy + 14, 'font-size': 10, fill: COLORS.window }, overlay);
    tag.textContent = 'hard horizon';
  }
  for (const p of path) {
    const [sx, sy] = toScreen([p.x, p.y]);
    el('circle', { cx: sx, cy: sy, r: 3, fill: p.source === 'local' ? COLORS.local : COLORS.global }, overlay);
  }
  placeLabels(path, overlay);
  edgeMarks(overlay);
  drawDynamic(dyn, overlay);
  scaleBar(svg);
}

// The map under a geographic plan: the operator's tiles (`--viewer-tiles`, in the page's
// `veer-tiles` meta), Web Mercator, at the zoom whose pixels are nearest the view's, each
// tile placed by projecting its corners into the plan's frame.
function drawTiles(svg) {
  const meta = document.querySelector('meta[name="veer-tiles"]');
  if (!meta || !state.origin) return;
  const template = meta.getAttribute('content');
  const o = state.origin;
  const to = projector(o);
  const w = svg.clientWidth || 800, h = svg.clientHeight || 600;
  const lat0 = o.latitude_deg * Math.PI / 180;
  const metresPerPixel = 1 / state.view.scale;
  const z = Math.max(0, Math.min(19, Math.round(Math.log2(156543.03392 * Math.cos(lat0) / metresPerPixel))));
  const n = 2 ** z;
  const tileX = (lon) => (lon + 180) / 360 * n;
  const tileY = (lat) => (1 - Math.asinh(Math.tan(lat * Math.PI / 180)) / Math.PI) / 2 * n;
  const lonOf = (x) => x / n * 360 - 180;
  const latOf = (y) => Math.atan(Math.sinh(Math.PI * (1 - 2 * y / n))) * 180 / Math.PI;
  // The view's corners in degrees, through the tangent plane's inverse (linear about o).
  const [ex] = to(o.latitude_deg, o.longitude_deg + 1);
  const [, ny] = to(o.latitude_deg + 1, o.longitude_deg);
  const corner = (sx, sy) => {
    const x = state.view.cx + (sx - w / 2) / state.view.scale;
    const y = state.view.cy - (sy - h / 2) / state.view.scale;
    return [o.latitude_deg + y / ny, o.longitude_deg + x / ex];
  };
  const [north, west] = corner(0, 0), [south, east] = corner(w, h);
  const layer = el('g', { id: 'tiles', 'data-z': z }, svg);
  const [x0, x1] = [Math.floor(tileX(west)), Math.floor(tileX(east))];
  const [y0, y1] = [Math.floor(tileY(Math.min(85.05, north))), Math.floor(tileY(Math.max(-85.05, south)))];
  if ((x1 - x0 + 1) * (y1 - y0 + 1) > 400) return;
  for (let ty = Math.max(0, y0); ty <= Math.min(n - 1, y1); ty += 1) {
    for (let tx = x0; tx <= x1; tx += 1) {
      const wrapped = ((tx % n) + n) % n;
      const [ax, ay] = toScreen(to(latOf(ty), lonOf(tx)));
      const [bx, by] = toScreen(to(latOf(ty + 1), lonOf(tx + 1)));
      const href = template.replace('{z}', z).replace('{x}', wrapped).replace('{y}', ty);
      el('image', { class: 'tile', href, x: ax, y: ay, width: bx - ax, height: by - ay, preserveAspectRatio: 'none', 'data-tile': `${z}/${wrapped}/${ty}` }, layer);
    }
  }
  // The map is the background: a veil keeps the plan readable on it.
  el('rect', { x: 0, y: 0, width: '100%', height: '100%', fill: '#fcfcfd', 'fill-opacity': 0.35 }, layer);
}

// Each waypoint's time beside it, where it overlaps no label placed before it: tried to
// the upper right, lower right, upper left and lower left of the point, else left out (the
// count is in `data-dropped` of `#labels`).
function placeLabels(path, overlay) {
  const layer = el('g', { id: 'labels' }, overlay);
  const placed = [];
  let dropped = 0;
  const overlaps = (a, b) => a.x < b.x + b.width && b.x < a.x + a.width && a.y < b.y + b.height && b.y < a.y + a.height;
  for (const p of path) {
    const [sx, sy] = toScreen([p.x, p.y]);
    const label = el('text', { class: 'waypoint-label', 'font-size': 10, fill: '#334' }, layer);
    label.textContent = `${fmt(p.t)} s`;
    const w = label.getBBox().width;
    const spot = [[sx + 5, sy - 5], [sx + 5, sy + 13], [sx - 5 - w, sy - 5], [sx - 5 - w, sy + 13]].find(([x, y]) => {
      label.setAttribute('x', x);
      label.setAttribute('y', y);
      const box = label.getBBox();
      return !placed.some((b) => overlaps(box, b));
    });
    if (spot) {
      placed.push(label.getBBox());
    } else {
      label.remove();
      dropped += 1;
    }
  }
  layer.setAttribute('data-dropped', dropped);
}

// An obstacle or track outside the view: a mark at the edge, toward it, with its id.
function edgeMarks(overlay) {
  const svg = $('map');
  const w = svg.clientWidth || 800, h = svg.clientHeight || 600;
  const pad = 10;
  for (const o of state.obstacles) {
    const pts = o.world && o.world.length ? o.world : o.track;
    if (!pts || !pts.length) continue;
    const screen = pts.map(toScreen);
    if (screen.some(([x, y]) => x >= 0 && x <= w && y >= 0 && y <= h)) continue;
    const [cx, cy] = screen[screen.length - 1];
    const mx = Math.max(pad, Math.min(w - pad, cx)), my = Math.max(pad, Math.min(h - pad, cy));
    const angle = Math.atan2(cy - my, cx - mx);
    const tip = (r, a) => `${mx + r * Math.cos(a)},${my + r * Math.sin(a)}`;
    const mark = el('polygon', { class: 'edge-mark', points: [tip(8, angle), tip(6, angle + 2.4), tip(6, angle - 2.4)].join(' '), fill: COLORS.threat, 'data-id': o.id }, overlay);
    el('title', {}, mark).textContent = `${o.id} (outside the view)`;
  }
}

// What moves with the slider: each obstacle at the time, its margin, the UAV and the
// clearance between them.
function drawDynamic(dyn, overlay) {
  dyn.replaceChildren();
  for (const n of overlay.querySelectorAll('.now')) n.remove();
  const t = state.t;
  $('time-label').textContent = `t = ${fmt(t, 2)} s`;
  const uav = uavAt(t);
  const rows = [];
  // The answer's own volumes that hold the vehicle now.
  for (const [i, v] of state.volumes.entries()) {
    if (t < v.window[0] || t > v.window[1]) continue;
    el('polygon', { class: 'own-volume current', 'data-volume': i, points: pointsAttr(v.outline), fill: COLORS.volume, 'fill-opacity': 0.12, stroke: COLORS.volume, 'stroke-width': 1.5, 'vector-effect': 'non-scaling-stroke' }, dyn);
  }
  for (const o of state.obstacles) {
    const when = $('margin-mode').value === 'closest' && o.relative ? closestTime(o) : t;
    // An intent's volume outside its window: only its outline, dashed.
    if (o.window && (when < o.window[0] || when > o.window[1])) {
      const group = el('g', { class: 'obstacle absent', 'data-id': o.id, 'data-t': when }, dyn);
      el('polygon', { class: 'outline', points: pointsAttr(o.world || []), fill: 'none', stroke: COLORS.obstacle, 'stroke-width': 1, 'stroke-dasharray': '3 3', 'vector-effect': 'non-scaling-stroke' }, group);
      rows.push([o, null, null]);
      continue;
    }
    const at = obstacleAt(o, when);
    const hard = !(when > state.hardUntil);
    const margin = state.safety + (hard ? state.confidence * at.sigma : 0);
    const threat = o.result && o.result.threat;
    const group = el('g', { class: 'obstacle', 'data-id': o.id, 'data-t': when }, dyn);
    if (at.centre) {
      group.setAttribute('data-x', at.centre[0]);
      group.setAttribute('data-y', at.centre[1]);
    }
    group.setAttribute('data-margin', margin);
    group.setAttribute('data-tier', hard ? 'hard' : 'soft');
    if (at.outline.length) {
      // A stroke of twice the margin around the polygon is its offset by the margin.
      el('polygon', { class: 'margin', points: pointsAttr(at.outline), fill: COLORS.margin, 'fill-opacity': 0.3, stroke: COLORS.margin, 'stroke-opacity': 0.3, 'stroke-width': 2 * margin, 'stroke-linejoin': 'round' }, group);
      el('polygon', { class: 'outline', points: pointsAttr(at.outline), fill: threat ? COLORS.threat : COLORS.obstacle, 'fill-opacity': 0.55, stroke: '#222', 'stroke-width': 1, 'vector-effect': 'non-scaling-stroke' }, group);
    }
    const clearance = uav ? pointPolygonDistance(uav, obstacleAt(o, t).outline) : null;
    rows.push([o, clearance, margin]);
  }
  if (uav) {
    const [sx, sy] = toScreen(uav);
    el('circle', { class: 'now', id: 'uav', cx: sx, cy: sy, r: 6, fill: COLORS.uav, stroke: '#fff', 'stroke-width': 2, 'data-x': uav[0], 'data-y': uav[1] }, overlay);
    const r = state.safety * state.view.scale;
    if (r > 1) el('circle', { class: 'now', cx: sx, cy: sy, r, fill: 'none', stroke: COLORS.uav, 'stroke-dasharray': '3 3' }, overlay);
  }
  obstacleTable(rows);
}

function scaleBar(svg) {
  const h = svg.clientHeight || 600;
  const target = 120 / state.view.scale;
  const p = 10 ** Math.floor(Math.log10(target));
  const len = [1, 2, 5, 10].map((k) => k * p).filter((v) => v <= target).pop() || p;
  const px = len * state.view.scale;
  const g = el('g', { id: 'scale-bar', 'data-metres': len }, svg);
  el('rect', { x: 16, y: h - 30, width: px, height: 6, fill: '#333' }, g);
  const t = el('text', { x: 16, y: h - 36, 'font-size': 12, fill: '#333' }, g);
  t.textContent = len >= 1000 ? `${len / 1000} km` : `${len} m`;
}

// ---------------------------------------------------------------- panels

function summary() {
  const local = state.local;
  const box = $('summary');
  box.replaceChildren(html('h2', {}, 'Answer'));
  const dl = html('dl');
  const add = (k, v, cls) => {
    dl.appendChild(html('dt', {}, k));
    const dd = html('dd', cls ? { class: cls } : {}, v);
    dl.appendChild(dd);
    return dd;
  };
  add('status', local.status, `status-${local.status}`).id = 'status';
  if (local.reason) add('reason', local.reason);
  add('length', `${fmt(local.length)} m (global ${fmt(local.global_length)} m)`);
  add('flight time', `${fmt(local.flight_time)} s`);
  add('min clearance', `${fmt(local.min_clearance, 2)} m`);
  const rule = local.safety;
  if (rule) {
    const hard = rule.hard_horizon_s === null ? '–' : `${fmt(rule.hard_horizon_s)} s`;
    add('hard horizon', `${hard} of ${fmt(rule.prediction_horizon_s)} s: safety ${fmt(rule.safety_distance_m, 2)} m + ${fmt(rule.confidence, 2)}·σ`).id = 'hard-horizon-summary';
    const risk = rule.risk === null ? '–' : `${sci(rule.risk)} (beyond the hard horizon ${sci(rule.risk_beyond_hard_horizon)}, budget ${sci(rule.max_risk)}; flown blind ${sci(rule.risk_flown_blind)})`;
    add('risk', risk).id = 'risk';
  }
  add('planned in', `${fmt(local.elapsed_ms, 1)} ms (seed ${local.seed})`);
  if (local.continuity) add('continuity', `${local.continuity.kind}: ${local.continuity.reason || ''}`);
  box.appendChild(dl);
  const warnings = [...(state.geo ? state.response.warnings : []), ...local.warnings];
  if (warnings.length) {
    const ul = html('ul', { class: 'warnings' });
    for (const w of warnings) ul.appendChild(html('li', {}, w));
    box.appendChild(ul);
  }
  box.hidden = false;
}

function obstacleTable(rows) {
  const body = $('obstacles').tBodies[0];
  body.replaceChildren();
  for (const [o, clearance, margin] of rows) {
    const r = o.result;
    const tr = html('tr', { 'data-id': o.id });
    if (clearance !== null && clearance < margin) tr.className = 'too-close';
    tr.appendChild(html('td', {}, o.id));
    tr.appendChild(html('td', {}, r ? r.motion : '–'));
    tr.appendChild(html('td', {}, r ? (r.threat ? 'yes' : 'no') : '–'));
    tr.appendChild(html('td', { class: 'clearance' }, clearance === null ? '–' : `${fmt(clearance)} m (needs ${fmt(margin)})`));
    const risk = r && r.risk !== undefined ? `${sci(r.risk)}${r.risk_peak_t !== undefined ? ` at ${fmt(r.risk_peak_t)} s` : ''}` : '–';
    tr.appendChild(html('td', { class: 'risk' }, risk));
    body.appendChild(tr);
    if (r && r.reason) {
      const why = html('tr');
      why.appendChild(html('td', { class: 'reason', colspan: 5 }, r.reason));
      body.appendChild(why);
    }
  }
  $('obstacles-panel').hidden = rows.length === 0;
}

// Per window, the GA's best and mean cost per generation with `converged_at` marked.
function windows() {
  const box = $('windows');
  box.replaceChildren();
  for (const [i, w] of state.local.windows.entries()) {
    const div = html('div', { class: 'window', 'data-window': i });
    div.appendChild(html('div', {}, `window ${i + 1}: ${w.obstacle_ids.join(', ')} · ${w.generations} generations, converged at ${w.converged_at}, stopped: ${w.stop_reason}`));
    const svg = el('svg', { viewBox: '0 0 300 120', preserveAspectRatio: 'none' }, div);
    const c = w.convergence;
    if (c.length) {
      const vals = c.flatMap((p) => [p.best, p.mean]).filter(Number.isFinite);
      const lo = Math.min(...vals), hi = Math.max(...vals);
      const gx = (g) => 20 + 270 * g / Math.max(1, c[c.length - 1].generation);
      const gy = (v) => 110 - 100 * (v - lo) / Math.max(hi - lo, 1e-9);
      el('polyline', { class: 'mean', points: c.map((p) => `${gx(p.generation)},${gy(p.mean)}`).join(' '), stroke: '#aab', fill: 'none' }, svg);
      el('polyline', { class: 'best', points: c.map((p) => `${gx(p.generation)},${gy(p.best)}`).join(' '), stroke: COLORS.local, fill: 'none', 'stroke-width': 2 }, svg);
      el('line', { class: 'converged', x1: gx(w.converged_at), x2: gx(w.converged_at), y1: 5, y2: 115, stroke: COLORS.threat, 'stroke-dasharray': '3 2' }, svg);
      const lbl = el('text', { x: 24, y: 14, 'font-size': 10, fill: '#334' }, svg);
      lbl.textContent = `best ${fmt(c[c.length - 1].best, 2)} (blue), mean (grey)`;
    }
    box.appendChild(div);
  }
  $('windows-panel').hidden = state.local.windows.length === 0;
}

// ---------------------------------------------------------------- simulation replay

// A replay from `veer simulate`: the mission, the vehicle's flown trail, every obstacle's
// true trail, and each replan where the vehicle asked.
function showReplay(doc) {
  state.replay = doc;
  state.local = null;
  state.safety = doc.safety_distance;
  state.tMin = doc.flown.length ? doc.flown[0][0] : 0;
  state.tMax = doc.flown.length ? doc.flown[doc.flown.length - 1][0] : 0;
  setTimeRange();
  $('summary').replaceChildren(html('h2', {}, `Simulation: ${doc.name || ''}`),
    html('p', {}, `${doc.replans.length} replans · ${doc.summary ? `arrived: ${doc.summary.arrived}, min true clearance ${fmt(doc.summary.min_true_clearance_m, 2)} m` : ''}`));
  $('summary').hidden = false;
  $('windows-panel').hidden = true;
  fit();
  draw();
}

// Where a trail of `[t, x, y, (turn)]` is at `t`.
function trailAt(trail, t) {
  return interpolate(trail.map((p) => ({ t: p[0], v: p.slice(1) })), t, (p) => p.v);
}

function drawReplay(svg) {
  const r = state.replay;
  const g = world(svg);
  el('polyline', { id: 'global-path', points: pointsAttr(r.global_path), stroke: COLORS.global, 'stroke-width': 2, 'stroke-dasharray': '6 4', ...thin }, g);
  el('polyline', { id: 'flown', points: pointsAttr(r.flown.map((f) => [f[1], f[2]])), stroke: COLORS.local, 'stroke-width': 2.5, ...thin }, g);
  for (const o of r.obstacles) {
    if (o.trail.length > 1) el('polyline', { class: 'true-trail', points: pointsAttr(o.trail.map((p) => [p[1], p[2]])), stroke: COLORS.trail, 'stroke-width': 1.5, 'stroke-dasharray': '4 3', ...thin }, g);
  }
  const dyn = el('g', { id: 'dynamic' }, g);
  const overlay = el('g', { id: 'overlay' }, svg);
  for (const p of r.replans) {
    const [sx, sy] = toScreen(p.position);
    el('circle', { class: 'replan', cx: sx, cy: sy, r: 2.5, fill: p.status === 'infeasible' ? COLORS.threat : (p.status === 'replanned' ? COLORS.local : COLORS.global) }, overlay);
  }
  const t = state.t;
  $('time-label').textContent = `t = ${fmt(t, 2)} s`;
  const uav = trailAt(r.flown, t);
  const rows = [];
  for (const o of r.obstacles) {
    // The true outline: the footprint turned by the heading change, about the true position.
    const [x, y, turn] = trailAt(o.trail, t);
    const c = [x, y];
    const cs = Math.cos(turn || 0), sn = Math.sin(turn || 0);
    const outline = o.footprint.map(([u, v]) => [x + cs * u - sn * v, y + sn * u + cs * v]);
    const grp = el('g', { class: 'obstacle', 'data-id': o.id, 'data-x': c[0], 'data-y': c[1] }, dyn);
    el('polygon', { points: pointsAttr(outline), fill: COLORS.obstacle, 'fill-opacity': 0.55, stroke: '#222', 'vector-effect': 'non-scaling-stroke' }, grp);
    rows.push([{ id: o.id, result: null }, uav ? pointPolygonDistance(uav, outline) : null, state.safety]);
  }
  if (uav) {
    const [sx, sy] = toScreen(uav);
    el('circle', { id: 'uav', cx: sx, cy: sy, r: 6, fill: COLORS.uav, stroke: '#fff', 'stroke-width': 2, 'data-x': uav[0], 'data-y': uav[1] }, overlay);
  }
  obstacleTable(rows);
  scaleBar(svg);
}

// ---------------------------------------------------------------- interaction

function setTime(t) {
  state.t = t;
  if (state.replay) {
    draw();
    return;
  }
  const dyn = $('dynamic');
  const overlay = $('overlay');
  if (dyn && overlay) drawDynamic(dyn, overlay);
}

function play() {
  if (state.playing) {
    clearInterval(state.playing);
    state.playing = null;
    $('play').textContent = '▶';
    return;
  }
  $('play').textContent = '⏸';
  const step = (state.tMax - state.tMin) / 200;
  if (state.t >= state.tMax) state.t = state.tMin;
  state.playing = setInterval(() => {
    const t = Math.min(state.tMax, state.t + step);
    $('time').value = String(t);
    setTime(t);
    if (t >= state.tMax) play();
  }, 50);
}

function exportSvg() {
  const svg = $('map').cloneNode(true);
  svg.setAttribute('width', $('map').clientWidth);
  svg.setAttribute('height', $('map').clientHeight);
  return new XMLSerializer().serializeToString(svg);
}

function download(blob, name) {
  const a = html('a', { href: URL.createObjectURL(blob), download: name });
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

// The picture as PNG, at twice the screen's resolution.
function pngBlob() {
  const text = exportSvg();
  const url = URL.createObjectURL(new Blob([text], { type: 'image/svg+xml' }));
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.onload = () => {
      const c = document.createElement('canvas');
      c.width = $('map').clientWidth * 2;
      c.height = $('map').clientHeight * 2;
      const ctx = c.getContext('2d');
      ctx.scale(2, 2);
      ctx.drawImage(img, 0, 0);
      URL.revokeObjectURL(url);
      c.toBlob((b) => (b ? resolve(b) : reject(new Error('no PNG'))), 'image/png');
    };
    img.onerror = () => reject(new Error('the SVG does not render'));
    img.src = url;
  });
}

async function exportPng() {
  download(await pngBlob(), 'veer-plan.png');
}

function wire() {
  const svg = $('map');
  let drag = null;
  svg.addEventListener('pointerdown', (e) => {
    drag = [e.clientX, e.clientY, state.view.cx, state.view.cy];
    svg.classList.add('dragging');
    svg.setPointerCapture(e.pointerId);
  });
  svg.addEventListener('pointermove', (e) => {
    if (!drag) return;
    state.view.cx = drag[2] - (e.clientX - drag[0]) / state.view.scale;
    state.view.cy = drag[3] + (e.clientY - drag[1]) / state.view.scale;
    draw();
  });
  svg.addEventListener('pointerup', () => { drag = null; svg.classList.remove('dragging'); });
  svg.addEventListener('wheel', (e) => {
    e.preventDefault();
    const rect = svg.getBoundingClientRect();
    const w = svg.clientWidth, h = svg.clientHeight;
    const mx = e.clientX - rect.left, my = e.clientY - rect.top;
    // Zoom about the cursor: the world point under it stays there.
    const wx = state.view.cx + (mx - w / 2) / state.view.scale;
    const wy = state.view.cy - (my - h / 2) / state.view.scale;
    state.view.scale *= Math.exp(-e.deltaY * 0.0015);
    state.view.cx = wx - (mx - w / 2) / state.view.scale;
    state.view.cy = wy + (my - h / 2) / state.view.scale;
    draw();
  }, { passive: false });
  window.addEventListener('resize', draw);
  $('time').addEventListener('input', (e) => setTime(Number(e.target.value)));
  $('margin-mode').addEventListener('change', () => setTime(state.t));
  $('play').addEventListener('click', play);
  $('fit').addEventListener('click', () => { fit(); draw(); });
  $('plan').addEventListener('click', plan);
  $('scenario').addEventListener('change', (e) => loadScenario(e.target.value));
  $('export-svg').addEventListener('click', () => download(new Blob([exportSvg()], { type: 'image/svg+xml' }), 'veer-plan.svg'));
  $('export-png').addEventListener('click', exportPng);
  $('file').addEventListener('change', async (e) => {
    const f = e.target.files[0];
    if (f) loadText(await f.text(), f.name);
  });
  const drop = $('drop');
  drop.addEventListener('dragover', (e) => { e.preventDefault(); drop.classList.add('over'); });
  drop.addEventListener('dragleave', () => drop.classList.remove('over'));
  drop.addEventListener('drop', async (e) => {
    e.preventDefault();
    drop.classList.remove('over');
    const f = e.dataTransfer.files[0];
    if (f) loadText(await f.text(), f.name);
  });
}

// For tests and scripts: the viewer's state and its two entry points.
window.veer = { state, loadText, plan, setTime, exportSvg, pngBlob, toScreen };

wire();
loadScenarioList();
