// The model panel (docs/identification.md): the house's model versions with the active one
// marked, one version's validation (24 h-ahead RMS per room, old against new; per room a
// chart of the measured temperature on the held-out days against the old and the new
// model's predictions) and its parameters (old against new), a button to use a version
// (adopt a fit, or roll back), and the shadow/active mode.
import { withToken, confirmDialog } from './refs.js';
import * as fmt from './format.js';
import { Chart, PALETTE } from './charts.js';

const $ = (id) => document.getElementById(id);

function cell(row, text) {
  const td = document.createElement('td');
  td.textContent = text;
  row.append(td);
  return td;
}

const num = (v, digits = 3) => (typeof v === 'number' && Number.isFinite(v) ? v.toFixed(digits) : '–');
const sci = (v) => (typeof v === 'number' && Number.isFinite(v) ? v.toPrecision(4) : '–');

export class ModelPanel {
  constructor({ getApi, onChanged }) {
    this.getApi = getApi;
    this.onChanged = onChanged;
    this.shown = null; // the version whose detail is open
    this.series = null; // the shown report's holdout_series, and the room names
    this.chart = null;
    $('model-mode-toggle').addEventListener('click', () => this.toggleMode());
    $('model-series-room').addEventListener('change', () => this.drawSeries());
  }

  async refresh() {
    const api = this.getApi();
    if (!api) return;
    let list;
    try {
      list = await api.modelVersions();
    } catch (e) {
      $('model-error').textContent = e.message;
      return;
    }
    this.mode = list.mode;
    // The header says on every screen whether heatmpc switches anything.
    $('mode-badge').hidden = list.mode !== 'shadow';
    $('model-mode').textContent = list.mode === 'shadow' ? 'shadow (advice only)' : 'active';
    $('model-mode-help').textContent = list.mode === 'shadow'
      ? 'The setpoints are advice; the house keeps its own thermostats.'
      : 'The house follows the setpoints.';
    const toggle = $('model-mode-toggle');
    toggle.hidden = false;
    toggle.textContent = list.mode === 'shadow' ? 'Switch to active' : 'Back to shadow';
    const body = $('model-versions').tBodies[0];
    body.textContent = '';
    for (const v of [...list.versions].reverse()) {
      const row = body.insertRow();
      row.dataset.version = v.version;
      cell(row, String(v.version));
      cell(row, v.origin === 'fit' ? 'fit to history' : 'house file');
      // The house's clock (its data), never the server's wall clock.
      cell(row, v.window_from ? `${fmt.day(v.window_from)} – ${fmt.day(v.window_to)}` : "–");
      cell(row, v.origin === 'fit' ? (v.accepted ? 'passed' : 'failed') : '–');
      cell(row, v.active ? 'in use' : '');
      const actions = cell(row, '');
      const show = document.createElement('button');
      show.type = 'button';
      show.className = 'link';
      show.textContent = 'Details';
      show.addEventListener('click', () => this.show(v.version));
      actions.append(show);
      if (!v.active) {
        const use = document.createElement('button');
        use.type = 'button';
        use.className = 'model-use';
        use.textContent = v.version < list.active_version ? 'Roll back to this' : 'Use this version';
        use.addEventListener('click', () => this.activate(v.version));
        actions.append(' ', use);
      }
    }
    if (this.shown === null && list.versions.length > 1) await this.show(list.versions.at(-1).version);
  }

  async show(version) {
    const v = await this.getApi().modelVersion(version);
    this.shown = version;
    $('model-detail').hidden = false;
    $('model-detail-title').textContent = `Version ${v.version}: ${v.description}`;
    const report = v.report || {};
    // The single-zone model's own verdict (docs/identification.md): its values are in the
    // version only when both fits passed.
    const single = report.single_zone || null;
    $('model-reason').textContent = v.origin === 'fit'
      ? `${v.accepted ? 'Passed' : 'Failed'} validation: ${v.reason}` +
        (single ? ` Single-zone model: ${single.reason}.` : '')
      : 'A house file, taken as given.';
    const rooms = $('model-rooms').tBodies[0];
    rooms.textContent = '';
    for (const r of report.rooms || []) {
      const row = rooms.insertRow();
      cell(row, r.room);
      cell(row, num(r.old_rms_k && r.old_rms_k['24h']));
      cell(row, num(r.new_rms_k && r.new_rms_k['24h']));
    }
    if (single && single.fitted) {
      const row = rooms.insertRow();
      cell(row, 'house mean (single-zone)');
      cell(row, num(single.old_rms_k && single.old_rms_k['24h']));
      cell(row, num(single.new_rms_k && single.new_rms_k['24h']));
    }
    // A house-file version has no validation or fit: say so instead of empty tables.
    const noRooms = !rooms.rows.length;
    $('model-rooms').closest('.table-scroll').hidden = noRooms;
    $('model-rooms').closest('.table-scroll').previousElementSibling.hidden = noRooms;
    const names = Object.fromEntries(((v.house && v.house.rooms) || []).map((r) => [r.id, r.name || r.id]));
    this.series = report.holdout_series && Array.isArray(report.holdout_series.rooms) &&
      report.holdout_series.rooms.length ? { ...report.holdout_series, names } : null;
    const select = $('model-series-room');
    const wanted = select.value;
    select.textContent = '';
    for (const r of this.series ? this.series.rooms : []) {
      const option = document.createElement('option');
      option.value = r.room;
      option.textContent = names[r.room] && names[r.room] !== r.room ? `${names[r.room]} (${r.room})` : r.room;
      select.append(option);
    }
    if (this.series && this.series.rooms.some((r) => r.room === wanted)) select.value = wanted;
    this.drawSeries();
    const params = $('model-params').tBodies[0];
    params.textContent = '';
    for (const p of [...(report.parameters || []), ...((single && single.parameters) || [])]) {
      const row = params.insertRow();
      cell(row, p.path);
      cell(row, sci(p.old));
      cell(row, sci(p.new));
      cell(row, sci(p.std_error));
    }
    const noParams = !params.rows.length;
    $('model-params').closest('.table-scroll').hidden = noParams;
    $('model-params').closest('.table-scroll').previousElementSibling.hidden = noParams;
    // Parameters the data could not determine (a floor whose valve hardly opened) were kept.
    const held = Array.isArray(report.held_parameters) ? report.held_parameters : [];
    $('model-held').hidden = held.length === 0;
    $('model-held').textContent = held.length
      ? `Kept as they were, because the data cannot tell (an excitation day opens every valve): ${held.join('; ')}.`
      : '';
  }

  // The selected room's measured temperature on the held-out days against the prior
  // model's and this version's predictions (the report's holdout_series: each a 24 h
  // open-loop run from the filter's estimate at every origin). Hidden for house files and
  // reports made before the series were kept.
  drawSeries() {
    const s = this.series;
    $('model-series').hidden = !s;
    if (!s) return;
    if (!this.chart) this.chart = new Chart('model-holdout', $('model-series-chart'), { height: 240 });
    const room = s.rooms.find((r) => r.room === $('model-series-room').value) || s.rooms[0];
    const start = Date.parse(s.start);
    const step = s.step_s * 1000;
    const points = (values) => (values || []).map((v, k) => [new Date(start + k * step).toISOString(), v]);
    const n = (room.measured_c || []).length;
    const every = s.origin_every_s / 3600;
    this.chart.update([
      { name: 'measured', label: 'Measured', unit: 'C', points: points(room.measured_c), color: '#222222', width: 2 },
      { name: 'old', label: 'Predicted before', unit: 'C', points: points(room.old_c), color: PALETTE[1], dash: [6, 4] },
      { name: 'new', label: 'Predicted with this version', unit: 'C', points: points(room.new_c), color: PALETTE[0] },
    ], {
      range: [start, start + Math.max(1, n - 1) * step],
      note: `Days the fit did not see. Every ${every} h from ${fmt.day(s.start)} each model starts from ` +
        `the filter's estimate of the house and then predicts ${every} h ahead on its own, with the ` +
        'recorded weather and heating: the closer to the measured line, the better the model.',
    });
  }

  async activate(version) {
    $('model-error').textContent = '';
    try {
      const answer = await withToken(() => this.getApi().putActiveVersion(version));
      $('model-status').textContent = `Version ${answer.active_version} is in use. ${(answer.notes || []).join(' ')}`;
    } catch (e) {
      $('model-error').textContent = e.message;
    }
    await this.refresh();
    if (this.onChanged) this.onChanged();
  }

  async toggleMode() {
    $('model-error').textContent = '';
    if (this.mode === 'shadow' && !await confirmDialog('Let heatmpc control the heating?',
      'From the next control step heatmpc switches the heat pump and opens and closes the ' +
      'room valves itself; your thermostats no longer decide. You can switch back to advice ' +
      'only at any time.', 'Yes, let heatmpc control')) {
      $('model-status').textContent = 'Nothing changed: heatmpc still gives advice only.';
      return;
    }
    try {
      const answer = await withToken(() => this.getApi().putMode(this.mode === 'shadow' ? 'active' : 'shadow'));
      $('model-status').textContent = `Mode: ${answer.mode}.`;
    } catch (e) {
      $('model-error').textContent = e.message;
    }
    await this.refresh();
  }
}
