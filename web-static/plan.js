// The flex MPC's plan (GET .../budget): its label, totals, three charts, and the sentence
// that sets its cost against the planner's own estimate of a thermostat over the same
// hours (`baseline_estimate`, an estimate and said to be one).
import * as fmt from './format.js';
import { kpiCard, figure } from './figures.js';

const $ = (id) => document.getElementById(id);

export const planStep = (b) => (Number.isFinite(b.time_step_s) ? b.time_step_s : 3600);
// Sum over the plan's steps of a power in W, in kWh (or of W × DKK/kWh, in DKK).
const planSum = (b, f) => b.points.reduce((a, p) => a + (Number.isFinite(f(p)) ? f(p) : 0), 0) * planStep(b) / 3.6e6;
// The plan's own figures; summed from its points only when a server does not send them.
function planCost(b) {
  if (Number.isFinite(b.expected_cost_dkk)) return { value: b.expected_cost_dkk, fromPlan: true };
  return { value: planSum(b, (p) => Math.max(0, p.grid_power_w) * p.price_dkk_per_kwh), fromPlan: false };
}
const planEnergy = (b) => (Number.isFinite(b.energy_kwh) ? b.energy_kwh : planSum(b, (p) => p.electric_power_w));

// The plan's lines: each point holds for time_step_s (units as the series catalogue
// spells them, so the charts show them as they show history).
const PLAN_POWER = [
  { field: 'heat_power_w', label: 'Planned heat', unit: 'W', color: '#d62728', width: 2 },
  { field: 'electric_power_w', label: 'Heat pump electricity', unit: 'W', color: '#e8590c' },
  { field: 'pv_power_w', label: 'PV used by the heat pump', unit: 'W', color: '#bcbd22' },
  { field: 'grid_power_w', label: 'From the grid', unit: 'W', color: '#2ca02c', dash: [4, 3] },
  { field: 'heat_pump_on', label: 'Heat pump on', unit: 'on/off', color: '#ff7f0e' },
];
// One message each: when it heats against the price (the on/off as shading), and how
// warm the house will be.
const PLAN_PRICE = [
  { field: 'price_dkk_per_kwh', label: 'Price', unit: 'DKK/kWh', color: '#9467bd', width: 2 },
  { field: 'heat_pump_on', label: 'Heat pump on', unit: 'on/off', color: '#ff7f0e' },
];
const PLAN_TEMPERATURE = [
  { field: 'mean_room_temperature_c', label: 'Predicted mean room temperature', unit: 'C', color: '#1f77b4', held: false, width: 2 },
];

function drawPlan(chart, specs, b, range) {
  const points = b.points;
  const end = new Date(range[1]).toISOString();
  const lines = specs.map((spec) => {
    const held = spec.held ?? true;
    const value = (p) => (typeof p[spec.field] === 'boolean' ? (p[spec.field] ? 1 : 0) : p[spec.field]);
    const list = points.map((p) => [p.time, value(p)]);
    // A held value covers its whole step: the last one ends where the plan ends.
    if (held) list.push([end, value(points[points.length - 1])]);
    return { ...spec, held, points: list };
  });
  chart.update(lines, { range });
}

// Fills the plan section; charts: {planPower, planPrice, planTemperature} (Chart).
export function renderPlan(b, charts) {
  const points = (b && b.points) || [];
  const totals = $('plan-totals');
  totals.textContent = '';
  if (!points.length) {
    $('plan-label').textContent = 'The planner has not made a plan yet.';
    charts.planPower.update([], { note: 'No plan yet.' });
    charts.planPrice.update([], { note: 'No plan yet.' });
    charts.planTemperature.update([], { note: 'No plan yet.' });
    return;
  }
  const dtS = planStep(b);
  const from = Date.parse(points[0].time);
  const to = Date.parse(points[points.length - 1].time) + dtS * 1000;
  const outcome = b.outcome ? `, ${b.outcome === 'optimal' ? 'proven optimal' : fmt.localiseTimes(b.reason || b.outcome)}` : '';
  $('plan-label').textContent = `Made at ${fmt.when(b.planned_at ?? b.computed_at)}, for ${fmt.when(new Date(from))} – ${fmt.when(new Date(to))}.`;
  $('plan-detail').textContent = `${fmt.integer(points.length)} steps of ${fmt.integer(dtS / 60)} min` +
    `${Number.isFinite(b.solve_time_ms) ? `; solved in ${fmt.ms(b.solve_time_ms)}` : ''}${outcome}.`;
  const cost = planCost(b);
  const base = b.baseline_estimate || {};
  const onHours = points.filter((p) => p.heat_pump_on).length * dtS / 3600;
  totals.append(
    kpiCard('Expected cost', fmt.dkk(cost.value), { key: 'expected_cost', title: cost.fromPlan ? 'The plan\'s own figure'
      : 'This server sends no expected cost: grid power bought × price, summed over the plan' }),
    kpiCard('Electricity', fmt.kwh(planEnergy(b)), { key: 'energy', title: 'Heat pump electricity over the plan' }),
    figure('A thermostat would pay (estimate)', base.cost_dkk, (v) => fmt.dkk(v), {
      key: 'baseline_cost', why: 'the server sends no thermostat estimate',
      detail: Number.isFinite(base.energy_kwh) ? `${fmt.kwh(base.energy_kwh)}, the planner's estimate` : '',
      title: base.description || '' }),
    kpiCard('Planned heat', fmt.kwh(planSum(b, (p) => p.heat_power_w)), { key: 'heat', title: 'Sum over the plan\'s hours' }),
    kpiCard('From the grid', fmt.kwh(planSum(b, (p) => Math.max(0, p.grid_power_w))), { key: 'grid', title: 'Sum over the plan\'s hours' }),
    kpiCard('Heat pump on', `${fmt.integer(onHours)} h`, { key: 'on_hours' }),
  );
  // PV the plan leaves for the grid earns the house's export price (docs/prices.md).
  if (Number.isFinite(b.export_income_dkk) && b.export_income_dkk !== 0) {
    totals.append(kpiCard('Solar power sold', fmt.dkk(b.export_income_dkk), {
      key: 'export_income', title: 'PV the heat pump does not use, at the export price of the house\'s tariffs' }));
  }
  const range = [from, to];
  drawPlan(charts.planPower, PLAN_POWER, b, range);
  drawPlan(charts.planPrice, PLAN_PRICE, b, range);
  drawPlan(charts.planTemperature, PLAN_TEMPERATURE, b, range);
}

// What the plan costs against the planner's estimate of a thermostat, in one sentence.
export function planSentence(b) {
  const points = (b && b.points) || [];
  if (!points.length) return 'The planner has not made a plan yet.';
  const cost = planCost(b).value;
  const energy = planEnergy(b);
  const base = b.baseline_estimate || {};
  const text = `The plan for the next ${fmt.integer(points.length * planStep(b) / 3600)} h costs ${fmt.dkk(cost)} ` +
    `for ${fmt.kwh(energy)} of electricity.`;
  if (!Number.isFinite(base.cost_dkk) || !Number.isFinite(base.energy_kwh)) {
    return `${text} The server sends no estimate of what a thermostat would use to compare it with.`;
  }
  const saved = base.cost_dkk - cost;
  const pct = base.cost_dkk > 0 ? ` (${fmt.integer(100 * Math.abs(saved) / base.cost_dkk)} %)` : '';
  const money = saved >= 0 ? `saves about ${fmt.dkk(saved)}${pct}` : `costs about ${fmt.dkk(-saved)}${pct} more`;
  const dE = base.energy_kwh - energy;
  const kwh = Math.abs(dE) < 0.05 ? 'uses as much electricity'
    : `uses ${fmt.kwh(Math.abs(dE))} ${dE > 0 ? 'less' : 'more'} electricity`;
  return `${text} A thermostat would pay about ${fmt.dkk(base.cost_dkk)} for ${fmt.kwh(base.energy_kwh)} over the ` +
    `same hours (the planner's estimate): the plan ${money} and ${kwh}.`;
}
