// The heatmpc dashboard: what the controller does now, what happened over a window, what
// it plans for the next 24 h, and where the room references are changed. Everything on
// the page comes from the REST API (API.md); it refreshes itself by polling.
import { listHouses, houseApi, ApiError, getToken, setToken } from './api.js';
import {
  normaliseSeriesListing, classifySeries, alignSeries, countOpen, lastPoint, seriesLabel, seriesUnit,
} from './series.js';
import * as fmt from './format.js';
import { Chart, PALETTE, registry, MISSING_LIBRARY } from './charts.js';
import { ReferenceEditor, askToken, updateTokenButton } from './refs.js';

const $ = (id) => document.getElementById(id);
const HOUR = 3600 * 1000;
const POLL_NOW_MS = 5000;     // setpoints, estimates, references
const POLL_CHARTS_MS = 15000; // history, KPIs and plan (a relative window only)

const app = {
  houses: [],
  houseId: null,
  api: null,
  rooms: [],          // [{id, name}]
  roomNames: {},
  series: null,       // classifySeries() of the listed names
  seriesNames: [],
  setpoints: null,
  houseTime: null,    // Date of the house's newest data (its clock, not the wall clock)
  window: { kind: '24h', from: null, to: null },
  selected: new Set(),
  history: null,      // last GET .../history answer for the window
  errors: {},         // which refresh failed, for the banner
};

// For the console and the browser tests: the live uPlot charts and refresh times.
window.heatmpcDashboard = { app, charts: registry, refreshed: {} };

// --- banner and live marker -------------------------------------------------------------

function setError(where, error) {
  if (error) app.errors[where] = error; else delete app.errors[where];
  const list = Object.values(app.errors);
  const banner = $('banner');
  banner.hidden = list.length === 0;
  banner.textContent = list.length ? list.map((e) => e.message).filter((m, i, a) => a.indexOf(m) === i).join(' · ') : '';
  $('live').classList.toggle('bad', list.length > 0);
}

function pulse() {
  const live = $('live');
  live.classList.remove('pulse');
  void live.offsetWidth; // restart the animation
  live.classList.add('pulse');
}

// Reads that need a token (when the server is set up so) ask for it once.
let askingForReadToken = null;
async function read(where, fn) {
  try {
    const result = await fn();
    setError(where, null);
    return result;
  } catch (e) {
    if (e instanceof ApiError && e.status === 401 && !askingForReadToken) {
      askingForReadToken = askToken('This server needs a token for reading too.').finally(() => {
        askingForReadToken = null; updateTokenButton();
      });
    }
    if (e instanceof ApiError && e.status === 404 && where !== 'house') {
      setError(where, null); // an endpoint with nothing yet (no plan, no history): shown in place
      return null;
    }
    setError(where, e instanceof ApiError ? e : new ApiError(0, 'error', String(e), null));
    return undefined;
  }
}

// --- houses ---------------------------------------------------------------------------

async function loadHouses() {
  const houses = await read('house', listHouses);
  if (!houses) return false;
  app.houses = Array.isArray(houses) ? houses : houses.houses || [];
  if (!app.houses.length) {
    setError('house', new ApiError(0, 'no_house', 'The server has no house yet.', null));
    return false;
  }
  const fromHash = new URLSearchParams(location.hash.slice(1)).get('house');
  const chosen = app.houses.find((h) => h.id === fromHash) || app.houses[0];
  const select = $('house-select');
  select.textContent = '';
  for (const h of app.houses) select.append(new Option(h.name ? `${h.name} (${h.id})` : h.id, h.id));
  select.value = chosen.id;
  $('house-picker').hidden = app.houses.length < 2;
  await selectHouse(chosen.id);
  return true;
}

async function selectHouse(id) {
  app.houseId = id;
  app.api = houseApi(id);
  app.history = null;
  app.setpoints = null;
  app.houseTime = null;
  if (app.houses.length > 1) history.replaceState(null, '', `#house=${encodeURIComponent(id)}`);
  const listed = app.houses.find((h) => h.id === id) || { id, rooms: [] };
  const detail = await read('house', () => app.api.house());
  const file = detail ? detail.house || detail : {};
  const fileRooms = Array.isArray(file.rooms) ? file.rooms : [];
  const ids = fileRooms.length ? fileRooms.map((r) => r.id) : listed.rooms || [];
  app.rooms = ids.map((rid) => {
    const r = fileRooms.find((x) => x.id === rid);
    return { id: rid, name: (r && r.name) || rid };
  });
  app.roomNames = Object.fromEntries(app.rooms.map((r) => [r.id, r.name]));
  $('house-name').textContent = file.name || listed.name || id;
  const saved = sessionStorage.getItem(`heatmpc.rooms.${id}`);
  app.selected = new Set(saved ? JSON.parse(saved).filter((r) => ids.includes(r)) : ids);
  buildRoomTable();
  buildRoomPicker();
  editor.build();
  await refreshSeriesNames();
  await refreshNow();
  await Promise.all([refreshWindow(), refreshPlan()]);
}

async function refreshSeriesNames() {
  const listing = await read('series', () => app.api.seriesNames());
  if (listing === undefined) return;
  app.seriesNames = normaliseSeriesListing(listing);
  app.series = classifySeries(app.seriesNames, app.rooms.map((r) => r.id));
  const select = $('other-select');
  const current = select.value;
  const shown = new Set(app.series.other);
  const options = [...app.series.other, ...app.seriesNames.filter((n) => !shown.has(n))];
  if (select.options.length !== options.length) {
    select.textContent = '';
    if (!options.length) select.append(new Option('(the server lists no series)', ''));
    for (const name of options) select.append(new Option(seriesLabel(name, app.roomNames), name));
    select.value = options.includes(current) ? current : options[0] || '';
  }
}

// --- now ------------------------------------------------------------------------------

function buildRoomTable() {
  const body = $('rooms').querySelector('tbody');
  body.textContent = '';
  for (const room of app.rooms) {
    const tr = document.createElement('tr');
    tr.dataset.room = room.id;
    tr.innerHTML = `<th scope="row"><span class="room-name"></span> <span class="muted small room-id"></span></th>
      <td class="measured">–</td><td class="estimated">–</td><td class="reference">–</td>
      <td class="floor">–</td><td class="valve">–</td>`;
    tr.querySelector('.room-name').textContent = room.name;
    tr.querySelector('.room-id').textContent = room.name === room.id ? '' : room.id;
    body.append(tr);
  }
}

const SOURCE_TEXT = {
  comfort_mpc: 'comfort MPC', flex_off: 'plan: heat pump off', fallback: 'fallback rule', initial: 'nothing computed yet',
};

function renderSetpoints(sp) {
  const el = $('heatpump');
  if (!sp) {
    el.dataset.time = '';
    $('hp-onoff').textContent = '–';
    return;
  }
  el.dataset.time = sp.time || '';
  el.dataset.computedAt = sp.computed_at || '';
  const onoff = $('hp-onoff');
  onoff.textContent = sp.heat_pump_on ? 'On' : 'Off';
  onoff.dataset.value = String(!!sp.heat_pump_on);
  el.classList.toggle('on', !!sp.heat_pump_on);
  const supply = $('hp-supply');
  supply.textContent = fmt.celsius(sp.supply_temperature_c);
  supply.dataset.value = String(sp.supply_temperature_c);
  const source = $('sp-source');
  source.textContent = SOURCE_TEXT[sp.source] || sp.source || '–';
  source.dataset.value = sp.source || '';
  source.className = `badge source-${sp.source}`;
  $('sp-stale').hidden = !sp.stale;
  $('sp-stale').dataset.value = String(!!sp.stale);
  $('sp-reason-row').hidden = !sp.reason;
  $('sp-reason').textContent = sp.reason || '';
  const valves = sp.valves_open || {};
  const open = Object.values(valves).filter(Boolean).length;
  $('sp-valves').textContent = `${open} of ${Object.keys(valves).length}`;
  $('sp-valves').dataset.value = String(open);
  $('sp-valid').textContent = sp.valid_until ? `${fmt.when(sp.time)} – ${fmt.clock(sp.valid_until)}` : fmt.when(sp.time);
  $('sp-computed').textContent = `${fmt.when(sp.computed_at)}${Number.isFinite(sp.solve_time_ms) ? `, solved in ${fmt.ms(sp.solve_time_ms)}` : ''}`;
  for (const tr of $('rooms').querySelectorAll('tbody tr')) {
    const cell = tr.querySelector('.valve');
    const v = valves[tr.dataset.room];
    cell.dataset.value = v === undefined ? '' : String(!!v);
    cell.innerHTML = v === undefined ? '–' : `<span class="valve ${v ? 'open' : 'closed'}">${v ? 'open' : 'closed'}</span>`;
  }
}

function renderRooms(state, references, measured) {
  const refs = (references && references.rooms) || {};
  const est = (state && state.rooms) || {};
  for (const tr of $('rooms').querySelectorAll('tbody tr')) {
    const id = tr.dataset.room;
    const m = measured[id];
    const e = est[id] || {};
    const ref = refs[id];
    const cellM = tr.querySelector('.measured');
    cellM.textContent = m ? fmt.num(m.value, 1) : '–';
    cellM.title = m ? `measured ${fmt.when(m.time)}` : 'no measurement in the last hours';
    const cellE = tr.querySelector('.estimated');
    cellE.textContent = fmt.num(e.temperature_c, 1);
    cellE.title = Number.isFinite(e.temperature_std_k) ? `± ${fmt.kelvin(e.temperature_std_k)} (1 σ)` : '';
    tr.querySelector('.reference').textContent = fmt.num(ref, 1);
    tr.querySelector('.reference').dataset.value = Number.isFinite(ref) ? String(ref) : '';
    tr.querySelector('.floor').textContent = fmt.num(e.floor_temperature_c, 1);
    const now = m ? m.value : e.temperature_c;
    const dev = Number.isFinite(now) && Number.isFinite(ref) ? now - ref : null;
    tr.classList.toggle('cold', dev !== null && dev < -0.5);
    tr.classList.toggle('warm', dev !== null && dev > 0.5);
    tr.title = dev === null ? '' : `${dev >= 0 ? '+' : ''}${fmt.num(dev, 1)} K from the reference`;
  }
}

function latestTime(...times) {
  const ms = times.map((t) => Date.parse(t)).filter(Number.isFinite);
  return ms.length ? new Date(Math.max(...ms)) : null;
}

async function refreshNow() {
  if (!app.api) return;
  const api = app.api;
  const measuredNames = app.series ? Object.values(app.series.roomMeasured) : [];
  const [sp, state, references] = await Promise.all([
    read('setpoints', () => api.setpoints()),
    read('state', () => api.state()),
    read('references', () => api.references()),
  ]);
  if (api !== app.api) return; // the house changed meanwhile
  if (sp !== undefined) app.setpoints = sp;
  const clockGuess = latestTime(sp && sp.time, state && state.time) || app.houseTime || new Date();
  let measured = {};
  if (measuredNames.length) {
    const h = await read('measured', () => api.history(measuredNames, new Date(clockGuess - 3 * HOUR), new Date(+clockGuess + HOUR)));
    for (const [rid, name] of Object.entries(app.series.roomMeasured)) {
      const p = h && h.series ? lastPoint(h.series[name]) : null;
      if (p) measured[rid] = p;
    }
  }
  const before = app.houseTime;
  app.houseTime = latestTime(sp && sp.time, state && state.time, ...Object.values(measured).map((p) => p.time)) || app.houseTime;
  $('house-clock').textContent = app.houseTime ? `House time ${fmt.when(app.houseTime)}` : '';
  renderSetpoints(app.setpoints);
  renderRooms(state, references, measured);
  if (references) editor.show(references);
  editor.renderNext(app.setpoints);
  window.heatmpcDashboard.refreshed.now = Date.now();
  pulse();
  if (!before && app.houseTime && app.window.kind !== 'custom') await refreshWindow();
}

// --- window: history charts and KPIs ----------------------------------------------------

function windowRange() {
  const w = app.window;
  if (w.kind === 'custom' && w.from && w.to) return [w.from, w.to];
  // A relative window ends at the house's clock: a simulated or replayed house lives in
  // its own time, and the newest data is what people want to see.
  const end = new Date(+(app.houseTime || new Date()) + 15 * 60 * 1000);
  const span = w.kind === '7d' ? 7 * 24 * HOUR : 24 * HOUR;
  return [new Date(end - span), end];
}

function buildRoomPicker() {
  const box = $('room-picker');
  box.textContent = '';
  const toggleAll = (on) => {
    app.selected = new Set(on ? app.rooms.map((r) => r.id) : []);
    for (const c of box.querySelectorAll('input')) c.checked = on;
    saveSelection();
    drawRoomChart();
  };
  app.rooms.forEach((room, i) => {
    const label = document.createElement('label');
    label.className = 'chip';
    label.style.setProperty('--c', PALETTE[i % PALETTE.length]);
    label.innerHTML = '<input type="checkbox"><span></span>';
    label.querySelector('span').textContent = room.name === room.id ? room.id : `${room.id}`;
    label.title = room.name;
    const box2 = label.querySelector('input');
    box2.checked = app.selected.has(room.id);
    box2.value = room.id;
    box2.addEventListener('change', () => {
      if (box2.checked) app.selected.add(room.id); else app.selected.delete(room.id);
      saveSelection();
      drawRoomChart();
    });
    box.append(label);
  });
  for (const [text, on] of [['all', true], ['none', false]]) {
    const b = document.createElement('button');
    b.type = 'button'; b.className = 'link small'; b.textContent = text;
    b.addEventListener('click', () => toggleAll(on));
    box.append(b);
  }
}

function saveSelection() {
  sessionStorage.setItem(`heatmpc.rooms.${app.houseId}`, JSON.stringify([...app.selected]));
}

// The series the window's charts need: measured room temperatures (estimates only for
// rooms without a sensor series), references, one valve series (the count, else per
// room), and the rest by kind.
function windowNames() {
  const s = app.series;
  if (!s) return [];
  const rooms = app.rooms.map((r) => r.id);
  const names = new Set([
    ...rooms.map((r) => s.roomMeasured[r] || s.roomEstimated[r]).filter(Boolean),
    ...Object.values(s.roomReference),
    ...(s.valveCount.length ? s.valveCount.slice(0, 1) : Object.values(s.roomValve)),
    ...s.supply, ...s.heat, ...s.budget, ...s.price, ...s.grid, ...s.power,
  ]);
  const other = $('other-select').value;
  if (other) names.add(other);
  return [...names];
}

async function refreshWindow() {
  if (!app.api) return;
  const api = app.api;
  const [from, to] = windowRange();
  $('window-label').textContent = `${fmt.when(from)} – ${fmt.when(to)}`;
  const names = windowNames();
  const [history, kpis] = await Promise.all([
    names.length ? read('history', () => api.history(names, from, to)) : Promise.resolve({ series: {} }),
    read('kpis', () => api.kpis(from, to)),
  ]);
  if (api !== app.api) return;
  if (history !== undefined) app.history = (history && history.series) || {};
  if (kpis !== undefined) renderKpis(kpis);
  drawWindowCharts();
  window.heatmpcDashboard.refreshed.window = Date.now();
}

const KPI_FIELDS = [
  ['comfort_rms_k', 'Comfort RMS', (v) => fmt.kelvin(v), 'Root mean square of room temperature minus reference'],
  ['discomfort_kh', 'Discomfort', (v) => fmt.kh(v), 'Time integral of the deviation outside the comfort band, summed over rooms'],
  ['energy_kwh', 'Energy', (v) => fmt.kwh(v), ''],
  ['grid_energy_kwh', 'From the grid', (v) => fmt.kwh(v), ''],
  ['cost_dkk', 'Cost', (v) => fmt.dkk(v), ''],
  ['fallback_steps', 'Fallback steps', (v) => (Number.isFinite(v) ? fmt.num(v, 0) : '–'), 'Control steps decided by the rule-based fallback'],
];

function kpiCard(label, value, title = '', key = '') {
  const div = document.createElement('div');
  div.className = 'kpi';
  if (key) div.dataset.key = key;
  div.title = title;
  div.innerHTML = '<span class="kpi-value"></span><span class="kpi-label"></span>';
  div.firstChild.textContent = value;
  div.lastChild.textContent = label;
  return div;
}

function renderKpis(kpis) {
  const box = $('kpis');
  box.textContent = '';
  if (!kpis) { box.append(kpiCard('KPIs', 'none yet')); return; }
  const known = new Set();
  for (const [key, label, f, title] of KPI_FIELDS) {
    known.add(key);
    if (key in kpis) box.append(kpiCard(label, f(kpis[key]), title, key));
  }
  for (const [key, v] of Object.entries(kpis)) {
    if (known.has(key) || typeof v !== 'number') continue;
    box.append(kpiCard(seriesLabel(key), fmt.num(v, 2), '', key));
  }
}

const charts = {};
function setUpCharts() {
  charts.rooms = new Chart('rooms', $('chart-rooms'), {
    height: 280, axes: { c: { unit: '°C', digits: 1 } }, readout: roomReadout,
  });
  charts.supply = new Chart('supply', $('chart-supply'), { axes: { c: { unit: '°C', digits: 0 }, n: { unit: '', digits: 0 } } });
  charts.heat = new Chart('heat', $('chart-heat'), { axes: { kw: { unit: 'kW', digits: 1 } } });
  charts.grid = new Chart('grid', $('chart-grid'), {
    axes: { price: { unit: 'DKK/kWh', label: 'DKK/kWh', digits: 2 }, kw: { unit: 'kW', digits: 1 } },
  });
  charts.other = new Chart('other', $('chart-other'), { axes: { v: { unit: '', digits: 1 } } });
  charts.planPower = new Chart('planPower', $('chart-plan-power'), {
    axes: { kw: { unit: 'kW', digits: 1 }, on: { hidden: true, range: [0, 1] } },
  });
  charts.planPrice = new Chart('planPrice', $('chart-plan-price'), {
    axes: { price: { unit: 'DKK/kWh', label: 'DKK/kWh', digits: 2 }, c: { unit: '°C', digits: 1 } },
  });
}

// One line for the hovered time of the room chart: "0.1 20.3 °C (wants 21.0)" per room.
function roomReadout(u, idx) {
  const parts = [];
  let last = null; // room id of the last measured entry, so its reference joins it
  for (let i = 1; i < u.series.length; ++i) {
    const label = u.series[i].label;
    const room = label.split(' ')[0];
    const v = u.data[i][idx];
    const known = v !== null && v !== undefined;
    if (label.endsWith(' reference')) {
      if (last === room && known) parts[parts.length - 1] += ` (wants ${fmt.num(v, 1)})`;
      else if (known) parts.push(`${room} wants ${fmt.celsius(v)}`);
    } else {
      parts.push(`${label} ${known ? fmt.celsius(v) : '–'}`);
      last = room;
    }
  }
  return `${fmt.when(u.data[0][idx])}: ${parts.join(' · ')}`;
}

const pts = (name) => (app.history && app.history[name]) || [];
const toKw = (points) => points.map((p) => [p[0], p[1] === null ? null : p[1] / 1000]);
function missing(list) {
  return list.length ? `The server lists no ${list.join(', ')} series.` : '';
}

function drawRoomChart() {
  const s = app.series;
  if (!s || !app.history) return;
  const series = []; const lists = [];
  app.rooms.forEach((room, i) => {
    if (!app.selected.has(room.id)) return;
    const color = PALETTE[i % PALETTE.length];
    const measured = s.roomMeasured[room.id] || s.roomEstimated[room.id];
    if (measured) {
      series.push({ label: `${room.id} ${s.roomMeasured[room.id] ? '' : 'estimate'}`.trim(), color, scale: 'c', unit: '°C' });
      lists.push(pts(measured));
    }
    const ref = s.roomReference[room.id];
    if (ref) {
      series.push({ label: `${room.id} reference`, color, scale: 'c', kind: 'step', dash: [5, 4], width: 1.2, unit: '°C' });
      lists.push(pts(ref));
    }
  });
  const absent = [];
  if (!Object.keys(s.roomMeasured).length && !Object.keys(s.roomEstimated).length) absent.push('room temperature');
  if (!Object.keys(s.roomReference).length) absent.push('reference');
  const note = app.selected.size ? missing(absent) : 'Pick rooms above.';
  charts.rooms.update(series, alignSeries(lists), note);
}

function drawWindowCharts() {
  const s = app.series;
  if (!s || !app.history) return;
  drawRoomChart();

  // Supply temperature(s) and open valves.
  {
    const series = []; const lists = [];
    s.supply.forEach((name, i) => {
      series.push({ label: seriesLabel(name).replace(' (°C)', ''), color: ['#d62728', '#ff7f0e', '#8c564b'][i % 3], scale: 'c', unit: '°C' });
      lists.push(pts(name));
    });
    const valveRooms = Object.values(s.roomValve);
    if (s.valveCount.length) {
      series.push({ label: 'open valves', color: '#1f77b4', scale: 'n', kind: 'step', digits: 0, unit: '' });
      lists.push(pts(s.valveCount[0]));
    } else if (valveRooms.length) {
      series.push({ label: 'open valves', color: '#1f77b4', scale: 'n', kind: 'step', digits: 0, unit: `of ${valveRooms.length}` });
      const [xs, counts] = countOpen(valveRooms.map(pts));
      lists.push(xs.map((x, i) => [new Date(x * 1000).toISOString(), counts[i]]));
    }
    const absent = [];
    if (!s.supply.length) absent.push('supply temperature');
    if (!s.valveCount.length && !valveRooms.length) absent.push('valve');
    charts.supply.update(series, alignSeries(lists), missing(absent));
  }

  // Delivered heat against the planned budget.
  {
    const series = []; const lists = [];
    s.heat.forEach((name, i) => {
      series.push({ label: seriesLabel(name).replace(/ \((W|kWh)\)$/, ''), color: ['#d62728', '#e377c2'][i % 2], scale: 'kw', unit: 'kW' });
      lists.push(name.endsWith('_w') ? toKw(pts(name)) : pts(name));
    });
    s.budget.forEach((name, i) => {
      series.push({ label: seriesLabel(name).replace(/ \((W|kWh)\)$/, ''), color: ['#7f7f7f', '#393b79'][i % 2], scale: 'kw', kind: 'step', dash: [6, 3], unit: 'kW' });
      lists.push(name.endsWith('_w') ? toKw(pts(name)) : pts(name));
    });
    const absent = [];
    if (!s.heat.length) absent.push('delivered heat');
    if (!s.budget.length) absent.push('planned budget');
    charts.heat.update(series, alignSeries(lists), missing(absent));
  }

  // Price, grid power, and the heat pump's electric power and PV beside them.
  {
    const series = []; const lists = [];
    s.price.forEach((name) => {
      series.push({ label: seriesLabel(name).replace(' (DKK/kWh)', ''), color: '#9467bd', scale: 'price', kind: 'step', digits: 2, unit: 'DKK/kWh' });
      lists.push(pts(name));
    });
    const powerColors = { grid: '#2ca02c', heat_pump_electric_power_w: '#e8590c', electric_power_w: '#e8590c', pv_power_w: '#bcbd22' };
    [...s.grid, ...s.power].forEach((name) => {
      const base = name.split('.')[0];
      const color = powerColors[base] || (/grid/.test(base) ? powerColors.grid : '#17becf');
      series.push({ label: seriesLabel(name).replace(' (W)', ''), color, scale: 'kw', unit: 'kW', digits: 2 });
      lists.push(name.endsWith('_w') ? toKw(pts(name)) : pts(name));
    });
    const absent = [];
    if (!s.price.length) absent.push('price');
    if (!s.grid.length) absent.push('grid power');
    charts.grid.update(series, alignSeries(lists), missing(absent));
  }

  // Any other series the server lists.
  {
    const name = $('other-select').value;
    if (!name) charts.other.update([], [[]], 'The server lists no further series.');
    else {
      const unit = seriesUnit(name);
      charts.other.axes.v.unit = unit;
      charts.other.update([{ label: seriesLabel(name, app.roomNames), color: '#17becf', scale: 'v', unit }], alignSeries([pts(name)]));
    }
  }
}

// --- the plan -------------------------------------------------------------------------

async function refreshPlan() {
  if (!app.api) return;
  const api = app.api;
  const budget = await read('budget', () => api.budget());
  if (api !== app.api || budget === undefined) return;
  renderPlan(budget);
  window.heatmpcDashboard.refreshed.plan = Date.now();
}

function renderPlan(budget) {
  const points = (budget && budget.points) || [];
  const totals = $('plan-totals');
  totals.textContent = '';
  if (!points.length) {
    $('plan-label').textContent = 'The flex MPC has not made a plan yet.';
    charts.planPower.update([], [[]], 'No plan yet.');
    charts.planPrice.update([], [[]], 'No plan yet.');
    return;
  }
  const dtS = Number.isFinite(budget.time_step_s) ? budget.time_step_s : 3600;
  const first = points[0].time; const last = points[points.length - 1].time;
  $('plan-label').textContent = `Computed ${fmt.when(budget.computed_at)} for ${fmt.when(first)} – ` +
    `${fmt.when(new Date(Date.parse(last) + dtS * 1000))}, ${points.length} steps of ${fmt.num(dtS / 60, 0)} min.`;
  const sum = (f) => points.reduce((a, p) => a + (Number.isFinite(f(p)) ? f(p) : 0), 0);
  const heatKwh = sum((p) => p.heat_power_w) * dtS / 3.6e6;
  const elecKwh = sum((p) => p.electric_power_w) * dtS / 3.6e6;
  const gridKwh = sum((p) => Math.max(0, p.grid_power_w)) * dtS / 3.6e6;
  const cost = Number.isFinite(budget.expected_cost_dkk) ? budget.expected_cost_dkk
    : sum((p) => Math.max(0, p.grid_power_w) * p.price_dkk_per_kwh) * dtS / 3.6e6;
  const onHours = points.filter((p) => p.heat_pump_on).length * dtS / 3600;
  totals.append(
    kpiCard('Expected cost', fmt.dkk(cost), Number.isFinite(budget.expected_cost_dkk) ? 'From the plan'
      : 'Grid power bought × price over the plan', 'expected_cost'),
    kpiCard('Planned heat', fmt.kwh(heatKwh), '', 'heat'),
    kpiCard('Heat pump electricity', fmt.kwh(elecKwh), '', 'electric'),
    kpiCard('From the grid', fmt.kwh(gridKwh), '', 'grid'),
    kpiCard('Heat pump on', `${fmt.num(onHours, 0)} h`, '', 'on_hours'),
  );
  const t = (p) => p.time;
  const step = (f) => points.map((p) => [t(p), f(p)]);
  // Step series end with the last step's value, so the final interval is drawn too.
  const tail = (f) => [...step(f), [new Date(Date.parse(last) + dtS * 1000).toISOString(), f(points[points.length - 1])]];
  const kW = (v) => (Number.isFinite(v) ? v / 1000 : null);
  charts.planPower.update([
    { label: 'heat pump on', color: '#ff7f0e', scale: 'on', kind: 'band', fill: 'rgba(255,127,14,0.12)',
      value: (_u, v) => (v === null || v === undefined ? '–' : v ? 'on' : 'off') },
    { label: 'planned heat', color: '#d62728', scale: 'kw', kind: 'step', unit: 'kW', digits: 2, width: 2 },
    { label: 'PV', color: '#bcbd22', scale: 'kw', kind: 'step', unit: 'kW', digits: 2 },
    { label: 'grid', color: '#2ca02c', scale: 'kw', kind: 'step', unit: 'kW', digits: 2, dash: [4, 3] },
  ], alignSeries([tail((p) => (p.heat_pump_on ? 1 : 0)), tail((p) => kW(p.heat_power_w)),
    tail((p) => kW(p.pv_power_w)), tail((p) => kW(p.grid_power_w))]));
  charts.planPrice.update([
    { label: 'price', color: '#9467bd', scale: 'price', kind: 'step', unit: 'DKK/kWh', digits: 2, width: 2 },
    { label: 'mean room temperature', color: '#1f77b4', scale: 'c', unit: '°C', digits: 2 },
  ], alignSeries([tail((p) => p.price_dkk_per_kwh), step((p) => p.mean_room_temperature_c)]));
}

// --- wiring ---------------------------------------------------------------------------

const editor = new ReferenceEditor({
  getApi: () => app.api,
  getRooms: () => app.rooms,
  getSetpoints: () => app.setpoints,
  onSaved: () => { refreshNow(); },
});

function setUpControls() {
  $('tz').textContent = `${fmt.timeZone} (${new Intl.DateTimeFormat().resolvedOptions().locale})`;
  updateTokenButton();
  $('token-button').addEventListener('click', async () => {
    if (getToken()) setToken(''); else await askToken();
    updateTokenButton();
  });
  $('house-select').addEventListener('change', (e) => selectHouse(e.target.value));
  $('other-select').addEventListener('change', () => refreshWindow());
  const form = $('window-form');
  form.addEventListener('change', (e) => {
    if (e.target.name !== 'window') return;
    app.window.kind = e.target.value;
    $('custom-range').hidden = e.target.value !== 'custom';
    if (e.target.value === 'custom') {
      const [from, to] = windowRange();
      if (!$('from-input').value) $('from-input').value = fmt.toLocalInput(from);
      if (!$('to-input').value) $('to-input').value = fmt.toLocalInput(to);
    }
    if (e.target.value !== 'custom') refreshWindow();
  });
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    const from = fmt.fromLocalInput($('from-input').value);
    const to = fmt.fromLocalInput($('to-input').value);
    if (!from || !to || from >= to) {
      $('window-label').textContent = 'Choose a start before the end.';
      return;
    }
    Object.assign(app.window, { kind: 'custom', from, to });
    refreshWindow();
  });
}

// Polling: a slow chain of timeouts (never two refreshes of a kind at once), paused while
// the tab is hidden.
function poll(fn, every) {
  const run = async () => {
    if (!document.hidden && app.api) {
      try { await fn(); } catch (e) { setError('poll', new ApiError(0, 'error', String(e), null)); }
    }
    setTimeout(run, every);
  };
  setTimeout(run, every);
}

async function main() {
  if (typeof uPlot === 'undefined') setError('uplot', new ApiError(0, 'no_uplot', MISSING_LIBRARY, null));
  setUpControls();
  setUpCharts();
  let ok = await loadHouses();
  while (!ok) { // the server is starting or unreachable: keep trying, the banner says why
    await new Promise((r) => setTimeout(r, POLL_NOW_MS));
    ok = await loadHouses();
  }
  poll(refreshNow, POLL_NOW_MS);
  poll(async () => {
    await refreshSeriesNames();
    if (app.window.kind !== 'custom') await refreshWindow();
    await refreshPlan();
  }, POLL_CHARTS_MS);
  window.heatmpcDashboard.ready = true;
}

main();
