// Numbers, units and times in the reader's locale and time zone (Intl). The API speaks
// UTC; only what is shown is local.

const locale = undefined; // the browser's preferred locale
const cache = new Map();
function nf(min, max) {
  const key = `${min}:${max}`;
  if (!cache.has(key)) {
    cache.set(key, new Intl.NumberFormat(locale, { minimumFractionDigits: min, maximumFractionDigits: max }));
  }
  return cache.get(key);
}

export const timeZone = Intl.DateTimeFormat().resolvedOptions().timeZone || 'UTC';

export function num(v, digits = 1) {
  return typeof v === 'number' && Number.isFinite(v) ? nf(digits, digits).format(v) : '–';
}
// A number with up to `digits` decimals and no trailing zeros (21 -> "21", 21.5 -> "21.5").
export function numShort(v, digits = 2) {
  return typeof v === 'number' && Number.isFinite(v) ? nf(0, digits).format(v) : '–';
}
// A temperature for a text field: one or two decimals in the reader's locale ("21.5", "21,5").
export const fieldNumber = (v) => (Number.isFinite(v) ? nf(1, 2).format(v) : '');
export const integer = (v) => (Number.isFinite(v) ? nf(0, 0).format(Math.round(v)) : '–');
export const celsius = (v, d = 1) => (Number.isFinite(v) ? `${num(v, d)} °C` : '–');
export const kelvin = (v, d = 2) => (Number.isFinite(v) ? `${num(v, d)} K` : '–');
export const kwh = (v, d = 1) => (Number.isFinite(v) ? `${num(v, d)} kWh` : '–');
export const kh = (v, d = 1) => (Number.isFinite(v) ? `${num(v, d)} K·h` : '–');
export const ms = (v) => (Number.isFinite(v) ? `${num(v, v < 10 ? 1 : 0)} ms` : '–');
const dkkFormat = new Intl.NumberFormat(locale, { style: 'currency', currency: 'DKK' });
export const dkk = (v) => (Number.isFinite(v) ? dkkFormat.format(v) : '–');

const dateTime = new Intl.DateTimeFormat(locale, { dateStyle: 'medium', timeStyle: 'short' });
const timeOnly = new Intl.DateTimeFormat(locale, { hour: 'numeric', minute: '2-digit' });
const dayOnly = new Intl.DateTimeFormat(locale, { weekday: 'short', day: 'numeric', month: 'short' });

function toDate(t) {
  if (t instanceof Date) return t;
  if (typeof t === 'number') return new Date(t * 1000);
  return new Date(t);
}
export function when(t) {
  if (t === null || t === undefined || t === '') return '–';
  const d = toDate(t);
  return Number.isNaN(d.getTime()) ? String(t) : dateTime.format(d);
}
export const clock = (t) => timeOnly.format(toDate(t));
export const day = (t) => dayOnly.format(toDate(t));

// A value for <input type="datetime-local"> (local wall time, minutes) and back to a Date.
export function toLocalInput(date) {
  const p = (n) => String(n).padStart(2, '0');
  return `${date.getFullYear()}-${p(date.getMonth() + 1)}-${p(date.getDate())}T${p(date.getHours())}:${p(date.getMinutes())}`;
}
export function fromLocalInput(value) {
  const d = new Date(value); // "YYYY-MM-DDTHH:MM" without offset is local time
  return Number.isNaN(d.getTime()) ? null : d;
}

// Tick labels for uPlot's time axis: clock times when the axis lies within one day;
// across days every label carries its date ("Mon 4 Jan" and, below it, the time when
// ticks fall inside a day), so days can be told apart.
export function timeTicks(u, splits, _axisIdx, _space, incr) {
  const { min, max } = u.scales.x;
  const oneDay = Number.isFinite(min) && Number.isFinite(max) && day(min) === day(max);
  if (oneDay) return splits.map((s) => clock(s));
  return splits.map((s) => (incr >= 86400 ? day(s) : `${day(s)}\n${clock(s)}`));
}

// ISO-8601 UTC times inside a text from the server ("it runs again from
// 2021-01-05T03:00:00Z") as local date and time.
export function localiseTimes(text) {
  if (typeof text !== 'string') return text;
  return text.replace(/\b\d{4}-\d{2}-\d{2}T\d{2}:\d{2}(:\d{2})?(\.\d+)?Z\b/g, (iso) => when(iso));
}

// A temperature as typed: digits with one decimal separator, "." or "," whatever the
// locale (a temperature never has thousands), an optional sign and "°C" after it.
// Returns {value}, or {error: 'empty' | 'not_a_number'}.
export function parseDecimal(text) {
  const t = String(text ?? '').trim().replace(/\s*°?\s*C?$/i, '');
  if (t === '') return { error: 'empty' };
  if (!/^[+-]?(\d+([.,]\d*)?|[.,]\d+)$/.test(t)) return { error: 'not_a_number' };
  const v = Number(t.replace(',', '.'));
  return Number.isFinite(v) ? { value: v } : { error: 'not_a_number' };
}

// "a", "a and b", "a, b and c".
export function listWords(items) {
  if (items.length < 2) return items.join('');
  return `${items.slice(0, -1).join(', ')} and ${items[items.length - 1]}`;
}

// Who decided the setpoints, in words (docs/api.md: setpoints "source").
const SOURCE_TEXT = {
  comfort_mpc: 'heatmpc, room by room', flex_off: 'heatmpc\'s plan: heat pump off', fallback: 'a simple thermostat rule',
  initial: 'nothing computed yet', excitation: 'a test day (the valves open in turn)',
};
export const sourceText = (source) => SOURCE_TEXT[source] || source || '–';
