// The reference editor: one field per room and one for all rooms at once, written with
// PUT .../references. The API validates; its message is shown next to the field its
// error.field pointer names. After a change the page watches for the next setpoints
// computed with the new references and shows them.
import { ApiError, getToken, setToken, parsePointer } from './api.js';
import { celsius, when, num } from './format.js';

const $ = (id) => document.getElementById(id);

// Asks for the bearer token in a dialog; resolves to the token or null (cancelled).
export function askToken(message = '') {
  const dialog = $('token-dialog');
  const input = $('token-input');
  $('token-error').textContent = message;
  input.value = '';
  return new Promise((resolve) => {
    const done = () => {
      dialog.removeEventListener('close', done);
      const token = dialog.returnValue === 'ok' ? input.value.trim() : '';
      if (token) setToken(token);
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
      const token = await askToken(message);
      updateTokenButton();
      if (!token) throw new ApiError(401, 'token_required', 'No token given: nothing was changed.', null);
    }
    try {
      return await write();
    } catch (e) {
      if (!(e instanceof ApiError) || e.status !== 401) throw e;
      setToken('');
      updateTokenButton();
      message = `The server refused the token: ${e.message}`;
    }
  }
  throw new ApiError(401, 'token_refused', message, null);
}

export function updateTokenButton() {
  const b = $('token-button');
  b.textContent = getToken() ? 'Forget token' : 'Sign in to change';
}

export class ReferenceEditor {
  constructor({ getApi, getRooms, onSaved, getSetpoints }) {
    this.getApi = getApi;
    this.getRooms = getRooms;
    this.onSaved = onSaved;
    this.getSetpoints = getSetpoints;
    this.loaded = {}; // room id -> reference the server has
    this.inputs = {}; // room id -> <input>
    this.errors = {}; // room id -> <p>
    this.watch = null; // {before, refs} while waiting for the next setpoints
    $('ref-form').addEventListener('submit', (e) => { e.preventDefault(); this.saveChanged(); });
    $('ref-all-form').addEventListener('submit', (e) => { e.preventDefault(); this.saveAll(); });
  }

  build() {
    const box = $('ref-rooms');
    box.textContent = '';
    this.inputs = {};
    this.errors = {};
    for (const room of this.getRooms()) {
      const field = document.createElement('div');
      field.className = 'field ref-room';
      const id = `ref-${room.id}`;
      field.innerHTML = `<label for="${id}"></label>
        <div class="inline"><input type="number" step="0.5" inputmode="decimal" id="${id}">
        <span class="unit">°C</span></div><p class="field-error" role="alert"></p>`;
      field.querySelector('label').textContent = room.name === room.id ? room.id : `${room.name} (${room.id})`;
      const input = field.querySelector('input');
      input.dataset.room = room.id;
      input.addEventListener('input', () => this.markDirty(room.id));
      this.inputs[room.id] = input;
      this.errors[room.id] = field.querySelector('.field-error');
      this.errors[room.id].dataset.room = room.id;
      box.append(field);
    }
  }

  markDirty(id) {
    const input = this.inputs[id];
    input.classList.toggle('dirty', input.value !== '' && Number(input.value) !== this.loaded[id]);
  }

  // The server's references; fields the reader is editing are left alone.
  show(references) {
    const rooms = (references && references.rooms) || {};
    this.loaded = { ...rooms };
    for (const [id, input] of Object.entries(this.inputs)) {
      if (input.classList.contains('dirty') || document.activeElement === input) continue;
      input.value = Number.isFinite(rooms[id]) ? String(rooms[id]) : '';
    }
    const values = Object.values(rooms).filter(Number.isFinite);
    const allInput = $('ref-all');
    if (values.length && document.activeElement !== allInput && !allInput.value) {
      const same = values.every((v) => v === values[0]);
      allInput.placeholder = same ? String(values[0]) : `${num(Math.min(...values))}–${num(Math.max(...values))}`;
    }
  }

  clearErrors() {
    for (const p of Object.values(this.errors)) p.textContent = '';
    for (const input of Object.values(this.inputs)) input.removeAttribute('aria-invalid');
    $('ref-all').removeAttribute('aria-invalid');
    $('ref-all-error').textContent = '';
    $('ref-form-error').textContent = '';
  }

  // Puts an API error next to the field its pointer names (/rooms/<id>), else on the form.
  showError(error, fromAll) {
    const [top, room] = parsePointer(error.field);
    const text = error.message;
    if (fromAll) {
      $('ref-all-error').textContent = room ? `${text} (${room})` : text;
      $('ref-all').setAttribute('aria-invalid', 'true');
    }
    if (top === 'rooms' && room && this.errors[room]) {
      this.errors[room].textContent = text;
      this.inputs[room].setAttribute('aria-invalid', 'true');
      if (!fromAll) this.inputs[room].focus();
    } else if (!fromAll) {
      $('ref-form-error').textContent = text;
    }
  }

  async saveChanged() {
    this.clearErrors();
    const rooms = {};
    for (const [id, input] of Object.entries(this.inputs)) {
      if (!input.classList.contains('dirty')) continue;
      rooms[id] = input.value === '' ? null : Number(input.value);
    }
    if (!Object.keys(rooms).length) {
      $('ref-status').textContent = 'Nothing changed.';
      return;
    }
    await this.put(rooms, false);
  }

  async saveAll() {
    this.clearErrors();
    const raw = $('ref-all').value;
    if (raw === '') {
      $('ref-all-error').textContent = 'Enter a temperature in °C.';
      return;
    }
    const value = Number(raw);
    const rooms = {};
    for (const room of this.getRooms()) rooms[room.id] = value;
    await this.put(rooms, true);
  }

  async put(rooms, fromAll) {
    const status = $('ref-status');
    status.textContent = 'Saving…';
    const before = this.getSetpoints();
    try {
      const result = await withToken(() => this.getApi().putReferences(rooms));
      for (const id of Object.keys(rooms)) this.inputs[id]?.classList.remove('dirty');
      if (fromAll) $('ref-all').value = '';
      this.show(result);
      status.textContent = `Saved ${Object.keys(rooms).length === 1 ? '1 room' : `${Object.keys(rooms).length} rooms`}.`;
      this.watch = { before: before ? `${before.time}|${before.computed_at}` : '', refs: result.rooms || {} };
      this.renderNext(this.getSetpoints());
      this.onSaved();
    } catch (e) {
      status.textContent = '';
      if (e instanceof ApiError) this.showError(e, fromAll);
      else throw e;
    }
  }

  // Called with every setpoints refresh: once setpoints newer than the change arrive,
  // shows them next to the references they were computed for.
  renderNext(setpoints) {
    if (!this.watch) return;
    const statusEl = $('next-status');
    const table = $('next-table');
    const key = setpoints ? `${setpoints.time}|${setpoints.computed_at}` : '';
    if (!setpoints || key === this.watch.before) {
      statusEl.textContent = 'References saved. Waiting for the next control step on the house\'s clock…';
      table.hidden = true;
      return;
    }
    const on = setpoints.heat_pump_on ? 'on' : 'off';
    statusEl.textContent = `Next setpoints for ${when(setpoints.time)} (computed ${when(setpoints.computed_at)}): ` +
      `heat pump ${on}, supply ${celsius(setpoints.supply_temperature_c)}, decided by ${setpoints.source}` +
      `${setpoints.reason ? ` (${setpoints.reason})` : ''}.`;
    const body = table.querySelector('tbody');
    body.textContent = '';
    for (const room of this.getRooms()) {
      const tr = document.createElement('tr');
      const open = setpoints.valves_open ? setpoints.valves_open[room.id] : undefined;
      tr.innerHTML = '<td></td><td></td><td></td>';
      tr.children[0].textContent = room.name;
      tr.children[1].textContent = celsius(this.watch.refs[room.id]);
      tr.children[2].innerHTML = open === undefined ? '–' : `<span class="valve ${open ? 'open' : 'closed'}">${open ? 'open' : 'closed'}</span>`;
      body.append(tr);
    }
    table.hidden = false;
  }
}
