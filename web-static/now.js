// "Now": the heat pump panel (GET .../setpoints) and the room table (GET .../state,
// .../references, the newest room sensor values, and the controller's judgement of each
// room in setpoints "rooms"). Times are the house's.
import * as fmt from './format.js';

const $ = (id) => document.getElementById(id);

export function buildRoomTable(rooms) {
  const body = $('rooms').querySelector('tbody');
  body.textContent = '';
  for (const room of rooms) {
    const tr = document.createElement('tr');
    tr.dataset.room = room.id;
    tr.innerHTML = `<th scope="row" class="room-name"></th>
      <td class="measured">–</td><td class="reference">–</td><td class="status">–</td>
      <td class="floor">–</td><td class="valve">–</td><td class="estimated adv-col">–</td>`;
    tr.querySelector('.room-name').textContent = room.name;
    body.append(tr);
  }
  buildTiles(rooms);
}

// A room's state in words and an icon, so that it is never told by colour alone.
const STATUS = {
  cold: { word: 'Too cold', icon: '❄' },
  warm: { word: 'Too warm', icon: '▲' },
  ok: { word: 'Comfortable', icon: '✓' },
  unknown: { word: 'No reading', icon: '?' },
};
export function roomStatus(s) {
  const key = s && STATUS[s.comfort] ? s.comfort : (s && s.comfort ? 'ok' : 'unknown');
  return { key, ...STATUS[key] };
}

function statusHtml(st) {
  return `<span class="status-badge status-${st.key}"><span class="icon" aria-hidden="true">${st.icon}</span> ${st.word}</span>`;
}

// The room tiles at the top: one per room, the temperature now large, the target small,
// the status in words with an icon, and whether the room is being heated now.
export function buildTiles(rooms) {
  const box = $('tiles');
  box.textContent = '';
  for (const room of rooms) {
    const tile = document.createElement('article');
    tile.className = 'tile';
    tile.dataset.room = room.id;
    tile.innerHTML = `<h3 class="tile-name"></h3>
      <p class="tile-temp"><span class="tile-now">–</span><span class="tile-unit"> °C</span></p>
      <p class="tile-target">target <span class="tile-ref">–</span></p>
      <p class="tile-status"></p>
      <p class="tile-heat"></p>`;
    tile.querySelector('.tile-name').textContent = room.name;
    box.append(tile);
  }
}

function renderTile(tile, { now, ref, status, valve, s }) {
  tile.querySelector('.tile-now').textContent = fmt.num(now, 1);
  tile.querySelector('.tile-now').dataset.value = Number.isFinite(now) ? String(now) : '';
  tile.querySelector('.tile-ref').textContent = fmt.celsius(ref);
  tile.querySelector('.tile-status').innerHTML = statusHtml(status);
  tile.dataset.status = status.key;
  const heat = tile.querySelector('.tile-heat');
  heat.dataset.value = valve === undefined ? '' : String(!!valve);
  heat.innerHTML = valve === undefined ? ''
    : valve ? '<span aria-hidden="true">♨</span> heating now' : '<span aria-hidden="true">○</span> not heating now';
  const why = s && s.reason ? fmt.localiseTimes(s.reason) : '';
  tile.title = why;
  tile.setAttribute('aria-label', `${tile.querySelector('.tile-name').textContent}: ${fmt.celsius(now)}, ` +
    `target ${fmt.celsius(ref)}, ${status.word.toLowerCase()}${valve === undefined ? '' : valve ? ', heating now' : ', not heating now'}`);
}

export function renderSetpoints(sp) {
  const el = $('heatpump');
  if (!sp) {
    el.dataset.time = '';
    $('hp-onoff').textContent = '–';
    return;
  }
  el.dataset.time = sp.time || '';
  const onoff = $('hp-onoff');
  onoff.textContent = sp.heat_pump_on ? 'On' : 'Off';
  onoff.dataset.value = String(!!sp.heat_pump_on);
  el.classList.toggle('on', !!sp.heat_pump_on);
  const supply = $('hp-supply');
  supply.textContent = fmt.celsius(sp.supply_temperature_c);
  supply.dataset.value = String(sp.supply_temperature_c);
  const source = $('sp-source');
  source.textContent = fmt.sourceText(sp.source);
  source.dataset.value = sp.source || '';
  source.className = `badge source-${sp.source}`;
  $('sp-stale').hidden = !sp.stale;
  $('sp-stale').dataset.value = String(!!sp.stale);
  $('sp-reason-row').hidden = !sp.reason;
  $('sp-reason').textContent = fmt.localiseTimes(sp.reason || '');
  $('sp-reason').dataset.value = sp.reason || '';
  const valves = sp.valves_open || {};
  const open = Object.values(valves).filter(Boolean).length;
  $('sp-valves').textContent = `${fmt.integer(open)} of ${fmt.integer(Object.keys(valves).length)}`;
  $('sp-valves').dataset.value = String(open);
  $('sp-valid').textContent = sp.valid_until ? `${fmt.when(sp.time)} – ${fmt.clock(sp.valid_until)}` : fmt.when(sp.time);
  $('sp-solve').textContent = Number.isFinite(sp.solve_time_ms) ? fmt.ms(sp.solve_time_ms) : '–';
  for (const tr of $('rooms').querySelectorAll('tbody tr')) {
    const cell = tr.querySelector('.valve');
    const v = valves[tr.dataset.room];
    cell.dataset.value = v === undefined ? '' : String(!!v);
    cell.innerHTML = v === undefined ? '–' : `<span class="valve-badge ${v ? 'open' : 'closed'}">${v ? 'open' : 'closed'}</span>`;
  }
}

// What the reference follows, for the reference cell's tooltip (GET .../schedule, read
// only: schedules are set through the API, docs/schedules.md).
function scheduleText(schedule, id) {
  if (!schedule) return '';
  const lines = [];
  const away = schedule.away;
  if (away && (!away.rooms || away.rooms.includes(id))) {
    lines.push(`away until ${fmt.when(away.until)}: ${fmt.num(away.reference_c, 1)} °C`);
  }
  const points = (schedule.rooms && schedule.rooms[id]) || [];
  for (const p of points) lines.push(`${p.days.join(' ')} ${p.time}: ${fmt.num(p.reference_c, 1)} °C`);
  if (points.length) lines.push(`(local time, ${schedule.time_zone}; a manual change holds until the next switch)`);
  return lines.join('\n');
}

// measured: {room id: {time, value}} of the newest sensor values; sp: GET .../setpoints;
// schedule: GET .../schedule (may be undefined).
export function renderRooms(state, references, measured, sp, schedule) {
  const refs = (references && references.rooms) || {};
  const est = (state && state.rooms) || {};
  const status = (sp && sp.rooms) || {};
  for (const tr of $('rooms').querySelectorAll('tbody tr')) {
    const id = tr.dataset.room;
    const m = measured[id];
    const e = est[id] || {};
    const ref = refs[id];
    const cellM = tr.querySelector('.measured');
    cellM.textContent = m ? fmt.num(m.value, 1) : '–';
    cellM.title = m ? `measured ${fmt.when(m.time)}` : 'no measurement in the last hours';
    const cellE = tr.querySelector('.estimated');
    // The filter's estimate is a diagnostic: shown only where it tells something the
    // sensor does not (no reading, or 0.3 °C apart); its value is always in data-value.
    const differs = !m || !Number.isFinite(e.temperature_c) || Math.abs(m.value - e.temperature_c) >= 0.3;
    cellE.textContent = differs ? fmt.num(e.temperature_c, 1) : '–';
    cellE.dataset.value = Number.isFinite(e.temperature_c) ? String(e.temperature_c) : '';
    cellE.title = Number.isFinite(e.temperature_std_k) ? `± ${fmt.kelvin(e.temperature_std_k)} (1 σ)` : '';
    tr.querySelector('.reference').textContent = fmt.num(ref, 1);
    tr.querySelector('.reference').dataset.value = Number.isFinite(ref) ? String(ref) : '';
    tr.querySelector('.reference').title = scheduleText(schedule, id);
    tr.querySelector('.floor').textContent = fmt.num(e.floor_temperature_c, 1);
    // Cold or warm as the controller judged the room at its last step (setpoints "rooms").
    const s = status[id] || {};
    const st = roomStatus(status[id]);
    tr.querySelector('.status').innerHTML = statusHtml(st);
    tr.querySelector('.status').dataset.value = st.key;
    const tile = document.querySelector(`#tiles .tile[data-room="${CSS.escape(id)}"]`);
    const valves = (sp && sp.valves_open) || {};
    if (tile) {
      renderTile(tile, { now: m ? m.value : (Number.isFinite(s.temperature_c) ? s.temperature_c : e.temperature_c),
        ref, status: st, valve: valves[id], s });
    }
    tr.classList.toggle('cold', s.comfort === 'cold');
    tr.classList.toggle('warm', s.comfort === 'warm');
    tr.title = Number.isFinite(s.deviation_k)
      ? `${s.deviation_k >= 0 ? '+' : ''}${fmt.num(s.deviation_k, 1)} °C from the target${s.reason ? `: ${fmt.localiseTimes(s.reason)}` : ''}`
      : '';
  }
}

// The heat pump in one plain sentence: on or off, until when, and why ("Off until 10:00:
// electricity is dear now (0.63 kr/kWh against 0.41 on average over the plan); every room
// stays above 20.0 °C"). From the setpoints (source, reason, the rooms' judgement and
// their reason/until), the plan (GET .../budget: when the heat pump turns on or off
// next, the price now) and the comfort band.
export function heatPumpLine(sp, budget, { rooms = [], references = null, comfort = {} } = {}) {
  if (!sp) return '';
  const on = !!sp.heat_pump_on;
  const t = Date.parse(sp.time);
  const points = (budget && budget.points) || [];
  const step = (budget && Number.isFinite(budget.time_step_s) ? budget.time_step_s : 3600) * 1000;
  // The plan's next change of the heat pump after now, and the plan's step in force now.
  let until = null; let nowPoint = null;
  for (const p of points) {
    const pt = Date.parse(p.time);
    if (pt <= t && t < pt + step) nowPoint = p;
    if (pt > t && !!p.heat_pump_on !== on && until === null) until = pt;
  }
  const roomUntil = Object.values(sp.rooms || {}).map((r) => Date.parse(r.until)).filter((x) => Number.isFinite(x) && x > t);
  if (until === null && roomUntil.length) until = Math.min(...roomUntil);
  // Until a time today reads as a clock time, a later one with its day.
  const untilText = (ms) => (fmt.day(new Date(ms)) === fmt.day(new Date(t)) ? fmt.clock(new Date(ms)) : `${fmt.day(new Date(ms))} ${fmt.clock(new Date(ms))}`);
  const head = `${on ? 'On' : 'Off'}${until !== null ? ` until ${untilText(until)}` : ''}`;
  const prices = points.map((p) => p.price_dkk_per_kwh).filter(Number.isFinite);
  const mean = prices.length ? prices.reduce((a, b) => a + b, 0) / prices.length : NaN;
  const price = nowPoint ? nowPoint.price_dkk_per_kwh : NaN;
  const kr = (v) => `${fmt.num(v, 2)} kr/kWh`;
  const why = [];
  const status = sp.rooms || {};
  const cold = rooms.filter((r) => status[r.id] && status[r.id].comfort === 'cold');
  const refs = (references && references.rooms) || {};
  const band = Number.isFinite(comfort.band_k) ? comfort.band_k : 1;
  const lows = rooms.map((r) => refs[r.id]).filter(Number.isFinite).map((r) => r - band);
  if (sp.stale) why.push('no recent measurement, so it heats to keep the house safe from frost');
  else if (sp.source === 'fallback') why.push(`heatmpc could not plan, so a simple thermostat rule decides${sp.reason ? ` (${fmt.localiseTimes(sp.reason)})` : ''}`);
  else if (sp.source === 'initial') why.push('heatmpc has not decided anything yet');
  else if (sp.source === 'excitation') why.push('a test day: the valves open in turn so heatmpc can learn the house');
  else if (!on) {
    if (Number.isFinite(price) && Number.isFinite(mean) && price > mean * 1.05) {
      why.push(`electricity is dear now (${kr(price)}; ${kr(mean)} on average over the next ${fmt.integer(points.length * step / 3.6e6)} h)`);
    } else if (sp.source === 'flex_off') why.push('the plan heats at cheaper hours');
    else why.push('no room needs heat now');
  } else {
    const open = Object.entries(sp.valves_open || {}).filter(([, v]) => v).length;
    if (Number.isFinite(price) && Number.isFinite(mean) && price < mean * 0.95) {
      why.push(`electricity is cheap now (${kr(price)}; ${kr(mean)} on average), so it heats ahead`);
    }
    why.push(`${fmt.integer(open)} ${open === 1 ? 'room is' : 'rooms are'} being heated`);
  }
  if (cold.length) why.push(`${fmt.listWords(cold.map((r) => r.name))} ${cold.length === 1 ? 'is' : 'are'} below target`);
  else if (lows.length && sp.source !== 'initial') why.push(`every room is kept above ${fmt.celsius(Math.min(...lows))}`);
  return `${head}: ${why.join('; ')}.`;
}
