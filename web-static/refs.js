// The reference editor: one field per room and one for all rooms at once, written with
// PUT .../references. The page reads what was typed (a decimal comma or point, whatever
// the locale) and refuses at the field what is not a temperature; the server checks the
// range (shown beside the fields, from the house file) and its message is shown next to
// the field its error.field pointer names. After a change the page watches for the next
// setpoints computed with the new references and shows them.
import { ApiError, getToken, setToken, parsePointer } from './api.js';
import * as fmt from './format.js';

const $ = (id) => document.getElementById(id);

// Asks for the bearer token in a dialog; resolves to the token or null (cancelled).
// purpose: what the token is for, message: why it is asked again (in words).
export function askToken(purpose = 'Changes need the server\'s token.', message = '') {
  const dialog = $('token-dialog');
  const input = $('token-input');
  $('token-purpose').textContent = purpose;
  $('token-error').textContent = message;
  input.value = '';
  return new Promise((resolve) => {
    const done = () => {
      dialog.removeEventListener('close', done);
      const token = dialog.returnValue === 'ok' ? input.value.trim() : '';
      if (token) setToken(token);
      updateTokenButton();
      resolve(token || null);
    };
    dialog.addEventListener('close', done);
    dialog.returnValue = '';
    dialog.showModal();
    input.focus();
  });
}

// Runs a write; asks for the token first when there is none and again when the server
// refuses it (401), then retries. Other errors reach the caller.
export async function withToken(write) {
  let message = '';
  for (let attempt = 0; attempt < 3; ++attempt) {
    if (!getToken()) {
      const token = await askToken('Changes need the server\'s write token.', message);
      if (!token) throw new ApiError(401, 'token_required', 'No token given: nothing was changed.', null);
    }
    try {
      return await write();
    } catch (e) {
      if (!(e instanceof ApiError) || e.status !== 401) throw e;
      setToken('');
      updateTokenButton();
      message = 'The server did not accept that token for changes. A token that only lets you read ' +
        'cannot change settings: use the write token.';
    }
  }
  throw new ApiError(401, 'token_refused', 'The server did not accept the token: nothing was changed.', null);
}

// Asks before a change that acts on the house at once; resolves true when confirmed.
export function confirmDialog(title, text, okLabel) {
  const dialog = $('confirm-dialog');
  $('confirm-title').textContent = title;
  $('confirm-text').textContent = text;
  $('confirm-ok').textContent = okLabel;
  return new Promise((resolve) => {
    const done = () => {
      dialog.removeEventListener('close', done);
      resolve(dialog.returnValue === 'ok');
    };
    dialog.addEventListener('close', done);
    dialog.returnValue = '';
    dialog.showModal();
    $('confirm-cancel').focus();
  });
}

export function updateTokenButton() {
  $('token-button').textContent = getToken() ? 'Forget token' : 'Sign in to change';
}

export class ReferenceEditor {
  constructor({ getApi, getRooms, onSaved, getSetpoints }) {
    this.getApi = getApi;
    this.getRooms = getRooms;
    this.onSaved = onSaved;
    this.getSetpoints = getSetpoints;
    this.shown = {};   // room id -> the text the field shows for the server's reference
    this.inputs = {};  // room id -> <input>
    this.errors = {};  // room id -> <p>
    this.watch = null; // {before, refs} while waiting for the next setpoints
    $('ref-form').addEventListener('submit', (e) => { e.preventDefault(); this.saveChanged(); });
    $('ref-all-form').addEventListener('submit', (e) => { e.preventDefault(); this.saveAll(); });
    $('ref-all').addEventListener('input', () => this.clearError($('ref-all'), $('ref-all-error')));
  }

  // comfort: the house file's "comfort" ({reference_min_c, reference_max_c, band_k}).
  build(comfort) {
    this.comfort = comfort || {};
    const { reference_min_c: min, reference_max_c: max } = this.comfort;
    this.rangeText = Number.isFinite(min) && Number.isFinite(max)
      ? `${fmt.numShort(min, 1)}–${fmt.numShort(max, 1)} °C` : '';
    $('ref-range').textContent = (this.rangeText
      ? `Each room accepts ${this.rangeText} (the house's comfort range). `
      : 'The server checks the range. ') +
      `Decimals with "," or "." (${fmt.num(21.5, 1)}).`;
    const box = $('ref-rooms');
    box.textContent = '';
    this.inputs = {};
    this.errors = {};
    this.shown = {};
    for (const room of this.getRooms()) {
      const field = document.createElement('div');
      field.className = 'field ref-room';
      const id = `ref-${room.id}`;
      field.innerHTML = `<label for="${id}"></label>
        <div class="inline"><input type="text" inputmode="decimal" autocomplete="off" id="${id}"
          aria-describedby="ref-range ${id}-error">
        <span class="unit">°C</span></div><p class="field-error" id="${id}-error" role="alert"></p>`;
      field.querySelector('label').textContent = room.name;
      const input = field.querySelector('input');
      input.dataset.room = room.id;
      input.addEventListener('input', () => { this.markDirty(room.id); this.clearError(input, this.errors[room.id]); });
      this.inputs[room.id] = input;
      this.errors[room.id] = field.querySelector('.field-error');
      this.errors[room.id].dataset.room = room.id;
      box.append(field);
    }
  }

  // A field is changed when its text is not what the page put there: also when cleared.
  isDirty(id) { return this.inputs[id].value.trim() !== (this.shown[id] ?? ''); }
  markDirty(id) { this.inputs[id].classList.toggle('dirty', this.isDirty(id)); }

  // The server's references; fields the reader is editing are left alone.
  show(references) {
    const rooms = (references && references.rooms) || {};
    for (const [id, input] of Object.entries(this.inputs)) {
      const editing = this.isDirty(id) || document.activeElement === input;
      const text = fmt.fieldNumber(rooms[id]);
      if (!editing) { input.value = text; this.shown[id] = text; }
      else if (input.value.trim() === text) { this.shown[id] = text; }
      this.markDirty(id);
    }
    const values = Object.values(rooms).filter(Number.isFinite);
    if (values.length) {
      const same = values.every((v) => v === values[0]);
      $('ref-all').placeholder = same ? fmt.fieldNumber(values[0])
        : `${fmt.fieldNumber(Math.min(...values))}–${fmt.fieldNumber(Math.max(...values))}`;
    }
  }

  clearError(input, p) {
    input.removeAttribute('aria-invalid');
    p.textContent = '';
  }

  clearErrors() {
    for (const [id, input] of Object.entries(this.inputs)) this.clearError(input, this.errors[id]);
    this.clearError($('ref-all'), $('ref-all-error'));
    $('ref-form-error').textContent = '';
  }

  fieldError(input, p, text) {
    p.textContent = text;
    input.setAttribute('aria-invalid', 'true');
  }

  // What was typed as a number, or the words that say why it is not one.
  read(raw) {
    const r = fmt.parseDecimal(raw);
    const range = this.rangeText ? ` between ${this.rangeText}` : '';
    if (r.error === 'empty') return { error: `Empty: type a temperature${range}.` };
    if (r.error) return { error: `"${raw.trim()}" is not a temperature: type a number such as ${fmt.num(21.5, 1)}.` };
    // The house's range is checked here, before anything is sent (the server checks it too).
    const { reference_min_c: min, reference_max_c: max } = this.comfort || {};
    if (Number.isFinite(min) && Number.isFinite(max) && (r.value < min || r.value > max)) {
      return { error: `${fmt.numShort(r.value, 2)} °C is outside the house's range: choose between ` +
        `${fmt.numShort(min, 1)} °C and ${fmt.numShort(max, 1)} °C.` };
    }
    return r;
  }

  async saveChanged() {
    this.clearErrors();
    const status = $('ref-status');
    const rooms = {};
    let bad = null;
    for (const [id, input] of Object.entries(this.inputs)) {
      if (!this.isDirty(id)) continue;
      const r = this.read(input.value);
      if (r.error) {
        this.fieldError(input, this.errors[id], r.error);
        bad = bad || input;
      } else rooms[id] = r.value;
    }
    if (bad) {
      status.textContent = 'Nothing saved: correct the marked fields.';
      bad.focus();
      return;
    }
    if (!Object.keys(rooms).length) {
      status.textContent = 'Type a new temperature in a room\'s field, then save.';
      return;
    }
    await this.put(rooms, false);
  }

  async saveAll() {
    this.clearErrors();
    const input = $('ref-all');
    const r = this.read(input.value);
    if (r.error) {
      this.fieldError(input, $('ref-all-error'), r.error);
      input.focus();
      return;
    }
    const rooms = {};
    for (const room of this.getRooms()) rooms[room.id] = r.value;
    await this.put(rooms, true);
  }

  // Puts an API error next to the field its pointer names (/rooms/<id>), else on the form.
  // A change of all rooms at once sent one value for every room: the server names the
  // first room it checked, but the value is wrong for all of them, so the error belongs
  // to the all-rooms field alone.
  showError(error, fromAll) {
    if (fromAll) {
      this.fieldError($('ref-all'), $('ref-all-error'), error.message);
      $('ref-all').focus();
      return;
    }
    const [top, room] = parsePointer(error.field);
    if (top === 'rooms' && room && this.errors[room]) {
      this.fieldError(this.inputs[room], this.errors[room], error.message);
      this.inputs[room].focus();
    } else {
      $('ref-form-error').textContent = error.message;
    }
  }

  async put(rooms, fromAll) {
    const status = $('ref-status');
    status.textContent = 'Saving…';
    const before = this.getSetpoints();
    try {
      const result = await withToken(() => this.getApi().putReferences(rooms));
      for (const id of Object.keys(rooms)) {
        if (this.inputs[id]) this.inputs[id].value = fmt.fieldNumber(result.rooms?.[id]);
        this.shown[id] = this.inputs[id]?.value ?? '';
      }
      if (fromAll) $('ref-all').value = '';
      this.show(result);
      const n = Object.keys(rooms).length;
      status.textContent = `Saved ${n === 1 ? '1 room' : `${n} rooms`}.`;
      this.watch = { before: before ? before.time : '', refs: result.rooms || {} };
      this.renderNext(this.getSetpoints());
      this.onSaved();
    } catch (e) {
      status.textContent = '';
      if (e instanceof ApiError) this.showError(e, fromAll);
      else throw e;
    }
  }

  // Called with every setpoints refresh: once setpoints of a later control step arrive,
  // shows them next to the references they were computed for.
  renderNext(setpoints) {
    if (!this.watch) return;
    const statusEl = $('next-status');
    const table = $('next-table');
    if (!setpoints || setpoints.time === this.watch.before) {
      statusEl.textContent = 'References saved. Waiting for the next control step on the house\'s clock…';
      table.hidden = true;
      return;
    }
    const on = setpoints.heat_pump_on ? 'on' : 'off';
    statusEl.textContent = `Next setpoints for ${fmt.when(setpoints.time)}: heat pump ${on}, supply ` +
      `${fmt.celsius(setpoints.supply_temperature_c)}, decided by ${fmt.sourceText(setpoints.source)}` +
      `${setpoints.reason ? ` (${fmt.localiseTimes(setpoints.reason)})` : ''}.`;
    const body = table.querySelector('tbody');
    body.textContent = '';
    for (const room of this.getRooms()) {
      const tr = document.createElement('tr');
      const open = setpoints.valves_open ? setpoints.valves_open[room.id] : undefined;
      tr.innerHTML = '<td></td><td></td><td></td>';
      tr.children[0].textContent = room.name;
      tr.children[1].textContent = fmt.celsius(this.watch.refs[room.id]);
      tr.children[2].innerHTML = open === undefined ? '–' : `<span class="valve-badge ${open ? 'open' : 'closed'}">${open ? 'open' : 'closed'}</span>`;
      body.append(tr);
    }
    table.hidden = false;
  }
}
