// History series as the server describes them. GET .../history/series serves the one
// series catalogue (service/series_catalogue.cc): for every name its label in words
// (with the room's name), unit, quantity, room, whether a value holds until the next one
// (`held`) and whether it is a diagnostic (`advanced`). The page takes all of that from
// the catalogue and derives nothing from the shape of a name.

// How a catalogue unit is shown: power in kW everywhere, temperatures in °C; on/off
// series are states (drawn as shaded bands, read as "on"/"off"), counts are integers.
const DISPLAY = {
  C: { unit: '°C', digits: 1 },
  K: { unit: 'K', digits: 2 },
  W: { unit: 'kW', factor: 1e-3, digits: 2 },
  'W/m2': { unit: 'W/m²', digits: 0 },
  'DKK/kWh': { unit: 'DKK/kWh', digits: 2 },
  ms: { unit: 'ms', digits: 1 },
  'on/off': { unit: '', digits: 0, state: true },
  count: { unit: '', digits: 0, integer: true },
};

// {unit, factor, digits, state, integer} for a catalogue unit (unknown units as served).
export function display(unit) {
  return { factor: 1, state: false, integer: false, ...(DISPLAY[unit] || { unit: unit || '', digits: 2 }) };
}

// The catalogue as a Map(name -> entry). A server that lists only names (no
// "catalogue") gets entries that say so: the name as label, no unit.
export function readCatalogue(listing) {
  const entries = new Map();
  const catalogue = listing && Array.isArray(listing.catalogue) ? listing.catalogue : null;
  if (catalogue) {
    for (const e of catalogue) {
      if (!e || typeof e.name !== 'string') continue;
      entries.set(e.name, {
        name: e.name, label: e.label || e.name, unit: e.unit || '', quantity: e.quantity || '',
        room: e.room ?? null, origin: e.origin || '', description: e.description || '',
        held: !!e.held, advanced: !!e.advanced,
        holdS: typeof e.hold_s === 'number' && e.hold_s > 0 ? e.hold_s : null,
      });
    }
  }
  const listed = Array.isArray(listing) ? listing : (listing && listing.series) || [];
  for (const n of listed) {
    const name = typeof n === 'string' ? n : n && n.name;
    if (typeof name === 'string' && !entries.has(name)) {
      entries.set(name, { name, label: name, unit: '', quantity: '', room: null, origin: '', description: '', held: false, advanced: false });
    }
  }
  return entries;
}

// Series values that hold until the next one hold for at most this long (docs/kpis.md:
// "references and prices until the next point (up to two days)").
export const HELD_MAX_S = 2 * 86400;

// Where a series has no value: after the catalogue's hold_s without a new point (the
// server's own rule, which its KPIs use too); from a server without hold_s, for a held
// series after HELD_MAX_S, for any other where a point is missing from its own rhythm
// (two points further apart than 1.5 times the series' median spacing). Returns the
// threshold in seconds.
export function gapThreshold(times, held, holdS = null) {
  if (holdS) return holdS;
  if (held) return HELD_MAX_S;
  const d = [];
  for (let i = 1; i < times.length; ++i) d.push(times[i] - times[i - 1]);
  if (!d.length) return Infinity;
  d.sort((a, b) => a - b);
  return 1.5 * d[Math.floor(d.length / 2)];
}

// [[iso, value], ...] -> sorted {times: [s], values: [v|null]} with factor applied.
function parsePoints(points, factor) {
  const m = new Map();
  for (const p of points || []) {
    const t = Array.isArray(p) ? p[0] : p && p.time;
    const v = Array.isArray(p) ? p[1] : p && p.value;
    const s = Date.parse(t) / 1000;
    if (Number.isFinite(s)) m.set(s, typeof v === 'number' && Number.isFinite(v) ? v * factor : null);
  }
  const times = [...m.keys()].sort((a, b) => a - b);
  return { times, values: times.map((t) => m.get(t)) };
}

// Joins lines onto one time axis the way uPlot wants them, [xs, ys1, ys2, ...]:
// `undefined` where a line simply has no point at another line's time (uPlot joins over
// those), `null` where the line has a gap (uPlot breaks the line there). Each line is
// {points, factor, held, holdS}; returns {data, thresholds}.
export function alignLines(lines) {
  const parsed = lines.map((l) => {
    const { times, values } = parsePoints(l.points, l.factor ?? 1);
    const threshold = gapThreshold(times, l.held, l.holdS);
    const m = new Map();
    for (let i = 0; i < times.length; ++i) {
      m.set(times[i], values[i]);
      const next = times[i + 1];
      if (next !== undefined && next - times[i] > threshold) {
        // The gap starts where the next value was due (held: where this one stops holding).
        m.set(times[i] + (l.holdS || l.held ? threshold : threshold / 1.5), null);
      }
    }
    return { m, threshold };
  });
  const xs = [...new Set(parsed.flatMap((p) => [...p.m.keys()]))].sort((a, b) => a - b);
  const ys = parsed.map((p) => {
    const y = xs.map((x) => (p.m.has(x) ? p.m.get(x) : undefined));
    // uPlot clips a gap between the neighbours of a null: widen each null over the other
    // lines' times next to it, so the gap runs from one point of this line to the next.
    for (let i = 0; i < y.length; ++i) {
      if (y[i] !== null) continue;
      for (let j = i - 1; j >= 0 && y[j] === undefined; --j) y[j] = null;
      for (let j = i + 1; j < y.length && y[j] === undefined; ++j) y[j] = null;
    }
    return y;
  });
  return { data: [xs, ...ys], thresholds: parsed.map((p) => p.threshold) };
}

// The value a line has at index idx of aligned data: its own point there, else the last
// point before it while that one is in force (a held value until the next one; any other
// within the line's gap threshold). null when unknown.
export function valueAt(xs, ys, idx, threshold) {
  for (let i = idx; i >= 0; --i) {
    const v = ys[i];
    if (v === undefined) continue;
    if (v === null) return null;
    return i === idx || xs[idx] - xs[i] <= threshold ? v : null;
  }
  return null;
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
