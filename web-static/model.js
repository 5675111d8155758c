// The model panel (docs/identification.md): the house's model versions with the active one
// marked, one version's validation (24 h-ahead RMS per room, old against new) and its
// parameters (old against new), a button to use a version (adopt a fit, or roll back), and
// the shadow/active mode.
import { withToken } from './refs.js';
import * as fmt from './format.js';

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
    $('model-mode-toggle').addEventListener('click', () => this.toggleMode());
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
    const params = $('model-params').tBodies[0];
    params.textContent = '';
    for (const p of [...(report.parameters || []), ...((single && single.parameters) || [])]) {
      const row = params.insertRow();
      cell(row, p.path);
      cell(row, sci(p.old));
      cell(row, sci(p.new));
      cell(row, sci(p.std_error));
    }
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
    try {
      const answer = await withToken(() => this.getApi().putMode(this.mode === 'shadow' ? 'active' : 'shadow'));
      $('model-status').textContent = `Mode: ${answer.mode}.`;
    } catch (e) {
      $('model-error').textContent = e.message;
    }
    await this.refresh();
  }
}
