// Browser test of the dashboard (web-static/) against a running heatmpc server.
//   node tests/browser/dashboard.test.mjs
// Environment: HEATMPC_URL (http://127.0.0.1:PORT), HEATMPC_TOKEN (the server's write
// token), HEATMPC_ARTIFACTS (folder for screenshots, default build/artifacts).
// tests/integration/dashboard_browser.sh starts a real server in demo mode and runs this.
// Every check prints "ok - ..." or "not ok - ..."; the exit status is 1 when any failed.
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const base = process.env.HEATMPC_URL;
const token = process.env.HEATMPC_TOKEN;
const artifacts = path.resolve(process.env.HEATMPC_ARTIFACTS || 'build/artifacts');
const dataTimeoutMs = Number(process.env.HEATMPC_DATA_TIMEOUT_MS || 120000);
if (!base || !token) {
  console.error('HEATMPC_URL and HEATMPC_TOKEN must be set');
  process.exit(2);
}
fs.mkdirSync(artifacts, { recursive: true });

let failures = 0;
function check(ok, what, detail = '') {
  console.log(`${ok ? 'ok' : 'not ok'} - ${what}${detail ? `: ${detail}` : ''}`);
  if (!ok) failures += 1;
  return ok;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function until(fn, timeoutMs, everyMs = 500) {
  const end = Date.now() + timeoutMs;
  let last;
  while (Date.now() < end) {
    last = await fn();
    if (last) return last;
    await sleep(everyMs);
  }
  return last;
}

async function api(method, p, body, withToken = false) {
  const headers = { Accept: 'application/json' };
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  if (withToken) headers.Authorization = `Bearer ${token}`;
  const r = await fetch(`${base}${p}`, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  const text = await r.text();
  let json = null;
  try { json = text ? JSON.parse(text) : null; } catch { json = null; }
  return { status: r.status, json };
}

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'heatmpc-chromium-'));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  viewport: { width: 1280, height: 900 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});

try {
  const page = context.pages()[0] || await context.newPage();
  const consoleErrors = [];
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(`page error: ${e.message}`));
  page.on('response', (r) => { if (r.status() >= 400) consoleErrors.push(`(HTTP ${r.status()} for ${r.request().method()} ${r.url()})`); });
  page.on('requestfailed', (r) => consoleErrors.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));

  const houses = (await api('GET', '/api/v1/houses')).json;
  const house = houses[0].id;
  const hp = `/api/v1/houses/${encodeURIComponent(house)}`;

  await page.goto(`${base}/`, { waitUntil: 'load' });
  check(await until(() => page.evaluate(() => window.heatmpcDashboard?.ready === true), 30000),
    'page loads its modules and the house list');

  // --- charts draw data -----------------------------------------------------------------
  // The demo's simulator needs a little while to post history and for the flex MPC to plan.
  const chartState = () => page.evaluate(() => {
    const out = {};
    for (const [name, c] of Object.entries(window.heatmpcDashboard.charts)) {
      const d = c.plot ? c.plot.data : [];
      const values = d.slice(1).flat().filter((v) => v !== null && v !== undefined);
      let painted = 0;
      const canvas = c.el.querySelector('canvas');
      if (canvas && canvas.width && canvas.height) {
        const px = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
        for (let i = 3; i < px.length; i += 4) if (px[i] !== 0) painted += 1;
      }
      out[name] = { points: d.length ? d[0].length : 0, values: values.length, min: Math.min(...values),
        max: Math.max(...values), painted, note: c.note.textContent };
    }
    return out;
  });
  const required = ['rooms', 'supply', 'planPower', 'planPrice'];
  const charts = await until(async () => {
    await page.evaluate(() => document.querySelector('input[name=window][value="24h"]').click());
    const s = await chartState();
    return required.every((n) => s[n] && s[n].values > 0 && s[n].painted > 200) ? s : null;
  }, dataTimeoutMs, 3000) || await chartState();
  for (const name of required) {
    const c = charts[name] || {};
    check(c.values > 0 && c.painted > 200, `chart '${name}' draws data`,
      `${c.points} times, ${c.values} values, ${c.painted} painted pixels${c.note ? `, note "${c.note}"` : ''}`);
  }
  const rooms = charts.rooms || {};
  check(rooms.min > 5 && rooms.max < 40, 'room chart temperatures are plausible degrees Celsius', `${rooms.min} to ${rooms.max}`);
  for (const name of ['heat', 'grid', 'other']) {
    const c = charts[name] || {};
    // Each chart either draws data or says in words what is missing, never a silent blank.
    check((c.values > 0 && c.painted > 200) || (c.note || '').length > 10, `chart '${name}' draws data or says why not`,
      c.values > 0 ? `${c.values} values` : `note "${c.note}"`);
  }
  const kpiCount = await page.locator('#kpis .kpi').count();
  const kpi = (await api('GET', `${hp}/kpis?from=2000-01-01T00:00:00Z&to=2100-01-01T00:00:00Z`)).json || {};
  check(kpiCount >= Object.keys(kpi).filter((k) => typeof kpi[k] === 'number').length && kpiCount > 0,
    'KPI cards shown for the window', `${kpiCount} cards`);

  check(consoleErrors.length === 0, 'no console errors while loading and drawing', consoleErrors.join(' | '));

  // --- setpoint panel matches GET .../setpoints -----------------------------------------
  // The demo's clock runs fast, so compare the panel with the very response the page got
  // from GET .../setpoints (and check that response against the server's own once more).
  const readPanel = () => page.evaluate(() => {
    const $ = (id) => document.getElementById(id);
    const valves = {};
    for (const tr of document.querySelectorAll('#rooms tbody tr')) valves[tr.dataset.room] = tr.querySelector('.valve').dataset.value;
    return {
      time: $('heatpump').dataset.time, computedAt: $('heatpump').dataset.computedAt,
      on: $('hp-onoff').dataset.value, onText: $('hp-onoff').textContent,
      supply: $('hp-supply').dataset.value, supplyText: $('hp-supply').textContent,
      source: $('sp-source').dataset.value, stale: !$('sp-stale').hidden,
      reasonShown: !$('sp-reason-row').hidden, reason: $('sp-reason').textContent, valves,
    };
  });
  let compared = null;
  for (let attempt = 0; attempt < 5 && !compared; ++attempt) {
    const response = await page.waitForResponse((r) => r.request().method() === 'GET' &&
      new URL(r.url()).pathname === `${hp}/setpoints`, { timeout: 20000 });
    const sp = await response.json();
    const panel = await until(async () => {
      const p = await readPanel();
      return p.time === sp.time && p.computedAt === (sp.computed_at || '') ? p : null;
    }, 3000, 50);
    if (panel) compared = { sp, panel };
  }
  const direct = (await api('GET', `${hp}/setpoints`)).json;
  check(direct && Date.parse(direct.time) >= Date.parse(compared?.sp.time ?? 0),
    'GET .../setpoints from the test agrees with (or is newer than) what the page showed', direct?.time);
  if (check(!!compared, 'setpoint panel shows the setpoints GET .../setpoints returns (same time)')) {
    const { sp, panel } = compared;
    check(panel.on === String(sp.heat_pump_on) && panel.onText === (sp.heat_pump_on ? 'On' : 'Off'),
      'heat pump on/off matches', `${panel.onText} vs ${sp.heat_pump_on}`);
    check(Number(panel.supply) === sp.supply_temperature_c && /°C/.test(panel.supplyText),
      'supply temperature matches', `${panel.supplyText} vs ${sp.supply_temperature_c}`);
    check(panel.source === sp.source, 'setpoint source matches', `${panel.source} vs ${sp.source}`);
    check(panel.stale === !!sp.stale, 'stale flag matches', `${panel.stale} vs ${sp.stale}`);
    check(panel.reasonShown === !!sp.reason && (!sp.reason || panel.reason === sp.reason), 'fallback reason matches',
      `${panel.reason} vs ${sp.reason}`);
    const mismatched = Object.entries(sp.valves_open || {}).filter(([r, open]) => panel.valves[r] !== String(open));
    check(Object.keys(sp.valves_open || {}).length > 0 && mismatched.length === 0, 'every room valve matches',
      mismatched.map(([r]) => r).join(', '));
  }

  // --- changing a reference in the form changes GET .../references ----------------------
  const refsBefore = (await api('GET', `${hp}/references`)).json.rooms;
  const room = Object.keys(refsBefore)[0];
  const wanted = refsBefore[room] === 22.5 ? 21.5 : 22.5;
  const input = page.locator(`#ref-rooms input[data-room="${room}"]`);
  await input.fill(String(wanted));
  await page.click('#ref-form button[type=submit]');
  const dialogOpen = await until(() => page.evaluate(() => document.getElementById('token-dialog').open), 5000, 100);
  check(dialogOpen, 'the first write asks for the token');
  await page.fill('#token-input', token);
  await page.click('#token-ok');
  const changed = await until(async () => (await api('GET', `${hp}/references`)).json.rooms[room] === wanted, 10000);
  check(changed, `form change of room ${room} to ${wanted} °C reaches GET .../references`);
  const stored = await page.evaluate(() => sessionStorage.getItem('heatmpc.token'));
  check(stored === token, 'the token is kept in sessionStorage for the session');
  const answer = await until(() => page.evaluate(() => !document.getElementById('next-table').hidden &&
    document.getElementById('next-status').textContent), 60000, 1000);
  check(!!answer, 'the next setpoints after the change are shown', answer || '');

  // --- a bad value shows the API's message next to the field ----------------------------
  const bad = 99;
  const expected = await api('PUT', `${hp}/references`, { rooms: { [room]: bad } }, true);
  check(expected.status === 422 && expected.json?.error?.message, 'the API refuses 99 °C with 422 and a message',
    `${expected.status} ${JSON.stringify(expected.json)}`);
  await input.fill(String(bad));
  await page.click('#ref-form button[type=submit]');
  check(!(await page.evaluate(() => document.getElementById('token-dialog').open)), 'the second write does not ask for the token again');
  const errorText = await until(async () => (await page.locator(`#ref-rooms .field-error[data-room="${room}"]`).textContent()) || null, 10000, 200);
  check(errorText === expected.json?.error?.message, 'the API\'s message is shown next to the room\'s field',
    `"${errorText}" vs "${expected.json?.error?.message}" (field ${expected.json?.error?.field})`);
  check(await input.getAttribute('aria-invalid') === 'true', 'the field is marked invalid');
  check((await api('GET', `${hp}/references`)).json.rooms[room] === wanted, 'the refused value changed nothing');

  await page.fill('#ref-all', String(bad));
  await page.click('#ref-all-form button[type=submit]');
  const allError = await until(async () => (await page.locator('#ref-all-error').textContent()) || null, 10000, 200);
  check(!!allError && allError.startsWith(expected.json?.error?.message ?? '\u0000'), 'the all-rooms field shows the API\'s message', allError || '');

  const unexpected = consoleErrors.filter((e) => !/status of (401|422)|HTTP (401|422) for PUT [^ ]*\/references\)$/.test(e));
  check(unexpected.length === 0, 'no console errors but the refused writes', unexpected.join(' | '));

  // --- screenshots; the page fits a phone -----------------------------------------------
  await page.fill('#ref-all', '');
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: path.join(artifacts, 'dashboard.png'), fullPage: true });
  await page.setViewportSize({ width: 390, height: 844 });
  await sleep(500);
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  check(overflow <= 1, 'nothing sticks out sideways on a 390 px phone screen', `${overflow} px`);
  await page.screenshot({ path: path.join(artifacts, 'dashboard-phone.png'), fullPage: true });
  console.log(`screenshots in ${artifacts}`);
} catch (e) {
  check(false, 'test ran to the end', e.stack || String(e));
} finally {
  await context.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
console.log(failures ? `${failures} check(s) failed` : 'all checks passed');
process.exit(failures ? 1 : 0);
