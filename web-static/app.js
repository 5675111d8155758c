// The heatmpc dashboard: in one sentence how the rooms are and what the plan saves, what
// the controller does now, what happened over a window, what it plans for the next 24 h,
// and where the room references are changed. Everything on the page comes from the REST
// API (docs/api.md); it refreshes itself by polling. Times shown are the house's (its data's
// clock), in the reader's time zone.
import { listHouses, houseApi, ApiError, getToken, setToken } from './api.js';
import { readCatalogue, lastPoint } from './series.js';
import * as fmt from './format.js';
import { Chart, PALETTE, registry, MISSING_LIBRARY } from './charts.js';
import { ReferenceEditor, askToken, updateTokenButton } from './refs.js';
import { renderKpis } from './figures.js';
import { renderPlan } from './plan.js';
import { renderSummary as fillSummary } from './summary.js';
import { buildRoomTable, renderSetpoints, renderRooms, heatPumpLine } from './now.js';
import { ScheduleEditor } from './schedule.js';
import { MoneyView } from './money.js';
import { setUpTheme } from './theme.js';
import { ModelPanel } from './model.js';

const $ = (id) => document.getElementById(id);
const HOUR = 3600 * 1000;
const POLL_NOW_MS = 5000;     // setpoints, estimates, references
const POLL_CHARTS_MS = 15000; // history, KPIs and plan (a relative window only)

const app = {
  houses: [],
  houseId: null,
  api: null,
  comfort: {},        // the house file's "comfort"
  rooms: [],          // [{id, name}] in house order
  roomNames: {},
  catalogue: new Map(), // GET .../history/series: name -> catalogue entry
  setpoints: null,
  kpis: null,
  budget: null,
  houseTime: null,    // Date of the house's newest data (its clock, not the wall clock)
  window: { kind: '24h', from: null, to: null },
  selection: { auto: true, rooms: new Set() }, // rooms on the room chart
  history: null,      // last GET .../history answer for the window
  historyRange: null, // [from, to] that answer covers: the charts' time axis
  errors: {},         // which refresh failed, for the banner
};

// For the console and the browser tests: the live charts and refresh times.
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

// A server started with --read-token-file refuses reads without a token: the page asks
// for it once (one dialog for every refused read), and again only when the token given
// was not accepted. Cancelled, it waits for "Sign in".
let readTokenPrompt = null;
let readPromptCancelled = false;
function askReadToken(error) {
  if (readTokenPrompt || readPromptCancelled) return;
  if (getToken() && error.token !== getToken()) return; // sent before the token changed
  const refused = error.code === 'token_refused';
  if (refused) setToken('');
  readTokenPrompt = askToken('This server needs a token for reading too.',
    refused ? 'The server did not accept that token. Check it and try again.' : '')
    .then((token) => {
      readTokenPrompt = null;
      if (!token) readPromptCancelled = true;
      else if (app.api) refreshAll();
    });
}

async function read(where, fn) {
  try {
    const result = await fn();
    setError(where, null);
    setError('token', null);
    return result;
  } catch (e) {
    if (e instanceof ApiError && e.status === 401) {
      askReadToken(e);
      setError('token', new ApiError(401, e.code, e.code === 'token_refused'
        ? 'The server did not accept the token: use "Sign in" to give another.'
        : 'This server needs a token to show the house: use "Sign in".', null));
      return undefined;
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
  modelPanel.shown = null;
  Object.assign(app, { history: null, historyRange: null, setpoints: null, kpis: null, budget: null, houseTime: null });
  if (app.houses.length > 1) history.replaceState(null, '', `#house=${encodeURIComponent(id)}`);
  const listed = app.houses.find((h) => h.id === id) || { id, rooms: [] };
  const detail = await read('house', () => app.api.house());
  const file = detail ? detail.house || detail : {};
  const fileRooms = Array.isArray(file.rooms) ? file.rooms : [];
  const ids = fileRooms.length ? fileRooms.map((r) => r.id) : listed.rooms || [];
  app.rooms = ids.map((rid) => {
    const r = fileRooms.find((x) => x.id === rid);
    return { id: rid, name: (r && r.name) || `Room ${rid}` };
  });
  app.roomNames = Object.fromEntries(app.rooms.map((r) => [r.id, r.name]));
  app.comfort = file.comfort || {};
  $('house-name').textContent = file.name || listed.name || id;
  const saved = sessionStorage.getItem(`heatmpc.rooms.${id}`);
  app.selection = saved ? { auto: false, rooms: new Set(JSON.parse(saved).filter((r) => ids.includes(r))) }
    : { auto: true, rooms: new Set() };
  buildRoomTable(app.rooms);
  buildRoomPicker();
  editor.build(app.comfort);
  schedules.build();
  await refreshAll();
}

// Loads everything once: each request is sent once (refreshNow does not start the
// window itself here, and the window waits for the house's clock from refreshNow).
async function refreshAll() {
  if (!app.api) return; // main() is still loading the houses
  await refreshCatalogue();
  await refreshNow({ all: true });
  await Promise.all([refreshWindow(), refreshPlan(), modelPanel.refresh(), money.refresh(), schedules.refresh()]);
  money.render(); // the mode may have arrived after the days: the sentence names who heated
}

// The model panel (versions, validation, accept/rollback, mode).
const modelPanel = new ModelPanel({ getApi: () => app.api, onChanged: () => { money.render(); return refreshNow(); } });

// --- series catalogue and the charts' series --------------------------------------------

// What the fixed history charts draw: the API's history series names
// (GET .../history/series); label, unit, steps or lines come from the catalogue. `what`
// names a series the server does not list, in the chart's note.
const ROOM_MEASURED = (room) => `room_temperature_c.${room}`;
const ROOM_REFERENCE = (room) => `reference_c.${room}`;
const HEAT_PUMP_ON = { name: 'setpoint_heat_pump_on', color: '#e8590c', what: 'heat pump on/off' };
// One message per chart, one unit per chart (the heat pump's on/off is shading, not an
// axis): how warm the water was, how much heat went in, how much electricity the pump
// drew, and whether that was in the cheap hours.
const HISTORY_CHARTS = {
  supply: [
    { name: 'supply_temperature_c', color: '#d62728', what: 'supply temperature' },
    { name: 'return_temperature_c', color: '#1f77b4', what: 'return temperature' },
    { name: 'setpoint_supply_temperature_c', color: '#ff7f0e', dash: [5, 4], what: 'supply setpoint' },
    HEAT_PUMP_ON,
  ],
  heat: [
    { name: 'delivered_heat_power_w', color: '#d62728', width: 2, what: 'delivered heat' },
    { name: 'planned_heat_power_w', color: '#393b79', dash: [6, 3], what: 'planned heat' },
    HEAT_PUMP_ON,
  ],
  grid: [
    { name: 'heat_pump_electric_power_w', color: '#e8590c', width: 2, what: 'heat pump electric power' },
    { name: 'grid_power_w', color: '#2ca02c', what: 'grid power' },
    { name: 'pv_power_w', color: '#bcbd22', what: 'PV power' },
  ],
  price: [
    { name: 'forecast.price_dkk_per_kwh', color: '#9467bd', width: 2, what: 'price' },
    HEAT_PUMP_ON,
  ],
};

function fixedChartNames() {
  return new Set([
    ...app.rooms.flatMap((r) => [ROOM_MEASURED(r.id), ROOM_REFERENCE(r.id)]),
    ...Object.values(HISTORY_CHARTS).flat().map((s) => s.name),
  ]);
}

async function refreshCatalogue() {
  const listing = await read('series', () => app.api.seriesCatalogue());
  if (listing === undefined) return;
  app.catalogue = readCatalogue(listing);
  buildOtherSelect();
}

// "More series": every listed series the charts above do not draw, by room, the
// diagnostic ones (catalogue "advanced") only when asked for.
function buildOtherSelect() {
  const select = $('other-select');
  const current = select.value;
  const fixed = fixedChartNames();
  const advanced = $('advanced-toggle').checked;
  const entries = [...app.catalogue.values()].filter((e) => !fixed.has(e.name) && (advanced || !e.advanced));
  const key = entries.map((e) => e.name).join(',');
  if (select.dataset.key === key) return;
  select.dataset.key = key;
  select.textContent = '';
  if (!entries.length) select.append(new Option('(the server lists no further series)', ''));
  const groups = [{ room: null, label: 'House' }, ...app.rooms.map((r) => ({ room: r.id, label: r.name }))];
  for (const g of groups) {
    const inGroup = entries.filter((e) => (e.room ?? null) === g.room);
    if (!inGroup.length) continue;
    const optgroup = document.createElement('optgroup');
    optgroup.label = g.label;
    for (const e of inGroup) {
      const option = new Option(e.label, e.name);
      option.title = e.description;
      optgroup.append(option);
    }
    select.append(optgroup);
  }
  const names = entries.map((e) => e.name);
  select.value = names.includes(current) ? current : names[0] || '';
}

// --- now ------------------------------------------------------------------------------

function latestTime(...times) {
  const ms = times.map((t) => Date.parse(t)).filter(Number.isFinite);
  return ms.length ? new Date(Math.max(...ms)) : null;
}

async function refreshNow({ all = false } = {}) {
  if (!app.api) return;
  const api = app.api;
  const measuredNames = app.rooms.map((r) => ROOM_MEASURED(r.id)).filter((n) => app.catalogue.has(n));
  const askedAt = performance.now();
  const [sp, state, references, schedule] = await Promise.all([
    read('setpoints', () => api.setpoints()),
    read('state', () => api.state()),
    read('references', () => api.references()),
    read('schedule', () => api.schedule()),
  ]);
  if (api !== app.api) return; // the house changed meanwhile
  if (sp !== undefined) app.setpoints = sp;
  if (references) app.references = references;
  if (schedule !== undefined) app.schedule = schedule;
  const clockGuess = latestTime(sp && sp.time, state && state.time) || app.houseTime || new Date();
  const measured = {};
  if (measuredNames.length) {
    const h = await read('measured', () => api.history(measuredNames, new Date(clockGuess - 3 * HOUR), new Date(+clockGuess + HOUR)));
    for (const room of app.rooms) {
      const p = h && h.series ? lastPoint(h.series[ROOM_MEASURED(room.id)]) : null;
      if (p) measured[room.id] = p;
    }
  }
  const before = app.houseTime;
  app.houseTime = latestTime(sp && sp.time, state && state.time, ...Object.values(measured).map((p) => p.time)) || app.houseTime;
  $('house-clock').textContent = app.houseTime ? `House time ${fmt.when(app.houseTime)}` : '';
  renderSetpoints(app.setpoints);
  renderRooms(state, references, measured, app.setpoints, schedule);
  renderSummary();
  renderHeatPumpLine();
  renderFollowing(app.setpoints);
  if (updateSelection()) drawRoomChart(); // a room left or came back to its band
  if (references) editor.show(references);
  if (schedule) schedules.show(schedule, askedAt);
  editor.renderNext(app.setpoints);
  window.heatmpcDashboard.refreshed.now = Date.now();
  pulse();
  if (!all && !before && app.houseTime && app.window.kind !== 'custom') await refreshWindow();
}

function renderHeatPumpLine() {
  const line = heatPumpLine(app.setpoints, app.budget, { rooms: app.rooms, references: app.references, comfort: app.comfort });
  $('hp-line').textContent = line;
}

// Setpoints "following" (when the server sends it): whether the house does what heatmpc
// asked. A warning names each actuator that does not, since when and why.
function renderFollowing(sp) {
  const f = sp && sp.following;
  const box = $('following-warning');
  if (!f || f.status !== 'not_following') { box.hidden = true; box.textContent = ''; return; }
  // "valve:0.7" is the valve of that room, by name; "heat_pump" the heat pump.
  const actuatorName = (id) => {
    const [kind, room] = String(id || '').split(':');
    if (kind === 'valve' && room) return `the valve of ${app.roomNames[room] || `room ${room}`}`;
    if (kind === 'heat_pump') return 'the heat pump';
    return String(id || 'an actuator').replace(/_/g, ' ');
  };
  const parts = (f.actuators || []).map((a) => `${actuatorName(a.actuator)}${a.since ? ` since ${fmt.when(a.since)}` : ''}` +
    `${a.reason ? ` (${fmt.localiseTimes(a.reason)})` : ''}`);
  box.textContent = `Warning: the house is not doing what heatmpc asked${parts.length ? `: ${parts.join('; ')}` : ''}.`;
  box.hidden = false;
}

const renderSummary = () => fillSummary(app);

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

// The rooms the room chart shows until the reader picks: those off their comfort band
// now (setpoints "rooms") or at some time in the window (KPIs, per-room discomfort);
// when every room stayed in its band, the one furthest from its reference now.
function defaultRooms() {
  const status = (app.setpoints && app.setpoints.rooms) || {};
  const perRoom = (app.kpis && app.kpis.rooms) || {};
  const chosen = app.rooms.filter((r) => {
    const s = status[r.id];
    const k = perRoom[r.id];
    return (s && (s.comfort === 'cold' || s.comfort === 'warm')) || (k && k.discomfort_kh > 0);
  }).map((r) => r.id);
  if (chosen.length) return { rooms: chosen, why: 'off their comfort band now or in this window' };
  const known = app.rooms.filter((r) => status[r.id] && Number.isFinite(status[r.id].deviation_k));
  if (!known.length) return { rooms: app.rooms.slice(0, 3).map((r) => r.id), why: 'the first rooms (none judged yet)' };
  known.sort((a, b) => Math.abs(status[b.id].deviation_k) - Math.abs(status[a.id].deviation_k));
  return { rooms: [known[0].id], why: 'furthest from its reference now (every room is in its band)' };
}

// Applies the default choice while the reader has not picked; true when it changed.
function updateSelection() {
  if (!app.selection.auto) {
    $('room-picker-note').textContent = 'Your choice of rooms.';
    return false;
  }
  const { rooms, why } = defaultRooms();
  const changed = rooms.join() !== [...app.selection.rooms].join();
  app.selection.rooms = new Set(rooms);
  for (const c of $('room-picker').querySelectorAll('input')) c.checked = app.selection.rooms.has(c.value);
  $('room-picker-note').textContent = `Showing ${rooms.length === 1 ? 'the room' : `the ${fmt.integer(rooms.length)} rooms`} ${why}; pick others or all.`;
  return changed;
}

function buildRoomPicker() {
  const box = $('room-picker');
  box.textContent = '';
  const choose = (ids) => {
    app.selection = { auto: false, rooms: new Set(ids) };
    for (const c of box.querySelectorAll('input')) c.checked = app.selection.rooms.has(c.value);
    sessionStorage.setItem(`heatmpc.rooms.${app.houseId}`, JSON.stringify(ids));
    updateSelection();
    drawRoomChart();
  };
  app.rooms.forEach((room, i) => {
    const label = document.createElement('label');
    label.className = 'chip';
    label.style.setProperty('--c', PALETTE[i % PALETTE.length]);
    label.innerHTML = '<input type="checkbox"><span></span>';
    label.querySelector('span').textContent = room.name;
    const input = label.querySelector('input');
    input.checked = app.selection.rooms.has(room.id);
    input.value = room.id;
    input.addEventListener('change', () => {
      const ids = [...box.querySelectorAll('input')].filter((c) => c.checked).map((c) => c.value);
      choose(ids);
    });
    box.append(label);
  });
  for (const [text, ids] of [['all rooms', () => app.rooms.map((r) => r.id)], ['none', () => []]]) {
    const b = document.createElement('button');
    b.type = 'button'; b.className = 'link small'; b.textContent = text;
    b.dataset.action = text;
    b.addEventListener('click', () => choose(ids()));
    box.append(b);
  }
  const auto = document.createElement('button');
  auto.type = 'button'; auto.className = 'link small'; auto.textContent = 'rooms off their band';
  auto.dataset.action = 'auto';
  auto.addEventListener('click', () => {
    sessionStorage.removeItem(`heatmpc.rooms.${app.houseId}`);
    app.selection.auto = true;
    updateSelection();
    drawRoomChart();
  });
  box.append(auto);
}

// The series the window needs: every room's measured temperature and reference (so
// picking rooms needs no new request), the fixed charts', and the one "More series" shows.
function windowNames() {
  const names = [...fixedChartNames()];
  const other = $('other-select').value;
  if (other) names.push(other);
  return [...new Set(names)].filter((n) => app.catalogue.has(n));
}

// Each window refresh has a number; an answer that arrives after a later refresh began
// (a poll that started before the reader chose 7 days) is dropped.
let windowRequest = 0;
async function refreshWindow() {
  if (!app.api) return;
  const api = app.api;
  const request = ++windowRequest;
  const [from, to] = windowRange();
  $('window-label').textContent = `${fmt.when(from)} – ${fmt.when(to)}, house time`;
  const names = windowNames();
  const [history, kpis] = await Promise.all([
    names.length ? read('history', () => api.history(names, from, to)) : Promise.resolve({ series: {} }),
    read('kpis', () => api.kpis(from, to)),
  ]);
  if (api !== app.api || request !== windowRequest) return;
  if (history !== undefined) {
    app.history = (history && history.series) || {};
    app.historyRange = [from, to];
  }
  if (kpis !== undefined) {
    app.kpis = kpis;
    renderKpis(kpis, { roomNames: app.roomNames, roomCount: app.rooms.length });
  }
  updateSelection();
  drawWindowCharts();
  window.heatmpcDashboard.refreshed.window = Date.now();
}

const charts = {};
function setUpCharts() {
  charts.rooms = new Chart('rooms', $('chart-rooms'), { height: 280, readout: roomReadout });
  for (const name of ['supply', 'heat', 'grid', 'price', 'other', 'planPower', 'planPrice', 'planTemperature']) {
    const id = { planPower: 'chart-plan-power', planPrice: 'chart-plan-price', planTemperature: 'chart-plan-temperature' }[name] || `chart-${name}`;
    charts[name] = new Chart(name, $(id));
  }
}

// One line for the hovered time of the room chart: "Ground floor room 1 20.3 °C (wants
// 21.0 °C) · ..." for every room shown.
function roomReadout(chart, idx) {
  const parts = [];
  chart.lines.forEach((line, i) => {
    if (line.role !== 'measured') return;
    const ref = chart.lines.findIndex((l) => l.role === 'reference' && (l.room === line.room || l.shared));
    const wants = ref >= 0 ? chart.valueText(ref, idx) : '–';
    parts.push(`${app.roomNames[line.room]} ${chart.valueText(i, idx)}${wants !== '–' ? ` (wants ${wants})` : ''}`);
  });
  return `${fmt.when(chart.plot.data[0][idx])}: ${parts.join(' · ')}`;
}

const pts = (name) => (app.history && app.history[name]) || [];

// The one chart-building function for history: a chart draws the listed series with the
// catalogue's label, unit and held flag; the note says in words what the server does not
// list and what has no data in the window.
function drawHistory(chart, specs, note = '') {
  const lines = []; const absent = []; const empty = [];
  for (const spec of specs) {
    const entry = app.catalogue.get(spec.name);
    if (!entry) { absent.push(spec.what || spec.name); continue; }
    const points = pts(spec.name);
    if (!points.length) empty.push(entry.label);
    lines.push({ ...spec, label: spec.label || entry.label, unit: entry.unit, held: entry.held, holdS: entry.holdS, points });
  }
  const notes = [note];
  if (absent.length) notes.push(`The server lists no ${fmt.listWords([...new Set(absent)])} series.`);
  if (empty.length && empty.length < lines.length) notes.push(`No data in this window for ${fmt.listWords(empty)}.`);
  chart.update(lines, { range: app.historyRange, note: notes.filter(Boolean).join(' ') });
}

function drawRoomChart() {
  if (!app.history) return;
  const specs = [];
  const bandK = Number.isFinite(app.comfort.band_k) ? app.comfort.band_k : 1;
  const shown = app.rooms.filter((room) => app.selection.rooms.has(room.id));
  // Rooms that all follow the same target get one target line and one band (11 dashed
  // lines on top of each other read as one anyway, and their bands would pile up).
  const targets = shown.map((room) => JSON.stringify(pts(ROOM_REFERENCE(room.id))));
  const shared = shown.length > 1 && targets[0] !== '[]' && targets.every((t) => t === targets[0]);
  app.rooms.forEach((room, i) => {
    if (!app.selection.rooms.has(room.id)) return;
    const color = PALETTE[i % PALETTE.length];
    specs.push({ name: ROOM_MEASURED(room.id), what: `${room.name} temperature`, color, room: room.id, role: 'measured' });
    if (!shared) {
      specs.push({ name: ROOM_REFERENCE(room.id), what: `${room.name} target`, color, room: room.id, role: 'reference', dash: [5, 4], width: 1.2, bandK });
    }
  });
  if (shared) {
    specs.push({ name: ROOM_REFERENCE(shown[0].id), what: 'target', label: 'Target (every room shown)', color: '#2b8a3e',
      room: null, shared: true, role: 'reference', dash: [5, 4], width: 1.4, bandK });
  }
  drawHistory(charts.rooms, specs, app.selection.rooms.size ? '' : 'Pick rooms above.');
}

function drawWindowCharts() {
  if (!app.history) return;
  drawRoomChart();
  for (const [name, specs] of Object.entries(HISTORY_CHARTS)) drawHistory(charts[name], specs);
  const other = $('other-select').value;
  if (other) drawHistory(charts.other, [{ name: other, color: '#17becf' }]);
  else charts.other.update([], { note: 'The server lists no further series.' });
}

// --- the plan -------------------------------------------------------------------------

async function refreshPlan() {
  if (!app.api) return;
  const api = app.api;
  const budget = await read('budget', () => api.budget());
  if (api !== app.api || budget === undefined) return;
  app.budget = budget;
  renderPlan(budget, charts);
  renderSummary();
  renderHeatPumpLine();
  window.heatmpcDashboard.refreshed.plan = Date.now();
}

// --- wiring ---------------------------------------------------------------------------

const editor = new ReferenceEditor({
  getApi: () => app.api,
  getRooms: () => app.rooms,
  getSetpoints: () => app.setpoints,
  onSaved: () => { refreshNow(); },
});

const schedules = new ScheduleEditor({
  getApi: () => app.api,
  getRooms: () => app.rooms,
  getComfort: () => app.comfort,
  getHouseTime: () => app.houseTime,
  onSaved: () => { refreshNow(); },
});

const money = new MoneyView({ getApi: () => app.api, getHouseTime: () => app.houseTime, getMode: () => modelPanel.mode });
window.heatmpcDashboard.money = money;

function setUpControls() {
  setUpTheme(() => { for (const c of Object.values(registry)) c.restyle(); money.redraw(); });
  $('tz').textContent = `${fmt.timeZone} (${new Intl.DateTimeFormat().resolvedOptions().locale})`;
  updateTokenButton();
  $('token-button').addEventListener('click', async () => {
    if (getToken()) { setToken(''); updateTokenButton(); return; }
    readPromptCancelled = false;
    const token = await askToken(app.api ? 'Changes need the server\'s write token.' : 'This server needs a token for reading too.');
    if (token) refreshAll();
  });
  $('house-select').addEventListener('change', (e) => selectHouse(e.target.value));
  $('other-select').addEventListener('change', () => refreshWindow());
  $('advanced-toggle').addEventListener('change', () => { buildOtherSelect(); refreshWindow(); });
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
// the tab is hidden or a token is being asked for.
function poll(fn, every) {
  const run = async () => {
    if (!document.hidden && app.api && !readTokenPrompt) {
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
  // The server is starting, unreachable or wants a token: keep trying (at once when a
  // token has been given).
  while (!(await loadHouses())) {
    await (readTokenPrompt || new Promise((r) => setTimeout(r, POLL_NOW_MS)));
  }
  poll(refreshNow, POLL_NOW_MS);
  poll(async () => {
    await refreshCatalogue();
    if (app.window.kind !== 'custom') await refreshWindow();
    await refreshPlan();
    await modelPanel.refresh();
    await money.refresh();
  }, POLL_CHARTS_MS);
  window.heatmpcDashboard.ready = true;
}

main();
