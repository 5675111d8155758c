// The sentence at the top of the page: which rooms are short of heat (or too warm) and
// why, from the controller's own judgement of every room at its last step
// (GET .../setpoints "rooms", each with a reason in words), and what the plan saves.
import * as fmt from './format.js';
import { planSentence } from './plan.js';

const $ = (id) => document.getElementById(id);

// sp: GET .../setpoints; rooms: [{id, name}]; comfort: the house file's "comfort".
export function roomsSentence(sp, rooms, comfort) {
  const status = sp && sp.rooms;
  if (!status || !Object.keys(status).length) return 'The controller has not judged the rooms yet.';
  const band = Number.isFinite(comfort.band_k) ? `${fmt.numShort(comfort.band_k, 2)} °C of` : 'the comfort band around';
  const off = rooms.filter((r) => status[r.id] && (status[r.id].comfort === 'cold' || status[r.id].comfort === 'warm'));
  const unknown = rooms.filter((r) => !status[r.id] || status[r.id].comfort === 'unknown');
  const at = `At ${fmt.when(sp.time)}`;
  const parts = [];
  if (!off.length && unknown.length === rooms.length) parts.push(`${at} no room temperature is known.`);
  else if (!off.length) parts.push(`${at} every room${unknown.length ? ' with a known temperature' : ''} is within ${band} its target.`);
  else parts.push(`${at}:`);
  for (const r of off) {
    const s = status[r.id];
    const how = s.comfort === 'cold' ? 'below' : 'above';
    parts.push(`${r.name} is ${fmt.num(Math.abs(s.deviation_k), 1)} °C ${how} its target ` +
      `(${fmt.celsius(s.temperature_c)}, ${s.measured ? 'measured' : 'estimated'})` +
      `${s.reason ? `: ${fmt.localiseTimes(s.reason)}` : ''}.`);
  }
  if (unknown.length && unknown.length < rooms.length) parts.push(`No temperature known for ${fmt.listWords(unknown.map((r) => r.name))}.`);
  return parts.join(' ');
}

export function renderSummary({ setpoints, budget, rooms, comfort }) {
  $('summary-rooms').textContent = roomsSentence(setpoints, rooms, comfort);
  $('summary-plan').textContent = planSentence(budget);
}
