// The one way the page draws a chart: a Chart is given lines (label, catalogue unit,
// held or not, points) and makes everything else from them: an axis per unit (power in
// kW, prices labelled, on/off states as shaded bands on their own 0-1 scale, counts as
// integers), steps for held values, gaps where a line has no data, dates on axes that
// span days, hover values that read a held value (an hourly price among 15-minute
// series) as the value in force. uPlot is loaded as the global `uPlot` from /vendor/uplot/.
import { timeTicks, num, integer, when } from './format.js';
import { display, alignLines, valueAt } from './series.js';
import { themeColor } from './theme.js';

export const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf',
  '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22', '#393b79', '#637939'];

// Every chart the page draws, by name, for people poking in the console and for the
// browser tests (which check what reached the plot).
export const registry = {};

export const MISSING_LIBRARY = 'The chart library did not load: the server must serve ' +
  'node_modules/uplot/dist/ at /vendor/uplot/ (scripts/install-deps.sh installs it).';

const STATE_SCALE = 'state';

// Room for the longest tick label (about 7 px a character at the axis font).
const axisSize = (_u, values) => (values && values.length
  ? 14 + 7 * Math.max(...values.map((v) => String(v ?? '').length)) : 50);

function tickValues(unit, digits, integerOnly) {
  return (_u, splits) => splits.map((v) => {
    if (v === null) return '';
    if (integerOnly && !Number.isInteger(v)) return '';
    return `${integerOnly ? integer(v) : num(v, digits)}${unit ? ` ${unit}` : ''}`;
  });
}

export class Chart {
  // name: registry key; el: the element to draw in. readout: (chart, idx) => text; when
  // given, uPlot's legend is replaced by one line of text under the chart (for charts
  // with many lines, like the rooms).
  constructor(name, el, { height = 230, readout = null } = {}) {
    this.name = name;
    this.el = el;
    this.height = height;
    this.readout = readout;
    this.plot = null;
    this.lines = [];      // what is drawn: [{name, label, unit, state, scale, held, threshold, room, role}]
    this.range = null;    // [from_s, to_s] of the x axis
    this.signature = '';
    this.holder = document.createElement('div');
    this.holder.className = 'chart-holder';
    this.readoutEl = document.createElement('p');
    this.readoutEl.className = 'chart-readout';
    this.note = document.createElement('p');
    this.note.className = 'chart-note';
    // The chart in words, for those who do not see it (and anyone reading quickly).
    this.summaryEl = document.createElement('p');
    this.summaryEl.className = 'chart-summary';
    this.holder.setAttribute('role', 'img');
    el.append(this.holder, this.readoutEl, this.note, this.summaryEl);
    this.last = null;
    registry[name] = this;
    this.resizer = new ResizeObserver(() => {
      if (this.plot) this.plot.setSize({ width: this.width(), height: this.plotHeight() });
    });
    this.resizer.observe(el);
  }

  width() { return Math.max(240, Math.floor(this.el.clientWidth)); }
  plotHeight() { return window.innerWidth < 600 ? Math.round(this.height * 0.85) : this.height; }

  // lines: [{name, label, unit (as the catalogue spells it), held, points: [[iso, v]],
  // color, dash, width}]. range: [from, to] Dates for the x axis (the window). note: text
  // under the chart (what is missing, in words).
  update(lines, { range = null, note = '' } = {}) {
    this.last = [lines, { range, note }];
    this.note.textContent = note;
    this.summaryEl.textContent = '';
    if (typeof uPlot === 'undefined') { // the library did not load: say so, draw nothing
      this.el.classList.add('empty');
      this.note.textContent = MISSING_LIBRARY;
      return;
    }
    const shown = lines.map((l) => ({ ...l, ...display(l.unit) }));
    const { data, thresholds } = alignLines(shown);
    const hasPoints = data[0].length > 0 && data.slice(1).some((ys) => ys.some((v) => v !== null && v !== undefined));
    this.el.classList.toggle('empty', !hasPoints);
    if (!hasPoints) {
      if (this.plot) { this.plot.destroy(); this.plot = null; this.signature = ''; }
      this.lines = [];
      this.holder.textContent = '';
      this.readoutEl.textContent = '';
      if (!note) this.note.textContent = 'No data in this window.';
      return;
    }
    this.range = range ? [range[0] / 1000, range[1] / 1000] : null;
    const units = [...new Set(shown.filter((l) => !l.state).map((l) => l.unit))];
    this.lines = shown.map((l, i) => ({
      name: l.name || '', label: l.label, unit: l.unit, state: l.state, integer: l.integer,
      digits: l.digits, held: !!l.held, threshold: thresholds[i],
      scale: l.state ? STATE_SCALE : `u${units.indexOf(l.unit)}`, room: l.room ?? null, role: l.role || '', shared: !!l.shared,
    }));
    const signature = JSON.stringify([units, shown.map((l) => [l.label, l.unit, l.held, l.color, l.dash])]);
    if (this.plot && signature === this.signature) {
      this.plot.setData(data);
    } else {
      if (this.plot) this.plot.destroy();
      this.holder.textContent = '';
      this.signature = signature;
      this.plot = new uPlot(this.options(shown, units), data, this.holder);
    }
    this.summaryEl.textContent = this.describe(data);
    this.holder.setAttribute('aria-label', this.summaryEl.textContent);
  }

  // Redraws with the theme's colours (after a switch between light and dark).
  restyle() {
    this.signature = '';
    if (this.last) this.update(...this.last);
  }

  // One sentence per line: its range and its last value; a state's share of the time on.
  describe(data) {
    const xs = data[0];
    if (!xs.length) return '';
    const parts = this.lines.map((line, i) => {
      const ys = data[i + 1].filter((v) => v !== null && v !== undefined && Number.isFinite(v));
      if (!ys.length) return `${line.label}: no data`;
      if (line.state) return `${line.label}: on ${integer(100 * ys.filter((v) => v > 0.5).length / ys.length)} % of the time`;
      const f = (v) => (line.integer ? integer(v) : `${num(v, line.digits)}${line.unit ? ` ${line.unit}` : ''}`);
      const lo = Math.min(...ys); const hi = Math.max(...ys);
      return `${line.label}: ${lo === hi ? f(lo) : `${f(lo)} to ${f(hi)}`}, last ${f(ys[ys.length - 1])}`;
    });
    return `In words, ${when(xs[0])} – ${when(xs[xs.length - 1])}: ${parts.join('; ')}.`;
  }

  // The text a line reads at index idx of the plot's data ("21.3 °C", "on", "–").
  valueText(lineIdx, idx) {
    if (!this.plot || idx === null || idx === undefined) return '–';
    const line = this.lines[lineIdx];
    const v = valueAt(this.plot.data[0], this.plot.data[lineIdx + 1], idx, line.threshold);
    if (v === null) return '–';
    if (line.state) return v > 0.5 ? 'on' : 'off';
    if (line.integer) return integer(v);
    return `${num(v, line.digits)}${line.unit ? ` ${line.unit}` : ''}`;
  }

  options(shown, units) {
    const scales = { x: { time: true, range: (_u, min, max) => this.range || [min, max] } };
    const ink = themeColor('--chart-ink', '#444'); const grid = themeColor('--chart-grid', '#e6e6e6');
    const axes = [{ values: timeTicks, space: 80, size: 44, stroke: ink, grid: { stroke: grid }, ticks: { stroke: grid } }];
    units.forEach((unit, i) => {
      const key = `u${i}`;
      const line = shown.find((l) => !l.state && l.unit === unit);
      // A scale with comfort bands spans them too, so a band is never cut off.
      const bands = shown.filter((l) => !l.state && l.unit === unit && Number.isFinite(l.bandK));
      if (line.integer) scales[key] = { range: (_u, _min, max) => [0, Math.max(1, Math.ceil(max))] };
      else if (bands.length) {
        scales[key] = {
          auto: true,
          range: (u, min, max) => {
            let lo = min; let hi = max;
            shown.forEach((l, i) => {
              if (!bands.includes(l)) return;
              for (const v of u.data[i + 1]) {
                if (v === null || v === undefined) continue;
                lo = Math.min(lo, v - l.bandK); hi = Math.max(hi, v + l.bandK);
              }
            });
            const pad = Math.max(0.2, 0.05 * (hi - lo));
            return [Math.floor((lo - pad) * 2) / 2, Math.ceil((hi + pad) * 2) / 2];
          },
        };
      } else scales[key] = { auto: true };
      if (i > 1) return; // a third unit: read in the legend, no axis of its own
      // Every axis says what it measures: a long unit as its label, a count (no unit)
      // by the name of its line ("Open valves (setpoint)").
      const long = unit.length > 3;
      const label = long ? unit : (unit === '' ? line.label : '');
      axes.push({
        scale: key, side: i === 0 ? 3 : 1, stroke: ink, size: axisSize, grid: { show: i === 0, stroke: grid }, ticks: { stroke: grid },
        values: tickValues(long ? '' : unit, line.digits, line.integer),
        ...(label ? { label, labelSize: 18, labelFont: '12px system-ui, sans-serif' } : {}),
      });
    });
    if (shown.some((l) => l.state)) {
      scales[STATE_SCALE] = { range: [0, 1] };
      // Alone on a chart, a state gets an axis reading off/on; beside others, only its band.
      if (!units.length) {
        axes.push({ scale: STATE_SCALE, side: 3, size: 50, stroke: ink, splits: () => [0, 1],
          values: (_u, splits) => splits.map((v) => (v >= 0.5 ? 'on' : 'off')) });
      }
    }
    // The legend reads every line at the pointer's time (not the nearest point of each),
    // and says so in its first entry.
    const uSeries = [{ label: 'At the pointer', value: (_u, v) => (v === null || v === undefined ? 'point at the chart' : when(v)) }];
    shown.forEach((l, i) => {
      const s = {
        label: l.label, scale: l.state ? STATE_SCALE : `u${units.indexOf(l.unit)}`, stroke: l.color,
        width: l.width ?? 1.6, spanGaps: false, points: { show: false },
        value: (_u, _v, _si, idx) => this.valueText(i, idx),
      };
      if (l.dash) s.dash = l.dash;
      if (l.held || l.state) s.paths = uPlot.paths.stepped({ align: 1 });
      if (l.state) { s.fill = l.fill || `${l.color}26`; s.width = 0; }
      uSeries.push(s);
    });
    const opts = {
      width: this.width(), height: this.plotHeight(), series: uSeries, scales, axes,
      // Every line reads the hovered time itself (valueText holds a value in force), not
      // uPlot's nearest point of that line, which for an hourly price among 15-minute
      // series is often the next hour's.
      cursor: { points: { size: 5 }, dataIdx: (_u, _seriesIdx, idx) => idx }, legend: { live: true },
    };
    // The comfort band: a line with bandK (a room's target) gets its band, target ± bandK,
    // shaded under the lines in the line's colour.
    const banded = shown.map((l, i) => [l, i]).filter(([l]) => Number.isFinite(l.bandK));
    if (banded.length) {
      opts.hooks = { drawClear: [(u) => this.drawBands(u, banded)] };
    }
    if (this.readout) {
      opts.legend = { show: false };
      const idle = 'Point at the chart to read values.';
      this.readoutEl.textContent = idle;
      opts.hooks = {
        ...(opts.hooks || {}),
        setCursor: [(u) => {
          const idx = u.cursor.idx;
          this.readoutEl.textContent = idx === null || idx === undefined ? idle : this.readout(this, idx);
        }],
      };
    }
    return opts;
  }

  drawBands(u, banded) {
    const ctx = u.ctx;
    const { left, top, width, height } = u.bbox;
    ctx.save();
    ctx.beginPath();
    ctx.rect(left, top, width, height);
    ctx.clip();
    for (const [line, i] of banded) {
      const xs = u.data[0]; const ys = u.data[i + 1];
      const scale = u.series[i + 1].scale;
      ctx.fillStyle = `${line.color}22`;
      for (let k = 0; k < xs.length; ++k) {
        const v = valueAt(xs, ys, k, this.lines[i].threshold);
        if (v === null || v === undefined) continue;
        // A target holds until the next point (a step): each point's band reaches the next.
        const x0 = u.valToPos(xs[k], 'x', true);
        const x1 = u.valToPos(k + 1 < xs.length ? xs[k + 1] : xs[k], 'x', true);
        const yHi = u.valToPos(v + line.bandK, scale, true);
        const yLo = u.valToPos(v - line.bandK, scale, true);
        // Whole pixels: neighbouring steps meet without overlapping (no stripes).
        const left = Math.round(x0);
        ctx.fillRect(left, yHi, Math.round(x1) - left, yLo - yHi);
      }
    }
    ctx.restore();
  }
}
