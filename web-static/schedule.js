// The week's targets per room (GET/PUT .../schedule), away (PUT/DELETE .../away) and
// boost, as docs/schedules.md defines them. The editor shows one room's week as a list
// of switch points per day ("from 06:00: 21 °C"); a day can be copied to other days and
// a week saved for one room or every room at once. Values are checked against the
// house's comfort range before anything is sent. Boost is the away override with a
// higher target for one room (or all) until a time: the API has one override at a time,
// so a boost replaces an away and the reverse (the page says so).
import { ApiError, isoUtc } from './api.js';
import { withToken } from './refs.js';
import * as fmt from './format.js';

const $ = (id) => document.getElementById(id);
export const DAYS = ['mon', 'tue', 'wed', 'thu', 'fri', 'sat', 'sun'];
const DAY_NAMES = { mon: 'Monday', tue: 'Tuesday', wed: 'Wednesday', thu: 'Thursday', fri: 'Friday', sat: 'Saturday', sun: 'Sunday' };
const HOUR = 3600 * 1000;

// API points [{days, time, reference_c}] -> {mon: [{time, ref}], ...} sorted by time.
export function toWeek(points) {
  const week = Object.fromEntries(DAYS.map((d) => [d, []]));
  for (const p of points || []) for (const d of p.days || []) if (week[d]) week[d].push({ time: p.time, ref: p.reference_c });
  for (const d of DAYS) week[d].sort((a, b) => a.time.localeCompare(b.time));
  return week;
}
// The reverse: one API point per (time, target), listing its days in week order.
export function fromWeek(week) {
  const byKey = new Map();
  for (const d of DAYS) {
    for (const p of week[d]) {
      const key = `${p.time}|${p.ref}`;
      if (!byKey.has(key)) byKey.set(key, { days: [], time: p.time, reference_c: p.ref });
      byKey.get(key).days.push(d);
    }
  }
  return [...byKey.values()].sort((a, b) => a.time.localeCompare(b.time) || DAYS.indexOf(a.days[0]) - DAYS.indexOf(b.days[0]));
}

export class ScheduleEditor {
  constructor({ getApi, getRooms, getComfort, getHouseTime, onSaved }) {
    Object.assign(this, { getApi, getRooms, getComfort, getHouseTime, onSaved });
    this.server = null; // the last GET .../schedule
    this.week = null;   // the week being edited (the selected room's)
    this.dirty = false;
    this.wroteAt = -Infinity;
    $('sched-room').addEventListener('change', () => this.load());
    $('sched-form').addEventListener('submit', (e) => { e.preventDefault(); this.save(); });
    $('sched-revert').addEventListener('click', () => { this.dirty = false; this.load(); });
    $('away-form').addEventListener('submit', (e) => { e.preventDefault(); this.saveAway(); });
    $('away-clear').addEventListener('click', () => this.clearAway());
    $('boost-form').addEventListener('submit', (e) => { e.preventDefault(); this.boost(); });
  }

  build() {
    for (const id of ['sched-room', 'boost-room']) {
      const select = $(id);
      select.textContent = '';
      if (id === 'boost-room') select.append(new Option('every room', ''));
      for (const r of this.getRooms()) select.append(new Option(r.name, r.id));
    }
    this.server = null;
    this.dirty = false;
  }

  async refresh() { /* the schedule arrives with the "now" refresh (GET .../schedule) */ }

  range() {
    const c = this.getComfort() || {};
    return { min: c.reference_min_c ?? 15, max: c.reference_max_c ?? 28 };
  }

  // A typed target, checked against the comfort range: {value} or {error} with the unit.
  readTarget(text) {
    const { min, max } = this.range();
    const r = fmt.parseDecimal(text);
    const span = `${fmt.numShort(min, 1)} °C and ${fmt.numShort(max, 1)} °C`;
    if (r.error === 'empty') return { error: `Type a target between ${span}.` };
    if (r.error) return { error: `"${String(text).trim()}" is not a temperature: type a number between ${span}.` };
    if (r.value < min || r.value > max) return { error: `${fmt.numShort(r.value, 2)} °C is outside the house's range: choose between ${span}.` };
    return r;
  }

  // askedAt: when the GET was sent (performance.now()); an answer asked for before the
  // page's last write would put the old schedule back, and is dropped.
  show(schedule, askedAt = Infinity) {
    if (askedAt < this.wroteAt) return;
    this.server = schedule;
    if (!this.dirty) this.load();
    this.showOverride();
    this.defaults();
  }

  load() {
    const room = $('sched-room').value;
    this.week = toWeek(this.server && this.server.rooms ? this.server.rooms[room] : []);
    this.dirty = false;
    this.render();
  }

  render() {
    const box = $('sched-week');
    box.textContent = '';
    for (const d of DAYS) {
      const row = document.createElement('div');
      row.className = 'sched-day';
      row.dataset.day = d;
      const head = document.createElement('div');
      head.className = 'sched-day-head';
      head.innerHTML = '<strong></strong>';
      head.querySelector('strong').textContent = DAY_NAMES[d];
      const copy = document.createElement('select');
      copy.className = 'sched-copy';
      copy.setAttribute('aria-label', `Copy ${DAY_NAMES[d]} to`);
      copy.append(new Option('Copy to…', ''), new Option('every weekday', 'weekdays'),
        new Option('the weekend', 'weekend'), new Option('every day', 'all'),
        ...DAYS.filter((o) => o !== d).map((o) => new Option(DAY_NAMES[o], o)));
      copy.addEventListener('change', () => { if (copy.value) this.copyDay(d, copy.value); });
      const add = document.createElement('button');
      add.type = 'button'; add.className = 'link small sched-add'; add.textContent = '+ add a time';
      add.setAttribute('aria-label', `Add a time on ${DAY_NAMES[d]}`);
      add.addEventListener('click', () => {
        const last = this.week[d].at(-1);
        this.week[d].push({ time: last ? '22:00' : '06:00', ref: last ? last.ref : (this.getComfort()?.default_reference_c ?? 21) });
        this.changed();
      });
      const actions = document.createElement('div');
      actions.className = 'sched-actions';
      actions.append(add, copy);
      row.append(head);
      const list = document.createElement('div');
      list.className = 'sched-points';
      if (!this.week[d].length) {
        const p = document.createElement('span');
        p.className = 'muted small';
        p.textContent = 'no change of target on this day';
        list.append(p);
      }
      this.week[d].forEach((p, k) => {
        const item = document.createElement('div');
        item.className = 'sched-point';
        item.innerHTML = `<label>from <input type="time" class="sched-time" required></label>
          <label>to <input type="text" inputmode="decimal" class="sched-ref" autocomplete="off"> °C</label>
          <button type="button" class="link small sched-remove">remove</button>`;
        const time = item.querySelector('.sched-time');
        const ref = item.querySelector('.sched-ref');
        time.value = p.time;
        ref.value = p.text ?? fmt.fieldNumber(p.ref);
        time.setAttribute('aria-label', `${DAY_NAMES[d]}, switch ${k + 1}: time`);
        ref.setAttribute('aria-label', `${DAY_NAMES[d]}, switch ${k + 1}: target in °C`);
        for (const ev of ['input', 'change']) time.addEventListener(ev, () => { p.time = time.value; this.dirty = true; });
        ref.addEventListener('input', () => { p.text = ref.value; this.dirty = true; });
        item.querySelector('.sched-remove').setAttribute('aria-label', `Remove ${DAY_NAMES[d]} switch ${k + 1}`);
        item.querySelector('.sched-remove').addEventListener('click', () => { this.week[d].splice(k, 1); this.changed(); });
        list.append(item);
      });
      row.append(list, actions);
      box.append(row);
    }
  }

  changed() { this.dirty = true; this.render(); }

  copyDay(from, to) {
    const targets = to === 'weekdays' ? DAYS.slice(0, 5) : to === 'weekend' ? ['sat', 'sun'] : to === 'all' ? DAYS : [to];
    for (const d of targets) if (d !== from) this.week[d] = this.week[from].map((p) => ({ time: p.time, ref: p.ref, text: p.text }));
    $('sched-status').textContent = `${DAY_NAMES[from]} copied: save to keep it.`;
    this.changed();
  }

  // The edited week as API points, or an error naming the day and switch.
  collect() {
    for (const d of DAYS) {
      const seen = new Set();
      for (const [k, p] of this.week[d].entries()) {
        if (p.text !== undefined) {
          const r = this.readTarget(p.text);
          if (r.error) return { error: `${DAY_NAMES[d]}, switch ${k + 1}: ${r.error}` };
          p.ref = r.value;
          delete p.text;
        }
        if (!/^([01]\d|2[0-3]):[0-5]\d$/.test(p.time || '')) return { error: `${DAY_NAMES[d]}, switch ${k + 1}: choose a time.` };
        if (seen.has(p.time)) return { error: `${DAY_NAMES[d]} has two switches at ${p.time}.` };
        seen.add(p.time);
      }
    }
    return { points: fromWeek(this.week) };
  }

  async save() {
    const status = $('sched-status');
    const error = $('sched-error');
    error.textContent = '';
    const r = this.collect();
    if (r.error) { error.textContent = r.error; return; }
    const all = $('sched-all-rooms').checked;
    const rooms = { ...((this.server && this.server.rooms) || {}) };
    const targets = all ? this.getRooms().map((x) => x.id) : [$('sched-room').value];
    for (const id of targets) {
      if (r.points.length) rooms[id] = r.points; else delete rooms[id];
    }
    status.textContent = 'Saving…';
    try {
      this.wroteAt = performance.now();
      const answer = await withToken(() => this.getApi().putSchedule(rooms));
      this.dirty = false;
      this.show(answer);
      status.textContent = `Saved the week for ${all ? 'every room' : this.getRooms().find((x) => x.id === targets[0])?.name}.`;
      this.onSaved();
    } catch (e) {
      status.textContent = '';
      if (e instanceof ApiError) error.textContent = e.message; else throw e;
    }
  }

  // The override now: away (all rooms or a list) or a boost (the same, one room, warmer).
  showOverride() {
    const away = this.server && this.server.away;
    const box = $('away-now');
    $('away-clear').hidden = !away;
    if (!away) { box.textContent = 'No away or boost is set: the week\'s schedule applies.'; return; }
    const names = away.rooms && away.rooms.length
      ? fmt.listWords(away.rooms.map((id) => this.getRooms().find((r) => r.id === id)?.name || id)) : 'every room';
    box.textContent = `${fmt.celsius(away.reference_c)} in ${names} until ${fmt.when(away.until)}; then the schedule again.`;
  }

  houseNow() { return this.getHouseTime() || new Date(); }

  async putOverride(body, what) {
    const error = $('away-error');
    error.textContent = '';
    $('away-status').textContent = 'Saving…';
    try {
      this.wroteAt = performance.now();
      const answer = await withToken(() => this.getApi().putAway(body));
      this.show(answer);
      $('away-status').textContent = what;
      this.onSaved();
    } catch (e) {
      $('away-status').textContent = '';
      if (e instanceof ApiError) error.textContent = e.message; else throw e;
    }
  }

  async saveAway() {
    const error = $('away-error');
    const until = fmt.fromLocalInput($('away-until').value);
    if (!until) { error.textContent = 'Choose the day and time you are back.'; return; }
    if (until <= this.houseNow()) { error.textContent = `Choose a time after the house's clock (${fmt.when(this.houseNow())}).`; return; }
    const r = this.readTarget($('away-temp').value);
    if (r.error) { error.textContent = r.error; return; }
    await this.putOverride({ until: isoUtc(until), reference_c: r.value }, `Away until ${fmt.when(until)}.`);
  }

  async boost() {
    const error = $('away-error');
    const hours = Number($('boost-hours').value);
    const r = this.readTarget($('boost-temp').value);
    if (r.error) { error.textContent = r.error; return; }
    const room = $('boost-room').value;
    const until = new Date(+this.houseNow() + hours * HOUR);
    const body = { until: isoUtc(until), reference_c: r.value };
    if (room) body.rooms = [room];
    await this.putOverride(body, `Boost to ${fmt.celsius(r.value)} until ${fmt.clock(until)}.`);
  }

  async clearAway() {
    $('away-error').textContent = '';
    try {
      this.wroteAt = performance.now();
      const answer = await withToken(() => this.getApi().deleteAway());
      this.show(answer);
      $('away-status').textContent = 'Ended: the schedule applies again.';
      this.onSaved();
    } catch (e) {
      if (e instanceof ApiError) $('away-error').textContent = e.message; else throw e;
    }
  }

  // Fills the away form's defaults once the house's clock is known.
  defaults() {
    if (!$('away-until').value) $('away-until').value = fmt.toLocalInput(new Date(+this.houseNow() + 24 * HOUR));
  }
}
