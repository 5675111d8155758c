// Thin wrapper around uPlot (loaded as the global `uPlot` from /vendor/uplot/): one
// chart per card, resized with its card, rebuilt only when its set of series changes,
// and an honest note in place of the plot when there is nothing to draw.
import { timeTicks, num } from './format.js';

export const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf',
  '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22', '#393b79', '#637939'];

// Every chart the page draws, by name, for people poking in the console and for the
// browser tests (which check the data really reached the plot).
export const registry = {};

export const MISSING_LIBRARY = 'The chart library did not load: the server must serve ' +
  'node_modules/uplot/dist/ at /vendor/uplot/ (scripts/install-deps.sh installs it).';

const stepped = () => uPlot.paths.stepped({ align: 1 });
const bars = () => uPlot.paths.bars({ size: [0.7, 60] });

function unitValues(unit, digits) {
  return (_u, splits) => splits.map((v) => (v === null ? '' : `${num(v, digits)}${unit ? ` ${unit}` : ''}`));
}

export class Chart {
  // name: registry key; el: the element to draw in. axes: {scaleKey: {unit, digits, side,
  // range}}; the first listed scale gets the left axis, the second the right one.
  // readout: (uplot, idx) => text; when given, uPlot's legend is replaced by one line of
  // text under the chart (for charts with many series, like the rooms).
  constructor(name, el, { height = 230, axes = {}, readout = null } = {}) {
    this.name = name;
    this.readout = readout;
    this.readoutEl = document.createElement('p');
    this.readoutEl.className = 'chart-readout';
    this.el = el;
    this.height = height;
    this.axes = axes;
    this.plot = null;
    this.signature = '';
    this.note = document.createElement('p');
    this.note.className = 'chart-note';
    this.holder = document.createElement('div');
    this.holder.className = 'chart-holder';
    el.append(this.holder, this.readoutEl, this.note);
    registry[name] = this;
    this.resizer = new ResizeObserver(() => {
      if (this.plot) this.plot.setSize({ width: this.width(), height: this.plotHeight() });
    });
    this.resizer.observe(el);
  }

  width() { return Math.max(240, Math.floor(this.el.clientWidth)); }
  plotHeight() { return window.innerWidth < 600 ? Math.round(this.height * 0.85) : this.height; }

  // series: [{label, color, scale, dash, kind: 'line'|'step'|'bars'|'band', digits, unit}],
  // data: [xs, ys...] aligned (seconds since the epoch). note: text under the chart.
  update(series, data, note = '') {
    const hasPoints = data.length > 1 && data[0].length > 0 &&
      data.slice(1).some((ys) => ys.some((v) => v !== null && v !== undefined));
    this.note.textContent = note;
    if (typeof uPlot === 'undefined') { // the library did not load: say so, draw nothing
      this.el.classList.add('empty');
      this.note.textContent = MISSING_LIBRARY;
      return;
    }
    this.el.classList.toggle('empty', !hasPoints);
    if (!hasPoints) {
      if (this.plot) { this.plot.destroy(); this.plot = null; this.signature = ''; }
      this.holder.textContent = '';
      if (!note) this.note.textContent = 'No data for this window yet.';
      return;
    }
    const signature = JSON.stringify(series.map((s) => [s.label, s.scale, s.kind, s.color]));
    if (this.plot && signature === this.signature) {
      this.plot.setData(data);
      return;
    }
    if (this.plot) this.plot.destroy();
    this.holder.textContent = '';
    this.signature = signature;
    this.plot = new uPlot(this.options(series), data, this.holder);
  }

  options(series) {
    const scaleKeys = Object.keys(this.axes);
    const scales = { x: { time: true } };
    const axes = [{ values: timeTicks, space: 70, stroke: '#555', grid: { stroke: '#eee' } }];
    scaleKeys.forEach((key, i) => {
      const a = this.axes[key];
      scales[key] = a.range ? { range: a.range } : { auto: true };
      if (a.hidden) return;
      axes.push({
        scale: key, side: i === 0 ? 3 : 1, stroke: '#555', size: 62,
        grid: { show: i === 0, stroke: '#eee' }, values: unitValues(a.label ? '' : a.unit, a.digits ?? 1),
        ...(a.label ? { label: a.label, labelSize: 18, labelFont: '12px system-ui, sans-serif' } : {}),
      });
    });
    const uSeries = [{ value: (_u, v) => (v === null ? '–' : new Date(v * 1000).toLocaleString()) }];
    for (const s of series) {
      const unit = s.unit ?? this.axes[s.scale]?.unit ?? '';
      const digits = s.digits ?? this.axes[s.scale]?.digits ?? 1;
      const u = {
        label: s.label, scale: s.scale, stroke: s.color, width: s.width ?? 1.6,
        spanGaps: s.kind !== 'band', points: { show: false },
        value: s.value || ((_u, v) => (v === null || v === undefined ? '–' : `${num(v, digits)} ${unit}`)),
      };
      if (s.dash) u.dash = s.dash;
      if (s.kind === 'step') u.paths = stepped();
      if (s.kind === 'bars') { u.paths = bars(); u.fill = `${s.color}99`; }
      if (s.kind === 'band') { u.paths = stepped(); u.fill = s.fill || `${s.color}33`; u.width = 0; }
      uSeries.push(u);
    }
    const opts = {
      width: this.width(), height: this.plotHeight(), series: uSeries, scales, axes,
      cursor: { points: { size: 5 } }, legend: { live: true },
    };
    if (this.readout) {
      opts.legend = { show: false };
      this.readoutEl.textContent = 'Point at the chart to read values.';
      opts.hooks = {
        setCursor: [(u) => {
          const idx = u.cursor.idx;
          this.readoutEl.textContent = idx === null || idx === undefined ? 'Point at the chart to read values.' : this.readout(u, idx);
        }],
      };
    }
    return opts;
  }
}
