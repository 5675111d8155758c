// Money: what heating cost day by day (yesterday, this week, this month) as bars, each
// from GET .../kpis over that day in the house's local time (cost_dkk: grid electricity
// at the price in force, docs/kpis.md), against what a thermostat would have cost that day
// (the KPIs' thermostat_estimate: the house file's steady heat loss at the heating curve's
// COP, at the same prices; docs/kpis.md, "The thermostat estimate"). A house whose KPIs
// have no estimate (no outdoor temperature, measured or forecast) is compared with what
// the same grid electricity would have cost at the day's average price (GET .../history
// of the price) instead, and the page says which. Completed days are asked for once and
// kept; today's figure is asked again at most once a minute.
import * as fmt from './format.js';
import { isoUtc } from './api.js';
import { themeColor } from './theme.js';

const $ = (id) => document.getElementById(id);
const DAY = 86400 * 1000;
const PRICE = 'forecast.price_dkk_per_kwh';

const startOfDay = (d) => new Date(d.getFullYear(), d.getMonth(), d.getDate());
const addDays = (d, n) => new Date(d.getFullYear(), d.getMonth(), d.getDate() + n);

// [{from, to}] of the period's days, local midnight to midnight, today cut at `now`.
export function periodDays(kind, now) {
  const today = startOfDay(now);
  let first;
  if (kind === 'yesterday') return [{ from: addDays(today, -1), to: today }];
  if (kind === 'month') first = new Date(today.getFullYear(), today.getMonth(), 1);
  else first = addDays(today, -((today.getDay() + 6) % 7)); // this week's Monday
  const days = [];
  for (let d = first; d <= today; d = addDays(d, 1)) {
    const end = addDays(d, 1);
    days.push({ from: d, to: end > now ? now : end });
  }
  return days.filter((d) => d.to > d.from);
}

// The time-weighted mean of a held price series over [from, to) (null without prices).
export function meanPrice(points, from, to) {
  const a = +from; const b = +to;
  let sum = 0; let covered = 0;
  for (let i = 0; i < points.length; ++i) {
    const t0 = Date.parse(points[i][0]);
    const t1 = i + 1 < points.length ? Date.parse(points[i + 1][0]) : t0 + 3600 * 1000;
    const lo = Math.max(a, t0); const hi = Math.min(b, t1);
    if (hi > lo && Number.isFinite(points[i][1])) { sum += points[i][1] * (hi - lo); covered += hi - lo; }
  }
  return covered > 0 ? sum / covered : null;
}

export class MoneyView {
  constructor({ getApi, getHouseTime, getMode = () => undefined }) {
    this.getApi = getApi;
    this.getHouseTime = getHouseTime;
    this.getMode = getMode; // 'shadow': the house's own thermostats heat, heatmpc advises
    this.kind = 'week';
    this.cache = new Map(); // completed day's from (ISO) -> kpis
    this.todayAt = 0;       // when today's figure was last asked for (wall clock)
    this.days = [];
    this.plot = null;
    this.api = null;
    this.request = 0;
    // The bars follow the card's width (a phone turned, a window resized).
    new ResizeObserver(() => {
      const el = $('money-chart');
      if (this.plot) this.plot.setSize({ width: Math.max(240, el.clientWidth), height: this.plot.height });
    }).observe($('money-chart'));
    for (const input of document.querySelectorAll('input[name=money-period]')) {
      input.addEventListener('change', () => { this.kind = input.value; this.refresh(); });
    }
  }

  async refresh() {
    const api = this.getApi();
    const now = this.getHouseTime();
    if (!api || !now) return;
    if (api !== this.api) { this.cache.clear(); this.api = api; this.priceKey = ''; }
    const days = periodDays(this.kind, now);
    const from = days[0].from; const to = days[days.length - 1].to;
    const todayDue = Date.now() - this.todayAt > 60000;
    const wanted = days.filter((d) => !this.cache.has(isoUtc(d.from)) || (+d.to === +now && todayDue));
    const priceKey = `${isoUtc(from)}|${days.length}`;
    const askPrice = priceKey !== this.priceKey || wanted.length > 0;
    if (!wanted.length && !askPrice) return;
    // A period chosen while an answer is on its way: only the newest request is drawn.
    const request = ++this.request;
    let answers; let prices;
    try {
      [answers, prices] = await Promise.all([
        Promise.all(wanted.map((d) => api.kpis(d.from, d.to))),
        askPrice ? api.history([PRICE], from, to) : Promise.resolve(null),
      ]);
    } catch (e) {
      $('money-summary').textContent = `The daily figures could not be read: ${e.message}`;
      return;
    }
    if (api !== this.getApi()) return;
    if (request !== this.request) {
      wanted.forEach((d, i) => { if (+d.to !== +now) this.cache.set(isoUtc(d.from), { kpis: answers[i], complete: true }); });
      return;
    }
    wanted.forEach((d, i) => {
      // A day still running is asked again later; a finished one is kept.
      if (+d.to === +now) this.todayAt = Date.now();
      this.cache.set(isoUtc(d.from), { kpis: answers[i], complete: +d.to !== +now });
    });
    if (prices) { this.prices = (prices.series && prices.series[PRICE]) || []; this.priceKey = priceKey; }
    this.days = days.map((d) => {
      const k = (this.cache.get(isoUtc(d.from)) || {}).kpis || {};
      const mean = meanPrice(this.prices || [], d.from, d.to);
      const grid = k.grid_energy_kwh;
      const t = k.thermostat_estimate;
      return {
        from: d.from, to: d.to, partial: d.to - d.from < DAY - 3600 * 1000, running: +d.to === +now,
        cost: Number.isFinite(k.cost_dkk) ? k.cost_dkk : null,
        energy: Number.isFinite(k.energy_kwh) ? k.energy_kwh : null,
        flat: Number.isFinite(grid) && mean !== null ? grid * mean : null,
        // The thermostat's estimate and the cost of the same hours (a day whose weather is
        // known only in part is compared over those hours).
        thermostat: t && Number.isFinite(t.cost_dkk) ? t.cost_dkk : null,
        paidSameHours: t && Number.isFinite(t.cost_same_hours_dkk) ? t.cost_same_hours_dkk : null,
        exportIncome: Number.isFinite(k.export_income_dkk) ? k.export_income_dkk : null,
      };
    });
    this.render();
  }

  render() {
    if (!this.days.length) return;
    const known = this.days.filter((d) => d.cost !== null);
    const summary = $('money-summary');
    const label = { yesterday: 'Yesterday', week: 'This week', month: 'This month' }[this.kind];
    if (!known.length) {
      summary.textContent = `${label}: no electricity figures yet.`;
    } else {
      const cost = known.reduce((a, d) => a + d.cost, 0);
      const energy = known.reduce((a, d) => a + (d.energy || 0), 0);
      const flatDays = known.filter((d) => d.flat !== null);
      const flat = flatDays.reduce((a, d) => a + d.flat, 0);
      const paidFlat = flatDays.reduce((a, d) => a + d.cost, 0);
      const saved = flat - paidFlat;
      // Finished days only where there are any: a day still running has bought its heat for
      // the evening already (the plan stores heat in cheap hours) and would read as dear.
      const withEstimate = known.filter((d) => d.thermostat !== null);
      const finished = withEstimate.filter((d) => !d.running);
      const estimated = finished.length ? finished : withEstimate;
      const thermostat = estimated.reduce((a, d) => a + d.thermostat, 0);
      const paidEstimated = estimated.reduce((a, d) => a + d.paidSameHours, 0);
      let text = `${label}: heating cost ${fmt.dkk(cost)} for ${fmt.kwh(energy)} of electricity` +
        `${known.length > 1 ? ` over ${fmt.integer(known.length)} days` : ''}.`;
      if (estimated.length) {
        const diff = thermostat - paidEstimated;
        // Which days the comparison covers, when not every day of the period.
        let some = '';
        if (estimated === finished && finished.length < withEstimate.length) {
          some = finished.length === 1 ? ' on the finished day' : ` on the ${fmt.integer(finished.length)} finished days`;
        } else if (estimated.length < known.length) {
          some = ` on the ${fmt.integer(estimated.length)} days with weather data`;
        }
        if (this.getMode() === 'shadow') {
          // Advice only: a house in shadow mode heats on its own thermostats, so what was
          // paid is theirs and the difference is the estimate's error, not a saving.
          const off = paidEstimated > 0.01
            ? `, ${fmt.integer(100 * Math.abs(thermostat - paidEstimated) / paidEstimated)} % ${thermostat >= paidEstimated ? 'above' : 'below'} what was paid`
            : '';
          text += ` heatmpc gives advice only, so this is no saving of heatmpc's: the estimate of a thermostat was about ${fmt.dkk(thermostat)}${some}${off}.`;
        } else {
          text += diff >= 0
            ? ` A thermostat would have cost about ${fmt.dkk(thermostat)}${some}: heatmpc saved about ${fmt.dkk(diff)}.`
            : ` A thermostat would have cost about ${fmt.dkk(thermostat)}${some}: heatmpc cost ${fmt.dkk(-diff)} more.`;
        }
      } else if (flatDays.length) {
        text += saved >= 0
          ? ` At each day's average price it would have cost ${fmt.dkk(flat)}: heating at cheaper hours saved ${fmt.dkk(saved)}.`
          : ` At each day's average price it would have cost ${fmt.dkk(flat)}: ${fmt.dkk(-saved)} more was paid by heating at dearer hours.`;
      }
      // PV sold apart from what heating cost (a house with an export rule, docs/prices.md).
      const sold = known.filter((d) => d.exportIncome !== null);
      if (sold.length) text += ` Solar power sent to the grid earned ${fmt.dkk(sold.reduce((a, d) => a + d.exportIncome, 0))}.`;
      summary.textContent = text;
    }
    this.draw();
  }

  redraw() { if (this.plot) { this.plot.destroy(); this.plot = null; } this.draw(); }

  draw() {
    const el = $('money-chart');
    if (typeof uPlot === 'undefined' || !this.days.length) return;
    const xs = this.days.map((d) => (+d.from + DAY / 2) / 1000);
    // The outlined bar: the thermostat estimate where the days have one, else the flat price.
    this.compared = this.days.some((d) => d.thermostat !== null) ? 'thermostat' : 'flat';
    const other = this.days.map((d) => (this.compared === 'thermostat' ? d.thermostat : d.flat));
    const data = [xs, other, this.days.map((d) => d.cost)];
    const note = $('money-note');
    if (note) note.dataset.compared = this.compared;
    if (this.plot) this.plot.destroy();
    el.textContent = '';
    const ink = themeColor('--chart-ink', '#444'); const grid = themeColor('--chart-grid', '#e6e6e6');
    const bar = themeColor('--money-bar', '#0b6bcb'); const flat = themeColor('--money-flat', '#667085');
    const dayTicks = (_u, splits) => splits.map((s) => fmt.day(s));
    const pad = DAY / 2000;
    this.plot = new uPlot({
      width: Math.max(240, el.clientWidth), height: window.innerWidth < 600 ? 200 : 230,
      scales: { x: { time: true, range: [xs[0] - pad, xs[xs.length - 1] + pad] }, y: { range: (_u, _min, max) => [0, Math.max(1, max * 1.15)] } },
      axes: [
        { stroke: ink, grid: { show: false }, ticks: { stroke: grid }, values: dayTicks, space: 60, splits: () => xs },
        { stroke: ink, grid: { stroke: grid }, ticks: { stroke: grid }, label: 'kr per day', labelSize: 18, size: 56,
          values: (_u, splits) => splits.map((v) => fmt.num(v, v < 10 ? 1 : 0)) },
      ],
      series: [
        { value: (_u, v) => (v === null ? '–' : fmt.day(v)) },
        { label: this.compared === 'thermostat' ? 'A thermostat (estimate)' : 'At the day\'s average price',
          stroke: flat, width: 2, fill: 'transparent',
          paths: uPlot.paths.bars({ size: [0.75, 90] }), points: { show: false }, value: (_u, v) => fmt.dkk(v) },
        { label: 'Paid', stroke: bar, fill: bar, width: 0, paths: uPlot.paths.bars({ size: [0.5, 60] }),
          points: { show: false }, value: (_u, v) => fmt.dkk(v) },
      ],
      legend: { live: true },
    }, data, el);
  }
}
