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
      <td class="measured">–</td><td class="estimated">–</td><td class="reference">–</td>
      <td class="floor">–</td><td class="valve">–</td>`;
    tr.querySelector('.room-name').textContent = room.name;
    body.append(tr);
  }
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
    cell.innerHTML = v === undefined ? '–' : `<span class="valve ${v ? 'open' : 'closed'}">${v ? 'open' : 'closed'}</span>`;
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
    cellE.textContent = fmt.num(e.temperature_c, 1);
    cellE.title = Number.isFinite(e.temperature_std_k) ? `± ${fmt.kelvin(e.temperature_std_k)} (1 σ)` : '';
    tr.querySelector('.reference').textContent = fmt.num(ref, 1);
    tr.querySelector('.reference').dataset.value = Number.isFinite(ref) ? String(ref) : '';
    tr.querySelector('.reference').title = scheduleText(schedule, id);
    tr.querySelector('.floor').textContent = fmt.num(e.floor_temperature_c, 1);
    // Cold or warm as the controller judged the room at its last step (setpoints "rooms").
    const s = status[id] || {};
    tr.classList.toggle('cold', s.comfort === 'cold');
    tr.classList.toggle('warm', s.comfort === 'warm');
    tr.title = Number.isFinite(s.deviation_k)
      ? `${s.deviation_k >= 0 ? '+' : ''}${fmt.kelvin(s.deviation_k, 1)} from the reference${s.reason ? `: ${fmt.localiseTimes(s.reason)}` : ''}`
      : '';
  }
}
