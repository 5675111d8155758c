// Figure cards: the key figures of a window (GET .../kpis, docs/kpis.md) and the plan's
// totals. A figure the server sends as null (no data for it in the window) reads "No
// data" with the reason, never a 0 that looks perfect or free; counts are integers.
import * as fmt from './format.js';

const $ = (id) => document.getElementById(id);

export function kpiCard(label, value, { title = '', key = '', detail = '', missing = false } = {}) {
  const div = document.createElement('div');
  div.className = `kpi${missing ? ' nodata' : ''}`;
  if (key) div.dataset.key = key;
  div.title = title;
  div.innerHTML = '<span class="kpi-value"></span><span class="kpi-label"></span><span class="kpi-detail"></span>';
  div.children[0].textContent = value;
  div.children[1].textContent = label;
  div.children[2].textContent = detail;
  return div;
}

// A figure, or "No data" and why when v is not a number.
export function figure(label, v, format, { key, title = '', why = '', detail = '' }) {
  const known = typeof v === 'number' && Number.isFinite(v);
  return kpiCard(label, known ? format(v) : 'No data', { key, title: known ? title : why, detail: known ? detail : why, missing: !known });
}

function worstRoomCard(k, roomNames, why) {
  const v = k.discomfort_kh_worst_room;
  const title = 'The room longest and furthest outside its comfort band';
  if (!Number.isFinite(v)) return kpiCard('Worst room', 'No data', { key: 'worst_room', detail: why, title: why, missing: true });
  const name = roomNames[k.worst_room];
  if (v > 0 && name) return kpiCard('Worst room', `${fmt.num(v, 1)} °C·h`, { key: 'worst_room', detail: name, title });
  return kpiCard('Worst room', 'None', { key: 'worst_room', detail: 'no room left its band', title });
}

// Fills #kpis and #kpi-note from a GET .../kpis answer (null: none yet).
export function renderKpis(k, { roomNames, roomCount }) {
  const box = $('kpis');
  const note = $('kpi-note');
  box.textContent = '';
  note.textContent = '';
  if (!k) { box.append(kpiCard('Key figures', 'None yet', { missing: true })); return; }
  const noRooms = 'no room temperatures in this window';
  const noPower = 'no measured heat-pump power in this window';
  const energyKnown = k.energy_known_hours > 0;
  const split = Number.isFinite(k.discomfort_cold_kh) && Number.isFinite(k.discomfort_warm_kh)
    ? `${fmt.num(k.discomfort_cold_kh, 1)} °C·h too cold, ${fmt.num(k.discomfort_warm_kh, 1)} °C·h too warm` : '';
  // Everyday figures first; the engineering ones under "Advanced" (a <details> inside
  // the grid, so every card is still one of #kpis).
  box.append(
    figure('Too cold or too warm', k.discomfort_kh, (v) => `${fmt.num(v, 1)} °C·h`, {
      key: 'discomfort_kh', why: noRooms, detail: split ? `${split}; 1 °C too cold for 1 hour counts 1` : '1 °C too cold for 1 hour counts 1',
      title: 'How far and how long rooms were outside their comfort band, summed over rooms' }),
    worstRoomCard(k, roomNames, noRooms),
    figure('Electricity', k.energy_kwh, (v) => fmt.kwh(v), { key: 'energy_kwh', why: noPower, title: 'Heat pump electricity' }),
    figure('From the grid', k.grid_energy_kwh, (v) => fmt.kwh(v), { key: 'grid_energy_kwh', why: noPower,
      title: 'Heat pump electricity not covered by solar panels' }),
    figure('Cost', k.cost_dkk, (v) => fmt.dkk(v), { key: 'cost_dkk', why: noPower, title: 'Grid electricity times the price at the time' }),
    // The server answers null for delivered heat and starts without their data; fallback
    // steps are 0 in a window without steps, so read that as unknown.
    figure('Heat delivered', k.heat_kwh, (v) => fmt.kwh(v), { key: 'heat_kwh',
      why: 'no delivered heat (supply, return and valves) in this window',
      title: 'Heat into the floors, from supply, return and open valves' }),
  );
  const advanced = document.createElement('details');
  advanced.className = 'advanced kpi-advanced';
  advanced.innerHTML = '<summary>Advanced figures</summary><div class="kpis"></div>';
  advanced.querySelector('.kpis').append(
    figure('Typical distance from target (RMS)', k.comfort_rms_k, (v) => `${fmt.num(v, 2)} °C`, {
      key: 'comfort_rms_k', why: noRooms, title: 'Root mean square of room temperature minus target, over rooms and time' }),
    figure('Compressor starts', k.compressor_starts, (v) => fmt.integer(v), {
      key: 'compressor_starts', why: noPower }),
    figure('Fallback steps', k.control_steps > 0 ? k.fallback_steps : null, (v) => fmt.integer(v), {
      key: 'fallback_steps', why: 'no control steps in this window',
      detail: k.control_steps > 0 ? `decided by the simple rule, of ${fmt.integer(k.control_steps)} quarter-hours` : '',
      title: 'Quarter-hour control steps decided by the simple thermostat rule instead of the optimiser' }),
  );
  box.append(advanced);
  const parts = [];
  if (!(k.room_known_hours > 0) && !energyKnown && !(k.control_steps > 0)) parts.push('The server has no data for this window.');
  if (Number.isFinite(k.comfort_band_k)) parts.push(`Comfort band: ±${fmt.numShort(k.comfort_band_k, 2)} °C around each target.`);
  if (Number.isFinite(k.hours)) {
    parts.push(`Room temperatures known for ${fmt.numShort(k.room_known_hours, 1)} of ${fmt.numShort(k.hours * roomCount, 1)} room-hours; ` +
      `heat-pump power for ${fmt.numShort(k.energy_known_hours, 1)} of ${fmt.numShort(k.hours, 1)} h.`);
  }
  note.textContent = parts.join(' ');
}
