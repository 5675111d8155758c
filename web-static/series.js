// History series discovery. The page never assumes a series exists: it reads the names
// the server lists (GET .../history/series) and sorts them into the charts by pattern.
// Anything it does not recognise still appears under "More series".

// GET .../history/series may answer ["a", ...], {"series": ["a", ...]} or the same with
// objects carrying a "name"; all three give a plain list of names.
export function normaliseSeriesListing(listing) {
  let items = listing;
  if (items && !Array.isArray(items)) items = items.series || items.names || [];
  if (!Array.isArray(items)) return [];
  return items
    .map((s) => (typeof s === 'string' ? s : s && (s.name || s.id)))
    .filter((s) => typeof s === 'string' && s.length > 0);
}

// Splits "room_temperature_c.0.1" into {base: "room_temperature_c", room: "0.1"} when the
// suffix is one of the house's rooms; otherwise room is null.
export function splitRoom(name, roomIds) {
  const longestFirst = [...roomIds].sort((a, b) => b.length - a.length);
  for (const id of longestFirst) {
    if (name.length > id.length + 1 && name.endsWith(`.${id}`)) return { base: name.slice(0, -id.length - 1), room: id };
  }
  return { base: name, room: null };
}

const isReference = (b) => /(^|[._])(reference|setpoint_room|room_reference)/.test(b);
const isEstimate = (b) => /(estimate|estimated|_est\b)/.test(b);
const isFloor = (b) => /floor/.test(b);
const isValve = (b) => /valve/.test(b);

// Sorts the listed names into what each chart needs. Every field is a list (maybe empty).
export function classifySeries(names, roomIds) {
  const out = {
    roomMeasured: {}, roomEstimated: {}, roomReference: {}, roomValve: {}, // room id -> name
    supply: [], valveCount: [], heat: [], budget: [], price: [], grid: [], power: [], other: [],
  };
  for (const name of names) {
    const { base, room } = splitRoom(name, roomIds);
    if (room !== null) {
      if (isValve(base)) out.roomValve[room] = name;
      else if (isReference(base)) out.roomReference[room] = name;
      else if (isFloor(base)) out.other.push(name);
      else if (/temperature/.test(base) && isEstimate(base)) out.roomEstimated[room] = name;
      else if (/temperature/.test(base)) out.roomMeasured[room] = name;
      else out.other.push(name);
      continue;
    }
    if (/supply_temperature/.test(base)) out.supply.push(name);
    else if (isValve(base)) out.valveCount.push(name);
    else if (/price/.test(base)) out.price.push(name);
    else if (/grid/.test(base)) out.grid.push(name);
    else if (/^(heat_pump_electric_power_w|electric_power_w|pv_power_w)$/.test(base)) out.power.push(name);
    else if (/(budget|planned|plan_)/.test(base) && /(heat|_w$|kwh)/.test(base)) out.budget.push(name);
    else if (/heat/.test(base) && !/electric/.test(base) && /(_w$|_kwh$)/.test(base)) out.heat.push(name);
    else out.other.push(name);
  }
  return out;
}

// Joins [[iso, value], ...] lists onto one sorted time axis (seconds since the epoch) the
// way uPlot wants them: [xs, ys1, ys2, ...] with null where a series has no point.
export function alignSeries(lists) {
  const parsed = lists.map((points) => {
    const m = new Map();
    for (const p of points || []) {
      const t = Array.isArray(p) ? p[0] : p && p.time;
      const v = Array.isArray(p) ? p[1] : p && p.value;
      const s = Date.parse(t) / 1000;
      if (Number.isFinite(s)) m.set(s, v === null || v === undefined ? null : Number(v));
    }
    return m;
  });
  const xs = [...new Set(parsed.flatMap((m) => [...m.keys()]))].sort((a, b) => a - b);
  return [xs, ...parsed.map((m) => xs.map((x) => (m.has(x) ? m.get(x) : null)))];
}

// Number of open valves at each time of the per-room valve series (value > 0.5 is open).
export function countOpen(lists) {
  const [xs, ...ys] = alignSeries(lists);
  const counts = xs.map((_, i) => {
    let known = 0; let open = 0;
    for (const y of ys) {
      if (y[i] === null || y[i] === undefined) continue;
      known += 1;
      if (y[i] > 0.5) open += 1;
    }
    return known ? open : null;
  });
  return [xs, counts];
}

// The last finite value of [[iso, value], ...], with its time, or null.
export function lastPoint(points) {
  if (!Array.isArray(points)) return null;
  for (let i = points.length - 1; i >= 0; --i) {
    const p = points[i];
    const v = Array.isArray(p) ? p[1] : p && p.value;
    const t = Array.isArray(p) ? p[0] : p && p.time;
    if (typeof v === 'number' && Number.isFinite(v)) return { time: t, value: v };
  }
  return null;
}

// A readable label for a series name: "supply_temperature_c" -> "supply temperature (°C)".
const UNIT_SUFFIXES = [
  ['_dkk_per_kwh', 'DKK/kWh'], ['_w_m2', 'W/m²'], ['_kwh', 'kWh'], ['_dkk', 'DKK'],
  ['_ms', 'ms'], ['_c', '°C'], ['_w', 'W'], ['_k', 'K'], ['_s', 's'],
];
export function seriesLabel(fullName, roomNames = {}) {
  const forecast = fullName.startsWith('forecast.');
  const name = forecast ? fullName.slice('forecast.'.length) : fullName;
  const dot = name.indexOf('.');
  let base = dot >= 0 ? name.slice(0, dot) : name;
  const rest = dot >= 0 ? name.slice(dot + 1) : '';
  let unit = '';
  for (const [suffix, u] of UNIT_SUFFIXES) {
    if (base.endsWith(suffix)) { base = base.slice(0, -suffix.length); unit = u; break; }
  }
  const room = rest ? ` ${roomNames[rest] || rest}` : '';
  return `${forecast ? 'forecast ' : ''}${base.replace(/_/g, ' ')}${room}${unit ? ` (${unit})` : ''}`;
}

// The unit of a series name, for the axis ("" when the name has no unit suffix).
export function seriesUnit(name) {
  const base = name.replace(/^forecast\./, '').split('.')[0];
  for (const [suffix, u] of UNIT_SUFFIXES) if (base.endsWith(suffix)) return u;
  return '';
}
