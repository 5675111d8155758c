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
export const celsius = (v, d = 1) => (Number.isFinite(v) ? `${num(v, d)} °C` : '–');
export const kelvin = (v, d = 2) => (Number.isFinite(v) ? `${num(v, d)} K` : '–');
export const kw = (w, d = 2) => (Number.isFinite(w) ? `${num(w / 1000, d)} kW` : '–');
export const kwh = (v, d = 1) => (Number.isFinite(v) ? `${num(v, d)} kWh` : '–');
export const kh = (v, d = 1) => (Number.isFinite(v) ? `${num(v, d)} K·h` : '–');
export const ms = (v) => (Number.isFinite(v) ? `${num(v, v < 10 ? 1 : 0)} ms` : '–');
const dkkFormat = new Intl.NumberFormat(locale, { style: 'currency', currency: 'DKK' });
export const dkk = (v) => (Number.isFinite(v) ? dkkFormat.format(v) : '–');
export const pricePerKwh = (v) => (Number.isFinite(v) ? `${num(v, 2)} DKK/kWh` : '–');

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

// Tick labels for uPlot's time axis: clock times within a day, dates across days.
export function timeTicks(_u, splits, _axisIdx, _space, incr) {
  return splits.map((s) => (incr >= 86400 ? day(s) : clock(s)));
}
