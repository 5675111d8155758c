// Browser test of the dashboard (web-static/) against a running heatmpc server, as a
// homeowner uses it (issue 17): at desktop (1400x1000) and phone (390x844) size.
//   node tests/browser/dashboard.test.mjs
// Environment: HEATMPC_URL (http://127.0.0.1:PORT, a `serve --demo` server),
// HEATMPC_TOKEN (its write token), HEATMPC_READ_URL and HEATMPC_READ_TOKEN (optional: a
// second server started with --read-token-file, for the read-token checks),
// HEATMPC_ARTIFACTS (folder for screenshots, default build/artifacts).
// tests/integration/dashboard_browser.sh starts the servers and runs this.
// Every check prints "ok - ..." or "not ok - ..."; the exit status is 1 when any failed.
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import path from 'node:path';

const base = process.env.HEATMPC_URL;
const token = process.env.HEATMPC_TOKEN;
const readBase = process.env.HEATMPC_READ_URL || '';
const readToken = process.env.HEATMPC_READ_TOKEN || '';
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

async function api(method, p, body, withToken = false, server = base, bearer = token) {
  const headers = { Accept: 'application/json' };
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  if (withToken) headers.Authorization = `Bearer ${bearer}`;
  const r = await fetch(`${server}${p}`, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  const text = await r.text();
  let json = null;
  try { json = text ? JSON.parse(text) : null; } catch { json = null; }
  return { status: r.status, json };
}

// The value in force at time t (s) of [[iso, v], ...]: the last point at or before t.
function inForce(points, t) {
  let v = null;
  for (const [iso, y] of points) if (Date.parse(iso) / 1000 <= t) v = y; else break;
  return v;
}
const firstNumber = (text) => {
  const m = /-?\d+(?:[.,]\d+)?/.exec(text || '');
  return m ? Number(m[0].replace(',', '.')) : NaN;
};

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});

// A page in a fresh context (own sessionStorage) that records what went wrong.
async function openPage(url, { locale = 'en-US', width = 1400, height = 1000, colorScheme = 'light' } = {}) {
  const context = await browser.newContext({ locale, timezoneId: 'Europe/Copenhagen', viewport: { width, height }, colorScheme });
  const page = await context.newPage();
  page.setDefaultTimeout(10000);
  const problems = []; const requests = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(m.text()); });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('response', (r) => { if (r.status() >= 400) problems.push(`(HTTP ${r.status()} for ${r.request().method()} ${r.url()})`); });
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
  page.on('request', (r) => requests.push({ method: r.method(), url: r.url(), auth: r.headers().authorization || '' }));
  await page.goto(url, { waitUntil: 'load' });
  return { context, page, problems, requests };
}

// Points the mouse at a fraction of a chart's width and returns what a person reads
// there: the time, uPlot's legend values by label and the one-line readout (and, with
// `series`, that history series as the page has it at that moment).
async function hover(page, chart, fraction, series = null) {
  const over = page.locator(`#${chart} .u-over`).first();
  await over.scrollIntoViewIfNeeded();
  const box = await over.boundingBox();
  await page.mouse.move(box.x + fraction * box.width, box.y + box.height / 2);
  await sleep(80);
  return page.evaluate(([id, name]) => {
    const c = Object.values(window.heatmpcDashboard.charts).find((x) => x.el.id === id);
    const idx = c.plot.cursor.idx;
    const legend = {};
    for (const row of c.el.querySelectorAll('.u-legend .u-series')) {
      const label = row.querySelector('.u-label')?.textContent;
      if (label) legend[label] = row.querySelector('.u-value')?.textContent;
    }
    return { idx, t: idx === null ? null : c.plot.data[0][idx], legend, readout: c.readoutEl.textContent,
      points: name ? window.heatmpcDashboard.app.history?.[name] || [] : null };
  }, [chart, series]);
}

const chartState = (page) => page.evaluate(() => {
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
      max: Math.max(...values), painted, note: c.note.textContent, lines: c.lines || [],
      xs: c.plot ? [c.plot.scales.x.min, c.plot.scales.x.max] : null,
      scales: c.plot ? Object.fromEntries(Object.entries(c.plot.scales).map(([k, s]) => [k, [s.min, s.max]])) : {},
      ticks: c.plot ? c.plot.axes.map((a) => ({ scale: a.scale, values: a._values, splits: a._splits })) : [] };
  }
  return out;
});

const selectWindow = (page, kind) => page.evaluate((k) => document.querySelector(`input[name=window][value="${k}"]`).click(), kind);
// The text of an element, '' when the page has no such element.
const text = (page, selector) => page.locator(selector).first().textContent({ timeout: 2000 }).catch(() => '');
// A step of the test that needs an element the page might lack: a failed check, not the
// end of the run.
async function act(what, action) {
  try { await action(); return true; } catch (e) { check(false, what, e.message.split('\n')[0]); return false; }
}
// Waits for the window's next refresh after an action.
async function windowRefreshed(page, action) {
  const before = await page.evaluate(() => window.heatmpcDashboard.refreshed.window || 0);
  if (!await act('the page has the control the test uses', action)) return false;
  return until(() => page.evaluate((b) => (window.heatmpcDashboard.refreshed.window || 0) > b, before), 20000, 100);
}


// WCAG 2 contrast of every visible element matching the selectors against the first
// opaque background behind it (relative luminance, (L1 + 0.05) / (L2 + 0.05)). A sample
// of every badge variant is put in a card first, so that each is measured whatever the
// house's state is, then removed.
const BADGE_SAMPLES = ['status-badge status-cold', 'status-badge status-warm', 'status-badge status-ok',
  'status-badge status-unknown', 'valve-badge open', 'valve-badge closed', 'badge source-comfort_mpc',
  'badge source-flex_off', 'badge source-fallback', 'badge source-initial', 'badge stale', 'badge'];
const contrastReport = (page) => page.evaluate((samples) => {
  const box = document.createElement('div');
  box.className = 'card contrast-samples';
  for (const cls of samples) {
    const span = document.createElement('span');
    span.className = cls;
    span.textContent = 'sample';
    box.append(span, ' ');
  }
  document.querySelector('main').append(box);
  const parse = (c) => {
    const m = /rgba?\(([^)]+)\)/.exec(c);
    if (!m) return null;
    const p = m[1].split(/[\s,/]+/).filter(Boolean).map(Number);
    return { r: p[0], g: p[1], b: p[2], a: p.length > 3 ? p[3] : 1 };
  };
  const lum = ({ r, g, b }) => {
    const f = (v) => { const x = v / 255; return x <= 0.03928 ? x / 12.92 : ((x + 0.055) / 1.055) ** 2.4; };
    return 0.2126 * f(r) + 0.7152 * f(g) + 0.0722 * f(b);
  };
  const bg = (el) => {
    for (let e = el; e; e = e.parentElement) {
      const c = parse(getComputedStyle(e).backgroundColor);
      if (c && c.a > 0.5) return c;
    }
    return parse(getComputedStyle(document.documentElement).backgroundColor) || { r: 255, g: 255, b: 255 };
  };
  const out = [];
  const selectors = ['.status-badge', '.valve-badge', '.badge', '.mode-badge', '.tile-heat', '.tile-target', '.muted',
    '.kpi-label', '.chart-summary', 'button', '.segmented label'];
  for (const el of document.querySelectorAll(selectors.join(','))) {
    if (!el.offsetParent || !el.textContent.trim()) continue;
    const L1 = lum(parse(getComputedStyle(el).color)); const L2 = lum(bg(el));
    out.push({ what: `${el.className || el.tagName.toLowerCase()} "${el.textContent.trim().slice(0, 18)}"`,
      ratio: (Math.max(L1, L2) + 0.05) / (Math.min(L1, L2) + 0.05) });
  }
  box.remove();
  return out;
}, BADGE_SAMPLES);

// The page's background luminance (0 black .. 1 white).
const backgroundLuminance = (page) => page.evaluate(() => {
  for (const el of [document.body, document.documentElement]) {
    const m = /rgba?\(([^)]+)\)/.exec(getComputedStyle(el).backgroundColor);
    const [r, g, b, a = 1] = m ? m[1].split(/[\s,/]+/).filter(Boolean).map(Number) : [0, 0, 0, 0];
    if (a > 0.5) return (0.2126 * r + 0.7152 * g + 0.0722 * b) / 255;
  }
  return 1; // nothing painted: the browser's white
});

let mainContext = null;
try {
  const houses = (await api('GET', '/api/v1/houses')).json;
  const house = houses[0].id;
  const hp = `/api/v1/houses/${encodeURIComponent(house)}`;
  const houseFile = (await api('GET', hp)).json;
  const roomNames = Object.fromEntries(houseFile.rooms.map((r) => [r.id, r.name]));
  const roomIds = houseFile.rooms.map((r) => r.id);
  const catalogue = (await api('GET', `${hp}/history/series`)).json.catalogue;
  const catalogueBy = Object.fromEntries(catalogue.map((e) => [e.name, e]));

  const { context, page, problems, requests } = await openPage(`${base}/`);
  mainContext = context;
  check(await until(() => page.evaluate(() => window.heatmpcDashboard?.ready === true), 30000),
    'page loads its modules and the house list');
  // Everything the first load asked for (the polls start after "ready").
  const loadRequests = requests.slice();

  // --- charts draw data -----------------------------------------------------------------
  // The demo's simulator needs a little while to post history and for the flex MPC to plan.
  const required = ['rooms', 'supply', 'heat', 'grid', 'price', 'planPower', 'planPrice', 'planTemperature'];
  const charts = await until(async () => {
    await selectWindow(page, '24h');
    const s = await chartState(page);
    // Enough of a day for gaps and hourly prices to show (15 h of 15-minute points).
    return required.every((n) => s[n] && s[n].values > 0 && s[n].painted > 200) && s.rooms.points >= 60 ? s : null;
  }, dataTimeoutMs, 3000) || await chartState(page);
  for (const name of required) {
    const c = charts[name] || {};
    check(c.values > 0 && c.painted > 200, `chart '${name}' draws data`,
      `${c.points} times, ${c.values} values, ${c.painted} painted pixels${c.note ? `, note "${c.note}"` : ''}`);
  }
  // Issue 26: one message per chart: one unit (one value axis) each; the heat pump's
  // on/off is shading, never a second axis.
  {
    const units = Object.fromEntries(Object.entries(charts).map(([n, c]) =>
      [n, [...new Set((c.lines || []).filter((l) => !l.state).map((l) => l.unit))]]));
    const many = Object.entries(units).filter(([, u]) => u.length > 1);
    check(many.length === 0, 'every chart draws one unit on one value axis (on/off as shading)',
      many.map(([n, u]) => `${n}: ${u.join(', ')}`).join('; ') || Object.entries(units).map(([n, u]) => `${n} ${u.join('')}`).join(', '));
  }
  const rooms = charts.rooms || {};
  check(rooms.min > 5 && rooms.max < 40, 'room chart temperatures are plausible degrees Celsius', `${rooms.min} to ${rooms.max}`);
  const other = charts.other || {};
  check((other.values > 0 && other.painted > 200) || (other.note || '').length > 10, 'chart \'other\' draws data or says why not',
    other.values > 0 ? `${other.values} values` : `note "${other.note}"`);
  check(problems.length === 0, 'no console errors while loading and drawing', problems.join(' | '));

  // --- issue 26: each request once on load ---------------------------------------------
  {
    const gets = loadRequests.filter((r) => r.method === 'GET' && new URL(r.url).pathname.startsWith('/api/v1/'));
    const counts = {};
    for (const r of gets) counts[r.url] = (counts[r.url] || 0) + 1;
    const twice = Object.entries(counts).filter(([, n]) => n > 1).map(([u, n]) => `${n}x ${new URL(u).pathname}${new URL(u).search.slice(0, 60)}`);
    check(twice.length === 0 && gets.some((r) => /\/history\?/.test(r.url)) && gets.some((r) => /\/kpis\?/.test(r.url)),
      'on load each API request (history and KPIs among them) is sent once', twice.join('; ') || `${gets.length} requests, none twice`);
  }

  // --- issue 26: room tiles at the top ------------------------------------------------------
  const STATUS_WORDS = { cold: 'Too cold', warm: 'Too warm', ok: 'Comfortable', unknown: 'No reading' };
  const tileState = () => page.evaluate(() => {
    const app = window.heatmpcDashboard.app;
    return { sp: app.setpoints, tiles: [...document.querySelectorAll('#tiles .tile')].map((t) => ({
      room: t.dataset.room, name: t.querySelector('.tile-name').textContent, now: t.querySelector('.tile-now').textContent,
      target: t.querySelector('.tile-ref').textContent, status: t.querySelector('.tile-status').textContent.trim(),
      icon: t.querySelector('.tile-status .icon')?.textContent || '', key: t.dataset.status,
      heat: t.querySelector('.tile-heat').textContent.trim(), heatValue: t.querySelector('.tile-heat').dataset.value })) };
  });
  {
    const ts = await until(async () => {
      const s = await tileState();
      return s.sp && s.tiles.every((t) => t.heatValue !== '') ? s : null;
    }, 20000, 500) || await tileState();
    const status = ts.sp?.rooms || {};
    const wrong = ts.tiles.filter((t) => {
      const comfort = status[t.room]?.comfort;
      const key = STATUS_WORDS[comfort] ? comfort : comfort ? 'ok' : 'unknown';
      return t.key !== key || !t.status.endsWith(STATUS_WORDS[key]) || !t.icon ||
        t.heatValue !== String(!!ts.sp.valves_open?.[t.room]) || !/heating now/.test(t.heat);
    });
    check(ts.tiles.length === roomIds.length && ts.tiles.every((t, i) => t.room === roomIds[i] && t.name === roomNames[roomIds[i]]) &&
        ts.tiles.every((t) => /^\d+[.,]\d$/.test(t.now) && /°C$/.test(t.target)) && wrong.length === 0,
      'a tile per room: its name, the temperature now, the target, the status in words with an icon, heating now or not (as GET .../setpoints)',
      ts.tiles.map((t) => `${t.name} ${t.now} (${t.target}) ${t.status} / ${t.heat}`).join('; '));
    const line = await text(page, '#hp-line');
    check(line.startsWith(ts.sp?.heat_pump_on ? 'On' : 'Off') && /: .+\.$/.test(line) && !/_/.test(line),
      'the heat pump panel says in a sentence whether it is on or off and why', line);
  }

  // --- issue 26: a warning when the house does not follow (setpoints "following") ---------
  {
    const shown = await page.evaluate(() => !document.getElementById('following-warning').hidden);
    const sp = (await api('GET', `${hp}/setpoints`)).json;
    check(!shown || sp.following?.status === 'not_following', 'no "not following" warning while the setpoints do not say so',
      JSON.stringify(sp.following ?? 'no following block'));
    // The same page with the setpoints answer saying one valve does not follow.
    const w = await openPage('about:blank');
    const since = sp.time;
    await w.page.route('**/setpoints', async (route) => {
      const response = await route.fetch();
      const body = await response.json();
      body.following = { status: 'not_following', actuators: [{ actuator: `valve:${roomIds[0]}`, since, reason: 'the room warms while its valve is closed' }] };
      await route.fulfill({ response, json: body });
    });
    await w.page.goto(`${base}/`);
    const warning = await until(async () => (await w.page.evaluate(() => {
      const el = document.getElementById('following-warning');
      return el.hidden ? '' : el.textContent;
    })) || null, 20000, 200);
    check(!!warning && warning.includes(roomNames[roomIds[0]]) && /warms while its valve is closed/.test(warning) && !/valve:/.test(warning),
      'setpoints "following": not_following shows a warning naming the room\'s valve, since when and why', warning || 'no warning');
    await w.context.close();
  }

  // --- issue 26: contrast of the badges and text (light) ------------------------------------
  {
    const report = await contrastReport(page);
    const low = report.filter((r) => r.ratio < 4.5);
    check(report.length > 20 && low.length === 0, 'light theme: every badge and muted text has contrast >= 4.5:1 (WCAG AA)',
      low.map((r) => `${r.what} ${r.ratio.toFixed(2)}`).join('; ') || `${report.length} elements, lowest ${Math.min(...report.map((r) => r.ratio)).toFixed(2)}`);
  }

  // --- 3. charts say the right thing ----------------------------------------------------
  // On/off series: on a 0-1 scale of their own, read as on/off, as the API has them.
  const stateLines = Object.entries(charts).flatMap(([n, c]) => (c.lines || []).map((l) => ({ chart: n, ...l })))
    .filter((l) => (l.name && catalogueBy[l.name]?.unit === 'on/off') || l.label === 'Heat pump on');
  check(stateLines.length >= 3 && stateLines.every((l) => l.state && l.scale === 'state' &&
      charts[l.chart].scales.state[0] === 0 && charts[l.chart].scales.state[1] === 1 &&
      !charts[l.chart].lines.some((o) => !o.state && o.scale === 'state')),
    'every on/off series (heat pump on, planned or set) sits on its own 0-1 scale, not a kW axis',
    stateLines.map((l) => `${l.chart}: ${l.label} ${l.scale} ${JSON.stringify(charts[l.chart].scales[l.scale])}`).join('; '));
  const hpLabel = catalogueBy.setpoint_heat_pump_on.label;
  const readings = [];
  for (const f of [0.2, 0.4, 0.6, 0.8, 0.95]) readings.push(await hover(page, 'chart-heat', f, 'setpoint_heat_pump_on'));
  const onOff = (r) => { const v = inForce(r.points, r.t); return v === null ? '–' : v > 0.5 ? 'on' : 'off'; };
  const wrongOnOff = readings.filter((r) => r.t !== null && r.legend[hpLabel] !== onOff(r));
  check(readings.some((r) => /^(on|off)$/.test(r.legend[hpLabel] || '')) && wrongOnOff.length === 0,
    `hovering the heat chart reads "${hpLabel}" as on/off, as GET .../history has it at that time`,
    readings.map((r) => `${r.legend[hpLabel]}`).join(', '));
  const planOn = [];
  for (const f of [0.1, 0.5, 0.9]) planOn.push((await hover(page, 'chart-plan-power', f)).legend['Heat pump on']);
  check(planOn.every((v) => v === 'on' || v === 'off'), 'hovering the plan reads "Heat pump on" as on/off, never as kW', planOn.join(', '));

  // Power in kW everywhere: every power line of the history (catalogue unit W) and of
  // the plan in kW, no axis in W.
  const powerLines = Object.entries(charts).flatMap(([n, c]) => (c.lines || [])
    .filter((l) => catalogueBy[l.name]?.unit === 'W' || (n.startsWith('plan') && ['kW', 'W'].includes(l.unit)))
    .map((l) => ({ chart: n, ...l })));
  const wattAxes = Object.entries(charts).flatMap(([n, c]) => (c.ticks || [])
    .flatMap((a) => (a.values || []).filter((v) => / W$/.test(String(v))).map((v) => `${n} axis ${v}`)));
  check(powerLines.length >= 8 && powerLines.every((l) => l.unit === 'kW') && wattAxes.length === 0,
    'power is shown in kW on every chart (no W)', `${powerLines.map((l) => `${l.chart}: ${l.label} ${l.unit}`).join(', ')} ${wattAxes.join(', ')}`);

  // Missing stretches are gaps: between two points of a series further apart than its own
  // rhythm, the plot has no value to join (null at every time in between).
  const gapReport = await page.evaluate(() => {
    const out = [];
    for (const [chartName, c] of Object.entries(window.heatmpcDashboard.charts)) {
      if (!c.plot || chartName.startsWith('plan')) continue;
      (c.lines || []).forEach((l, i) => {
        if (l.held || l.state || !l.name) return;
        const points = window.heatmpcDashboard.app.history[l.name] || [];
        const ts = points.map((p) => Date.parse(p[0]) / 1000);
        const d = ts.slice(1).map((t, k) => t - ts[k]).sort((a, b) => a - b);
        if (!d.length) return;
        const median = d[Math.floor(d.length / 2)];
        const xs = c.plot.data[0]; const ys = c.plot.data[i + 1];
        for (let k = 1; k < ts.length; ++k) {
          const between = xs.map((x, j) => [x, ys[j]]).filter(([x]) => x > ts[k - 1] && x < ts[k]);
          const gap = ts[k] - ts[k - 1] > 1.5 * median;
          const joined = between.filter(([, y]) => y !== null).length;
          if (gap) out.push({ chart: chartName, line: l.label, from: points[k - 1][0], to: points[k][0], joined, inside: between.length });
          else if (between.some(([, y]) => y === null)) out.push({ chart: chartName, line: l.label, from: points[k - 1][0], to: points[k][0], brokenWithoutGap: true });
        }
      });
    }
    return out;
  });
  const gaps = gapReport.filter((g) => !g.brokenWithoutGap);
  check(gaps.length > 0 && gaps.every((g) => g.joined === 0) && gapReport.every((g) => !g.brokenWithoutGap),
    'missing stretches in a series are drawn as gaps, not joined, and only those',
    `${gaps.length} gaps, e.g. ${gaps.slice(0, 3).map((g) => `${g.line} ${g.from} to ${g.to}`).join('; ')}` +
    `${gapReport.some((g) => g.brokenWithoutGap) ? `; broken without a gap: ${JSON.stringify(gapReport.filter((g) => g.brokenWithoutGap).slice(0, 2))}` : ''}`);

  // Hourly prices among 15-minute series read the price in force at every hover position.
  const priceLabel = catalogueBy['forecast.price_dkk_per_kwh'].label;
  const priceReads = [];
  for (let f = 0.05; f < 1; f += 0.09) priceReads.push(await hover(page, 'chart-price', f, 'forecast.price_dkk_per_kwh'));
  const firstPrice = (r) => (r.points.length ? Date.parse(r.points[0][0]) / 1000 : Infinity);
  const priced = priceReads.filter((r) => r.t !== null && r.t >= firstPrice(r));
  const badPrices = priced.filter((r) => !(Math.abs(firstNumber(r.legend[priceLabel]) - inForce(r.points, r.t)) <= 0.0051));
  check(priced.length >= 5 && badPrices.length === 0,
    'hovering the price chart reads the hourly price in force at every position (never "–")',
    `${priceReads.map((r) => r.legend[priceLabel]).join(', ')}` +
    `${badPrices.length ? `; wrong at ${badPrices.map((r) => `${new Date(r.t * 1000).toISOString()} (${inForce(r.points, r.t)})`).join(', ')}` : ''}`);

  // --- 4. room names, not ids; a few rooms by default, all in one click -----------------
  const chips = await page.locator('#room-picker .chip').allTextContents();
  check(chips.length === roomIds.length && chips.every((c, i) => c.trim() === roomNames[roomIds[i]]),
    'room chips are labelled with the rooms\' names', chips.join(', '));
  // Compared with the setpoints and KPIs the page holds (it refreshes them on its own,
  // so read until both come from one refresh).
  const pickOf = (picked) => {
    const offBand = roomIds.filter((r) => ['cold', 'warm'].includes(picked.status[r]?.comfort) || picked.perRoom[r]?.discomfort_kh > 0);
    const furthest = [...roomIds].filter((r) => Number.isFinite(picked.status[r]?.deviation_k))
      .sort((a, b) => Math.abs(picked.status[b].deviation_k) - Math.abs(picked.status[a].deviation_k))[0];
    return { offBand, expected: offBand.length ? offBand : [furthest] };
  };
  const readPick = () => page.evaluate(() => {
    const { app } = window.heatmpcDashboard;
    const checked = [...document.querySelectorAll('#room-picker input')].filter((c) => c.checked).map((c) => c.value);
    return { checked, status: app.setpoints?.rooms || {}, perRoom: app.kpis?.rooms || {} };
  });
  const picked = await until(async () => {
    const p = await readPick();
    return JSON.stringify(p.checked) === JSON.stringify(pickOf(p).expected) ? p : null;
  }, 6000, 200) || await readPick();
  const { offBand, expected: expectedPick } = pickOf(picked);
  check(picked.checked.length < roomIds.length || offBand.length === roomIds.length,
    'the room chart does not start with every room at once', `${picked.checked.length} of ${roomIds.length}`);
  check(JSON.stringify(picked.checked) === JSON.stringify(expectedPick),
    'by default the room chart shows the rooms off their band (now or in the window), else the furthest from its reference',
    `${picked.checked.join(',')} vs ${expectedPick.join(',')}`);
  const hovered = await hover(page, 'chart-rooms', 0.6);
  const idsInReadout = roomIds.filter((r) => new RegExp(`(^|[\\s(·:])${r.replace('.', '\\.')}(?=[\\s)·:]|$)`).test(hovered.readout));
  check(picked.checked.every((r) => hovered.readout.includes(roomNames[r])) && idsInReadout.length === 0,
    'the room chart readout names the rooms, not their ids', hovered.readout);
  await act('the room chart has an "all rooms" button', () => page.click('#room-picker button[data-action="all rooms"]'));
  // Every room's temperature, and every room's target, or one shared target line when
  // all the rooms follow the same target.
  const allLineRoles = await until(() => page.evaluate(() => {
    const lines = window.heatmpcDashboard.charts.rooms.lines || [];
    return lines.length ? { measured: lines.filter((l) => l.role === 'measured').length,
      targets: lines.filter((l) => l.role === 'reference').length, shared: lines.some((l) => l.shared) } : null;
  }), 3000, 100) || {};
  const allLines = allLineRoles.measured + (allLineRoles.shared && allLineRoles.targets === 1 ? allLineRoles.measured : allLineRoles.targets);
  const allChecked = await page.locator('#room-picker input:checked').count();
  check(allChecked === roomIds.length && allLines === 2 * roomIds.length, 'one click on "all rooms" shows every room',
    `${allChecked} chips, ${allLineRoles.measured} temperatures, ${allLineRoles.targets} target line(s)${allLineRoles.shared ? ' (shared)' : ''}`);

  // KPI cards: words and integers, no internal figures.
  const cards = await page.evaluate(() => [...document.querySelectorAll('#kpis .kpi')].map((k) => ({
    key: k.dataset.key, value: k.querySelector('.kpi-value').textContent, label: k.querySelector('.kpi-label').textContent })));
  check(cards.length >= 6 && !cards.some((c) => /band|samples|hours/i.test(c.label)),
    'KPI cards show figures for people (no comfort band or sample counts as cards)', cards.map((c) => `${c.label}=${c.value}`).join(', '));
  const countCards = cards.filter((c) => ['compressor_starts', 'fallback_steps'].includes(c.key));
  check(countCards.length === 2 && countCards.every((c) => /^(\d{1,3}(,\d{3})*|No data)$/.test(c.value)),
    'counts are shown as integers', countCards.map((c) => c.value).join(', '));
  const sourceText = await text(page, '#sp-source');
  check(!/_/.test(sourceText) && sourceText.length > 0, 'the heat pump panel names who decided in words', sourceText);

  // "More series": the catalogue's labels; diagnostic series only on request; kW.
  const options = async () => page.evaluate(() => [...document.querySelectorAll('#other-select option')].map((o) => ({ value: o.value, text: o.textContent })));
  const plain = await options();
  check(plain.length > 0 && plain.every((o) => catalogueBy[o.value] && o.text === catalogueBy[o.value].label && !catalogueBy[o.value].advanced),
    '"More series" lists the catalogue\'s labels and no diagnostic series by default', plain.map((o) => o.text).join(', '));
  await windowRefreshed(page, () => page.check('#advanced-toggle'));
  const withAdvanced = await options();
  check(withAdvanced.some((o) => catalogueBy[o.value]?.advanced) && withAdvanced.length > plain.length,
    'the "diagnostic series too" toggle adds the advanced series', `${plain.length} -> ${withAdvanced.length}`);

  // "Stale setpoint" (0/1) on its own 0-1 axis reading off/on.
  await windowRefreshed(page, () => page.selectOption('#other-select', 'setpoint_stale'));
  const stale = (await chartState(page)).other;
  const staleHover = stale.ticks.length ? await hover(page, 'chart-other', 0.5) : { legend: {} };
  const staleAxis = stale.ticks.find((a) => a.scale === 'state');
  check(stale.lines[0]?.state && stale.scales.state?.[0] === 0 && stale.scales.state?.[1] === 1 &&
      JSON.stringify(staleAxis?.values) === '["off","on"]' && /^(on|off)$/.test(staleHover.legend[catalogueBy.setpoint_stale.label] || ''),
    '"Stale setpoint" is drawn on an off/on axis and reads on/off',
    `${JSON.stringify(stale.scales.state)} axis ${JSON.stringify(staleAxis?.values)} reads ${staleHover.legend[catalogueBy.setpoint_stale.label]}`);
  await act('the diagnostic toggle unchecks', () => page.uncheck('#advanced-toggle'));

  // --- 3. dates on a multi-day axis -----------------------------------------------------
  await windowRefreshed(page, () => selectWindow(page, '7d'));
  const week = await chartState(page);
  const dayOk = await page.evaluate((state) => {
    const month = new Intl.DateTimeFormat(undefined, { month: 'short' });
    const date = new Intl.DateTimeFormat(undefined, { day: 'numeric' });
    const out = {};
    for (const name of ['rooms', 'supply', 'heat', 'grid', 'price', 'other']) {
      const c = state[name];
      if (!c.ticks.length) { out[name] = 'no plot'; continue; }
      const x = c.ticks[0];
      const labels = x.values.map((v, i) => [String(v), x.splits[i]]);
      const bad = labels.filter(([v, s]) => !v.includes(month.format(new Date(s * 1000))) || !v.includes(date.format(new Date(s * 1000))));
      out[name] = { span_d: (c.xs[1] - c.xs[0]) / 86400, labels: labels.map(([v]) => v.replace('\n', ' ')), bad: bad.length,
        distinct: new Set(labels.map(([v]) => v)).size === labels.length };
    }
    return out;
  }, week);
  check(Object.values(dayOk).every((d) => d.span_d > 6.9 && d.bad === 0 && d.distinct && d.labels.length >= 3),
    'over 7 days every chart\'s time axis spans the week and every tick label carries its date',
    Object.entries(dayOk).map(([n, d]) => `${n}: ${d.labels ? d.labels.slice(0, 3).join(' | ') : d}`).join('; '));
  await windowRefreshed(page, () => selectWindow(page, '24h'));

  // --- 2. an empty window says "no data", never 0 ---------------------------------------
  await selectWindow(page, 'custom');
  await page.fill('#from-input', '2020-06-01T00:00');
  await page.fill('#to-input', '2020-06-02T00:00');
  await windowRefreshed(page, () => page.click('#custom-range button[type=submit]'));
  const emptyKpis = (await api('GET', `${hp}/kpis?from=2020-05-31T22:00:00Z&to=2020-06-01T22:00:00Z`)).json;
  const emptyCards = await page.evaluate(() => [...document.querySelectorAll('#kpis .kpi')].map((k) => ({
    key: k.dataset.key, value: k.querySelector('.kpi-value').textContent })));
  const nullKeys = ['comfort_rms_k', 'discomfort_kh', 'energy_kwh', 'grid_energy_kwh', 'cost_dkk'].filter((k) => emptyKpis[k] === null);
  const zeroLooking = emptyCards.filter((c) => /(^|\s)0([.,]0+)?(\s|$)|DKK\s*0[.,]00/.test(c.value));
  check(nullKeys.length === 5 && nullKeys.every((k) => emptyCards.find((c) => c.key === k)?.value === 'No data') && zeroLooking.length === 0,
    'a window without data shows "No data" on every figure, no 0 that reads as perfect or free',
    emptyCards.map((c) => `${c.key}=${c.value}`).join(', '));
  const emptyNote = await text(page, '#kpi-note');
  const emptyChart = (await chartState(page)).rooms;
  check(/no data/i.test(emptyNote) && /no data/i.test(emptyChart.note) && emptyChart.values === 0,
    'the empty window says so in words, above the figures and on the charts', `"${emptyNote}" / "${emptyChart.note}"`);
  await windowRefreshed(page, () => selectWindow(page, '24h'));

  // --- setpoint panel matches GET .../setpoints -----------------------------------------
  // The demo's clock runs fast, so compare the panel with the very response the page got
  // from GET .../setpoints (and check that response against the server's own once more).
  const readPanel = () => page.evaluate(() => {
    const $ = (id) => document.getElementById(id);
    const valves = {};
    for (const tr of document.querySelectorAll('#rooms tbody tr')) valves[tr.dataset.room] = tr.querySelector('.valve').dataset.value;
    return {
      time: $('heatpump').dataset.time, on: $('hp-onoff').dataset.value, onText: $('hp-onoff').textContent,
      supply: $('hp-supply').dataset.value, supplyText: $('hp-supply').textContent,
      source: $('sp-source').dataset.value, stale: !$('sp-stale').hidden, solve: $('sp-solve')?.textContent,
      reasonShown: !$('sp-reason-row').hidden, reason: $('sp-reason').dataset.value, valves,
    };
  });
  let compared = null;
  for (let attempt = 0; attempt < 5 && !compared; ++attempt) {
    const response = await page.waitForResponse((r) => r.request().method() === 'GET' &&
      new URL(r.url()).pathname === `${hp}/setpoints`, { timeout: 20000 });
    const sp = await response.json();
    const panel = await until(async () => {
      const p = await readPanel();
      return p.time === sp.time ? p : null;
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
    // --- 5. one clock: the house's; the solve time instead of the wall clock
    check(Math.abs(firstNumber(panel.solve) - sp.solve_time_ms) < 0.051 * Math.max(1, sp.solve_time_ms) && / ms$/.test(panel.solve),
      'the panel shows how long the solve took', `${panel.solve} vs ${sp.solve_time_ms} ms`);
    const wallYear = new Date(sp.computed_at).getUTCFullYear();
    const houseYear = new Date(sp.time).getUTCFullYear();
    const text = await page.evaluate(() => document.body.innerText);
    const years = [...new Set(text.match(/\b(19|20)\d\d\b/g) || [])];
    check(wallYear !== houseYear && !years.includes(String(wallYear)),
      'only the house clock is shown: no date from the server\'s wall clock (computed_at) on the page',
      `house ${houseYear}, wall clock ${wallYear}, years on the page: ${years.join(', ')}`);
  }

  // --- 7. the sentence at the top: the plan against the thermostat estimate --------------
  const planCheck = await until(async () => {
    const s = await page.evaluate(() => {
      const b = window.heatmpcDashboard.app.budget;
      const f = new Intl.NumberFormat(undefined, { style: 'currency', currency: 'DKK' });
      return { text: document.getElementById('summary-plan')?.textContent || '', b,
        cost: b && f.format(b.expected_cost_dkk), base: b?.baseline_estimate && f.format(b.baseline_estimate.cost_dkk) };
    });
    return s.b && s.text.includes(s.cost) && s.text.includes(s.base) ? s : null;
  }, 20000) || {};
  check(!!planCheck.text && /estimate/.test(planCheck.text) && /(saves|more)/.test(planCheck.text),
    'the top of the page says what the plan costs against the planner\'s estimate of a thermostat, labelled as an estimate',
    planCheck.text || 'no plan sentence with the budget\'s expected_cost_dkk and baseline_estimate.cost_dkk');
  const directBudget = (await api('GET', `${hp}/budget`)).json;
  check(planCheck.b && Date.parse(directBudget.planned_at) >= Date.parse(planCheck.b.planned_at) && planCheck.b.expected_cost_dkk !== undefined,
    'the sentence uses the plan GET .../budget serves (expected_cost_dkk)', `${planCheck.b?.planned_at} / ${directBudget.planned_at}`);

  // --- 1. what a homeowner types ------------------------------------------------------------
  const comfort = houseFile.comfort;
  const rangeText = await text(page, '#ref-range');
  const described = await page.evaluate(() => [...document.querySelectorAll('#ref-rooms input, #ref-all')]
    .every((i) => (i.getAttribute('aria-describedby') || '').split(' ').includes('ref-range')));
  check(rangeText.includes(`${comfort.reference_min_c}–${comfort.reference_max_c} °C`) && described,
    'the accepted range (from the house file) is shown beside the fields before any error', rangeText);
  const refsBefore = (await api('GET', `${hp}/references`)).json.rooms;
  const room = roomIds[0];
  const input = page.locator(`#ref-rooms input[data-room="${room}"]`);
  const errorOf = (r) => page.locator(`#ref-rooms .field-error[data-room="${r}"]`);
  const puts = () => requests.filter((r) => r.method === 'PUT').length;
  for (const [typed, what] of [['2e', 'not a number'], ['', 'an emptied field'], ['21,5,0', 'two separators']]) {
    const before = puts();
    await act(`the room field takes "${typed}"`, () => input.fill(typed));
    await page.click('#ref-form button[type=submit]');
    const err = await until(async () => (await errorOf(room).textContent()) || null, 3000, 100);
    const status = await text(page, '#ref-status');
    check(!!err && await input.getAttribute('aria-invalid') === 'true' && !/nothing changed/i.test(status) && puts() === before,
      `typing ${what} ("${typed}") is refused at the field, nothing is sent, never "Nothing changed"`, `"${err}" / "${status}"`);
  }
  check((await page.evaluate(() => document.getElementById('token-dialog').open)) === false, 'refused input asks for no token');

  // A Danish decimal comma is a decimal comma: 21,5 is 21.5 (the first write asks for the
  // token: a wrong one first, whose message must be in words).
  const wanted = refsBefore[room] === 21.5 ? 22.5 : 21.5;
  await act('the room field takes a decimal comma', () => input.fill(String(wanted).replace('.', ',')));
  await page.click('#ref-form button[type=submit]');
  check(await until(() => page.evaluate(() => document.getElementById('token-dialog').open), 5000, 100), 'the first write asks for the token');
  await page.fill('#token-input', `${token}-wrong`);
  await page.click('#token-ok');
  const wrongMessage = await until(async () => (await page.evaluate(() => document.getElementById('token-dialog').open)) &&
    (await text(page, '#token-error')), 5000, 100);
  check(!!wrongMessage && /did not accept/.test(wrongMessage) && !/Authorization|Bearer|<token>/i.test(wrongMessage),
    'a wrong token is answered in words, not HTTP header syntax', wrongMessage || 'no message');
  await page.fill('#token-input', token);
  await page.click('#token-ok');
  const changed = await until(async () => (await api('GET', `${hp}/references`)).json.rooms[room] === wanted, 10000);
  check(changed, `"${String(wanted).replace('.', ',')}" typed with a decimal comma reaches GET .../references as ${wanted}`);
  check(await page.evaluate(() => sessionStorage.getItem('heatmpc.token')) === token, 'the token is kept in sessionStorage for the session');
  const answer = await until(() => page.evaluate(() => !document.getElementById('next-table').hidden &&
    document.getElementById('next-status').textContent), 60000, 1000);
  check(!!answer && /decided by [^._]+[.(]/.test(answer) && !/_/.test(answer), 'the next setpoints after the change are shown, in words', answer || '');

  // --- an out-of-range value is refused at the field, with the unit, before sending ---
  // The API refuses it too (422); the page checks the house's range first, so nothing
  // reaches the server and the message names the range in °C.
  const bad = 99;
  const expected = await api('PUT', `${hp}/references`, { rooms: { [room]: bad } }, true);
  check(expected.status === 422 && expected.json?.error?.message, 'the API refuses 99 °C with 422 and a message',
    `${expected.status} ${JSON.stringify(expected.json)}`);
  const rangeWords = new RegExp(`${comfort.reference_min_c} °C and ${comfort.reference_max_c} °C`);
  let putsBefore = puts();
  await input.fill(String(bad));
  await page.click('#ref-form button[type=submit]');
  check(!(await page.evaluate(() => document.getElementById('token-dialog').open)), 'the second write does not ask for the token again');
  const errorText = await until(async () => (await errorOf(room).textContent()) || null, 10000, 200);
  check(!!errorText && rangeWords.test(errorText) && puts() === putsBefore,
    '99 °C is refused next to the room\'s field with the range in °C, and nothing is sent', `"${errorText}", ${puts() - putsBefore} PUTs`);
  check(await input.getAttribute('aria-invalid') === 'true', 'the field is marked invalid');
  check((await api('GET', `${hp}/references`)).json.rooms[room] === wanted, 'the refused value changed nothing');

  // --- 6. all rooms at 99: the error is the all-rooms field's, no room is blamed ----------
  await page.reload({ waitUntil: 'load' }); // a fresh form, the token still in the tab
  await until(() => page.evaluate(() => window.heatmpcDashboard?.ready === true), 30000);
  putsBefore = puts();
  await page.fill('#ref-all', String(bad));
  await page.click('#ref-all-form button[type=submit]');
  const allError = await until(async () => (await text(page, '#ref-all-error')) || null, 10000, 200);
  const blamed = await page.evaluate(() => [...document.querySelectorAll('#ref-rooms input')].filter((i) => i.getAttribute('aria-invalid') === 'true' ||
    i.closest('.field').querySelector('.field-error').textContent).map((i) => i.dataset.room));
  check(!!allError && rangeWords.test(allError) && puts() === putsBefore && blamed.length === 0 && await page.locator('#ref-all').getAttribute('aria-invalid') === 'true',
    'all rooms at 99 °C: the range in °C under the all-rooms field, nothing sent, and no single room blamed',
    `"${allError}", rooms marked: ${blamed.join(', ') || 'none'}`);

  // --- 7. which room is short of heat and why ---------------------------------------------
  const coldRoom = roomIds[roomIds.length - 1];
  const coldRef = comfort.reference_max_c;
  await api('PUT', `${hp}/references`, { rooms: { [coldRoom]: coldRef } }, true);
  const coldSummary = await until(async () => {
    const s = await page.evaluate(() => ({ text: document.getElementById('summary-rooms')?.textContent || '',
      status: window.heatmpcDashboard.app.setpoints?.rooms }));
    return s.status?.[coldRoom]?.comfort === 'cold' && s.text.includes(roomNames[coldRoom]) ? s : null;
  }, 30000, 500) || {};
  const reason = coldSummary.status?.[coldRoom]?.reason || '';
  const reasonPattern = new RegExp(reason.split(/\d{4}-\d{2}-\d{2}T\d{2}:\d{2}(?::\d{2})?Z/)
    .map((s) => s.replace(/[.*+?^${}()|[\]\\]/g, '\\$&')).join('.+?'));
  check(!!coldSummary.text && /below its target/.test(coldSummary.text) && !!reason && reasonPattern.test(coldSummary.text) &&
      !/\d{4}-\d{2}-\d{2}T/.test(coldSummary.text),
    'the top of the page names the room short of heat and the controller\'s reason, with times in words',
    `${coldSummary.text || 'no sentence naming the cold room'} (server reason: ${reason})`);

  // Labels for every control, for screen readers and the keyboard.
  const unlabelled = await page.evaluate(() => [...document.querySelectorAll('input, select, button')]
    .filter((el) => el.offsetParent !== null || el.closest('dialog'))
    .filter((el) => !((el.labels && el.labels.length) || el.getAttribute('aria-label') || el.getAttribute('aria-labelledby') ||
      (el.tagName === 'BUTTON' && el.textContent.trim())))
    .map((el) => el.id || el.outerHTML.slice(0, 60)));
  check(unlabelled.length === 0, 'every field, list and button has a label', unlabelled.join(', '));

  const unexpected = problems.filter((e) => !/status of (401|422)|HTTP (401|422) for PUT [^ ]*\/(references|schedule|away)\)$/.test(e));
  check(unexpected.length === 0, 'no console errors but the refused writes', unexpected.join(' | '));

  // --- the decimal comma where the locale writes one ------------------------------------
  const da = await openPage(`${base}/`, { locale: 'da-DK' });
  await until(() => da.page.evaluate(() => window.heatmpcDashboard?.ready === true), 30000);
  const daRoom = roomIds[1];
  const daInput = da.page.locator(`#ref-rooms input[data-room="${daRoom}"]`);
  const stored = (await api('GET', `${hp}/references`)).json.rooms[daRoom];
  const daShown = await until(async () => (await daInput.inputValue()) || null, 10000, 200);
  check(daShown === stored.toFixed(1).replace('.', ','), 'in a Danish browser the fields show the decimal comma', `${daShown} for ${stored}`);
  const daWanted = stored === 22.5 ? 21.5 : 22.5;
  await act('the room field takes a decimal comma', () => daInput.fill(String(daWanted).replace('.', ',')));
  await da.page.click('#ref-form button[type=submit]');
  await until(() => da.page.evaluate(() => document.getElementById('token-dialog').open), 5000, 100);
  await da.page.fill('#token-input', token);
  await da.page.click('#token-ok');
  check(await until(async () => (await api('GET', `${hp}/references`)).json.rooms[daRoom] === daWanted, 10000),
    `a Danish browser saves "${String(daWanted).replace('.', ',')}" as ${daWanted}`);
  await da.context.close();

  // --- the model panel: versions, the active one marked, validation, roll back ---------
  {
    // A second house (the demo house keeps running undisturbed): created from the default
    // house's file (version 1), then its file replaced (version 2, active).
    const file = (await api('GET', hp)).json;
    delete file.status;
    file.id = 'panel-test';
    check((await api('POST', '/api/v1/houses', file, true)).status === 201, 'a second house is created');
    file.rooms[0].floor_capacity_j_per_k *= 1.1;
    check((await api('PUT', '/api/v1/houses/panel-test', file, true)).status === 200, 'its house file is replaced');
    const m = await openPage(`${base}/#house=panel-test`);
    await m.page.evaluate((t) => sessionStorage.setItem('heatmpc.token', t), token);
    await m.page.reload();
    await until(() => m.page.evaluate(() => window.heatmpcDashboard?.ready === true), 30000);
    const rows = await until(async () => {
      const n = await m.page.locator('#model-versions tbody tr').count();
      return n >= 2 ? n : null;
    }, 30000, 200);
    check(rows === 2, 'the model panel lists both versions', `${rows} rows`);
    const v2 = await text(m.page, '#model-versions tr[data-version="2"]');
    check(/in use/.test(v2), 'the active version is marked in use', v2);
    check(/shadow/.test(await text(m.page, '#model-mode')), 'a new house is shown in shadow mode');
    const params = await m.page.locator('#model-params tbody tr').count();
    check(!(await m.page.locator('#model-detail').isHidden()), 'the newest version\'s detail is shown', `${params} parameter rows`);
    await act('roll back to version 1', () => m.page.click('#model-versions tr[data-version="1"] button.model-use'));
    const active = await until(async () => {
      const v = (await api('GET', '/api/v1/houses/panel-test/model')).json.active_version;
      return v === 1 ? v : null;
    }, 10000, 200);
    check(active === 1, 'the rollback button makes version 1 active through PUT .../model/active', String(active));
    const v1 = await until(async () => {
      const t = await text(m.page, '#model-versions tr[data-version="1"]');
      return /in use/.test(t) ? t : null;
    }, 10000, 200);
    check(!!v1, 'the panel then marks version 1 in use', v1 || '');
    // Shadow mode says so in the header; switching to active asks first.
    check(await m.page.locator('#mode-badge').isVisible() && /Advice only/.test(await text(m.page, '#mode-badge')),
      'in shadow mode the header says "Advice only: your thermostats are in control"');
    await act('switch to active', () => m.page.click('#model-mode-toggle'));
    const asked = await until(() => m.page.evaluate(() => document.getElementById('confirm-dialog').open), 5000, 100);
    check(asked, 'switching to active asks for confirmation first');
    await act('cancel the switch', () => m.page.click('#confirm-cancel'));
    await sleep(1000);
    check((await api('GET', '/api/v1/houses/panel-test/mode')).json.mode === 'shadow',
      'cancelling the confirmation leaves the house in shadow mode (nothing sent)');
    await act('switch to active again', () => m.page.click('#model-mode-toggle'));
    await until(() => m.page.evaluate(() => document.getElementById('confirm-dialog').open), 5000, 100);
    await act('confirm the switch', () => m.page.click('#confirm-ok'));
    const mode = await until(async () => {
      const v = (await api('GET', '/api/v1/houses/panel-test/mode')).json.mode;
      return v === 'active' ? v : null;
    }, 10000, 200);
    check(mode === 'active', 'the mode button switches the house to active once confirmed');
    check(await until(() => m.page.locator('#mode-badge').isHidden(), 20000, 200),
      'in active mode the header has no "Advice only" badge');
    // (The reload after storing the token aborts the first load's requests: not a problem.)
    const modelProblems = m.problems.filter((e) => /page error|\/model\/|\/mode\b/.test(e) && !/ERR_ABORTED/.test(e));
    check(modelProblems.length === 0, 'no page errors or refused model calls on the model panel', modelProblems.join(' | '));
    await m.context.close();
    await api('DELETE', '/api/v1/houses/panel-test', undefined, true);
  }

  // --- the model panel's chart: measured against predicted on the held-out days ---------
  {
    // A third house with 6 days of rich samples (rooms varying, the heat pump cycling,
    // valves alternating) and a real fit of them (3 days fitted, 3 held out): its stored
    // report's holdout_series is what the chart must draw.
    const file = (await api('GET', hp)).json;
    delete file.status;
    file.id = 'fit-chart-test';
    check((await api('POST', '/api/v1/houses', file, true)).status === 201, 'a house for the fit chart is created');
    const fp = '/api/v1/houses/fit-chart-test';
    const t0 = Date.parse('2021-02-01T00:00:00Z') / 1000;
    const iso = (t) => new Date(t * 1000).toISOString().replace('.000Z', 'Z');
    let batch = [];
    let posted = true;
    for (let t = t0 - 3600; t <= t0 + 6 * 86400 + 900; t += 900) {
      const rooms = {}; const valves = {};
      file.rooms.forEach((r, i) => {
        rooms[r.id] = 21 + 0.5 * Math.sin((2 * Math.PI * (t - t0)) / 86400 + i);
        valves[r.id] = (Math.floor(t / 900) + i) % 3 !== 0;
      });
      const on = Math.floor(t / 3600) % 2 === 0;
      batch.push({ time: iso(t), room_temperatures_c: rooms,
        outdoor_temperature_c: 2, solar_irradiance_w_m2: 0, supply_temperature_c: on ? 30 : 22,
        heat_pump_electric_power_w: on ? 800 : 0, valves_open: valves });
      if (batch.length === 96) {
        posted = posted && (await api('POST', `${fp}/measurements`, { samples: batch }, true)).status === 200;
        batch = [];
      }
    }
    if (batch.length) posted = posted && (await api('POST', `${fp}/measurements`, { samples: batch }, true)).status === 200;
    check(posted, 'six days of samples are accepted');
    const started = await api('POST', `${fp}/model/fits`,
      { from: iso(t0), to: iso(t0 + 6 * 86400) }, true);
    check(started.status === 202, 'a fit of them starts', JSON.stringify(started.json));
    const job = started.json && await until(async () => {
      const j = (await api('GET', `${fp}/model/fits/${started.json.id}`)).json;
      return j && j.state !== 'queued' && j.state !== 'running' ? j : null;
    }, 120000, 500);
    check(job && job.state === 'done' && job.version === 2, 'the fit stores version 2', JSON.stringify(job));
    const report = (await api('GET', `${fp}/model/versions/2`)).json?.report || {};
    const series = report.holdout_series;
    check(series && series.rooms.length === file.rooms.length && series.rooms[0].measured_c.length === 288,
      'its report carries measured and predicted series per room for the 3 held-out days',
      series ? `${series.rooms.length} rooms x ${series.rooms[0].measured_c.length}` : 'no holdout_series');

    const f = await openPage(`${base}/#house=fit-chart-test`);
    await until(() => f.page.evaluate(() => window.heatmpcDashboard?.ready === true), 30000);
    // What the chart drew: its lines and, per line, the plotted values by time.
    const drawn = () => f.page.evaluate(() => {
      const c = window.heatmpcDashboard.charts['model-holdout'];
      if (!c || !c.plot) return null;
      const canvas = c.el.querySelector('canvas');
      let painted = 0;
      if (canvas && canvas.width) {
        const px = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
        for (let i = 3; i < px.length; i += 4) if (px[i] !== 0) painted += 1;
      }
      const [xs, ...ys] = c.plot.data;
      return { labels: c.lines.map((l) => l.label), xs, ys, painted, visible: c.el.offsetParent !== null,
        room: document.getElementById('model-series-room').value };
    });
    const first = await until(drawn, 30000, 300);
    check(!!first && first.visible && first.labels.length === 3 && first.painted > 0,
      'the newest version shows a chart of measured against predicted before and with it',
      first ? `${first.labels.join(', ')}; ${first.painted} px painted` : 'no chart');
    // The plotted values are the report's, sample by sample, for the selected room.
    const same = (d, r) => {
      if (!d || !series) return false;
      const rs = series.rooms.find((x) => x.room === r);
      const t0s = Date.parse(series.start) / 1000;
      const at = (ys, t) => ys[d.xs.indexOf(t)];
      return [rs.measured_c, rs.old_c, rs.new_c].every((values, line) => values.every((v, k) => {
        const y = at(d.ys[line], t0s + k * series.step_s);
        return v === null ? y === null || y === undefined : Math.abs(y - v) < 1e-9;
      }));
    };
    check(!!first && first.room === series?.rooms[0].room && same(first, first.room),
      'the chart draws the first room\'s measured, old and new series exactly as the report has them');
    const other = series ? series.rooms[series.rooms.length - 1].room : '';
    await act('pick another room for the chart', () => f.page.selectOption('#model-series-room', other));
    const second = await until(async () => {
      const d = await drawn();
      return d && d.room === other && same(d, other) ? d : null;
    }, 5000, 200);
    check(!!second, 'picking another room draws that room\'s series', other);
    const fitProblems = f.problems.filter((e) => /page error|\/model\//.test(e));
    check(fitProblems.length === 0, 'no page errors on the fit chart', fitProblems.join(' | '));
    await f.page.locator('#model-series').scrollIntoViewIfNeeded().catch(() => {});
    await f.page.screenshot({ path: path.join(artifacts, 'model-holdout.png'), fullPage: false });
    await f.context.close();
    await api('DELETE', fp, undefined, true);
  }

  // --- issue 26: the week's schedule round-trips through the API -------------------------
  {
    const putsNow = () => requests.filter((r) => r.method === 'PUT' && /\/schedule$/.test(r.url)).length;
    const sRoom = roomIds[1] || roomIds[0];
    await api('PUT', `${hp}/schedule`, { rooms: {} }, true);
    await page.reload({ waitUntil: 'load' });
    await until(() => page.evaluate(() => window.heatmpcDashboard?.ready === true), 30000);
    await act('pick the room in the schedule editor', () => page.selectOption('#sched-room', sRoom));
    const mon = page.locator('#sched-week .sched-day[data-day="mon"]');
    await act('add a time on Monday', () => mon.locator('.sched-add').click());
    await act('type the time and target', async () => {
      await mon.locator('.sched-point').last().locator('.sched-time').fill('06:30');
      await mon.locator('.sched-point').last().locator('.sched-ref').fill('40');
    });
    // Out of range: refused at the page with the unit, nothing sent.
    let before = putsNow();
    await page.click('#sched-save');
    const schedError = await until(async () => (await text(page, '#sched-error')) || null, 3000, 100);
    check(!!schedError && /°C/.test(schedError) && putsNow() === before,
      'a target out of the house\'s range is refused in the editor, with the unit, before sending', schedError || 'no message');
    await act('type a good target', () => mon.locator('.sched-point').last().locator('.sched-ref').fill('21,5'));
    await act('copy Monday to every weekday', () => mon.locator('.sched-copy').selectOption('weekdays'));
    await page.click('#sched-save');
    const weekdays = ['mon', 'tue', 'wed', 'thu', 'fri'];
    const saved = await until(async () => {
      const pts = (await api('GET', `${hp}/schedule`)).json?.rooms?.[sRoom] || [];
      return pts.find((q) => q.time === '06:30' && q.reference_c === 21.5 && JSON.stringify(q.days) === JSON.stringify(weekdays)) ? pts : null;
    }, 10000, 300);
    check(!!saved, 'the editor\'s Monday 06:30 at 21,5 °C, copied to the weekdays, reaches GET .../schedule', JSON.stringify(saved));
    const shownTue = await text(page, '#sched-week .sched-day[data-day="thu"]');
    const tueTime = await page.locator('#sched-week .sched-day[data-day="thu"] .sched-time').first().inputValue().catch(() => '');
    check(tueTime === '06:30' && !/no change/.test(shownTue), 'the editor then shows the schedule the server answered (Thursday 06:30)', tueTime);
    await act('save this week for every room', async () => { await page.check('#sched-all-rooms'); await page.click('#sched-save'); });
    const allRooms = await until(async () => {
      const r = (await api('GET', `${hp}/schedule`)).json?.rooms || {};
      return roomIds.every((id) => JSON.stringify(r[id]) === JSON.stringify(saved)) ? r : null;
    }, 10000, 300);
    check(!!allRooms, 'one save gives every room the same week', Object.keys(allRooms || {}).length + ' rooms');
    await page.uncheck('#sched-all-rooms').catch(() => {});

    // Away and boost: the API's one override.
    await act('set away', async () => { await page.fill('#away-temp', '16'); await page.click('#away-save'); });
    const away = await until(async () => {
      const a = (await api('GET', `${hp}/schedule`)).json?.away;
      return a && a.reference_c === 16 && !(a.rooms && a.rooms.length) ? a : null;
    }, 10000, 300);
    const awayText = await until(async () => { const t = await text(page, '#away-now'); return /16[.,]0 °C in every room until/.test(t) ? t : null; }, 10000, 200);
    check(!!away && !!awayText, 'away from the page reaches PUT .../away for every room, and the page says so',
      `${JSON.stringify(away)}; "${awayText || await text(page, '#away-now')}"`);
    await act('boost a room', async () => {
      await page.selectOption('#boost-room', sRoom); await page.fill('#boost-temp', '23'); await page.selectOption('#boost-hours', '2');
      await page.click('#boost-save');
    });
    const houseClock = await page.evaluate(() => +window.heatmpcDashboard.app.houseTime);
    const boost = await until(async () => {
      const a = (await api('GET', `${hp}/schedule`)).json?.away;
      return a && a.reference_c === 23 && JSON.stringify(a.rooms) === JSON.stringify([sRoom]) ? a : null;
    }, 10000, 300);
    check(!!boost && Math.abs(Date.parse(boost.until) - houseClock - 2 * 3600e3) < 120e3,
      'boost: 23 °C in one room for 2 h of the house\'s clock', JSON.stringify(boost));
    await act('end the boost', () => page.click('#away-clear'));
    check(await until(async () => (await api('GET', `${hp}/schedule`)).json?.away === null, 10000, 300),
      'ending the boost clears the override (DELETE .../away)');
    await api('PUT', `${hp}/schedule`, { rooms: {} }, true);
  }

  // --- issue 26: money as daily bars from the KPIs ---------------------------------------
  {
    const moneyDays = () => page.evaluate(() => {
      const m = window.heatmpcDashboard.money;
      const canvas = document.querySelector('#money-chart canvas');
      let painted = 0;
      if (canvas) {
        const px = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
        for (let i = 3; i < px.length; i += 4) if (px[i] !== 0) painted += 1;
      }
      return { kind: m.kind, painted, summary: document.getElementById('money-summary').textContent,
        bars: m.plot ? m.plot.data[2].length : 0,
        compared: m.compared,
        days: m.days.map((d) => ({ from: d.from.toISOString().replace('.000Z', 'Z'), to: d.to.toISOString().replace('.000Z', 'Z'), cost: d.cost, thermostat: d.thermostat })) };
    });
    const week = await until(async () => { const m = await moneyDays(); return m.days.some((d) => d.cost !== null) && m.painted > 100 ? m : null; }, 30000, 500) || await moneyDays();
    const mismatch = [];
    for (const d of week.days) {
      const k = (await api('GET', `${hp}/kpis?from=${d.from}&to=${d.to}`)).json;
      if ((k?.cost_dkk ?? null) === null ? d.cost !== null : Math.abs(k.cost_dkk - d.cost) > 1e-6) mismatch.push(`${d.from}: ${d.cost} vs ${k?.cost_dkk}`);
      const t = k?.thermostat_estimate?.cost_dkk ?? null;
      if (t === null ? d.thermostat !== null : Math.abs(t - d.thermostat) > 1e-6) mismatch.push(`${d.from}: thermostat ${d.thermostat} vs ${t}`);
    }
    // The demo house reports its outdoor temperature: every day with power has an estimate.
    // In shadow mode the sentence claims no saving (the house's own thermostats heat).
    const shadow = await page.evaluate(() => !document.getElementById('mode-badge').hidden);
    check(week.compared === 'thermostat' && week.days.filter((d) => d.cost !== null).every((d) => d.thermostat !== null) &&
        (shadow ? /advice only, so this is no saving.*estimate of a thermostat was about/ : /A thermostat would have cost about/).test(week.summary),
      'money: each day is compared with the thermostat estimate of GET .../kpis', `${week.compared}; ${week.summary}`);
    check(week.days.length >= 1 && week.days.length <= 7 && week.bars === week.days.length && week.painted > 100 && mismatch.length === 0 &&
        /cost/.test(week.summary),
      'money: this week\'s daily bars are drawn from GET .../kpis of each day', `${week.days.length} days, ${week.painted} px; ${mismatch.join('; ') || week.summary}`);
    await act('show yesterday', () => page.click('label:has(input[name=money-period][value=yesterday])'));
    const yesterday = await until(async () => { const m = await moneyDays(); return m.days.length === 1 ? m : null; }, 10000, 300);
    check(!!yesterday && Date.parse(yesterday.days[0].to) - Date.parse(yesterday.days[0].from) >= 23 * 3600e3,
      'money: yesterday is one whole day', JSON.stringify(yesterday?.days));
    await act('show this month', () => page.click('label:has(input[name=money-period][value=month])'));
    const dayOfMonth = await page.evaluate(() => new Date(window.heatmpcDashboard.app.houseTime).getDate());
    const month = await until(async () => { const m = await moneyDays(); return m.kind === 'month' && m.days.length > 1 && m.bars === m.days.length ? m : null; }, 15000, 300);
    check(!!month && month.days.length === dayOfMonth, 'money: this month has a bar per day so far', `${month?.days.length} bars, day ${dayOfMonth}`);
    await page.click('label:has(input[name=money-period][value=week])').catch(() => {});
  }

  // --- issue 26: dark mode -----------------------------------------------------------------
  {
    const lightLum = await backgroundLuminance(page);
    const d = await openPage(`${base}/`, { colorScheme: 'dark' });
    await until(() => d.page.evaluate(() => window.heatmpcDashboard?.ready === true), 30000);
    const darkLum = await backgroundLuminance(d.page);
    const inkDark = await d.page.evaluate(() => getComputedStyle(document.documentElement).getPropertyValue('--chart-ink').trim());
    check(lightLum > 0.8 && darkLum < 0.15, 'under prefers-color-scheme: dark the page is dark (and light otherwise)',
      `background luminance ${lightLum.toFixed(2)} light, ${darkLum.toFixed(2)} dark; chart ink ${inkDark}`);
    await until(async () => (await d.page.evaluate(() => document.querySelectorAll('#tiles .tile-heat[data-value="true"], #tiles .tile-heat[data-value="false"]').length)) > 0, 20000, 300);
    const report = await contrastReport(d.page);
    const low = report.filter((r) => r.ratio < 4.5);
    check(report.length > 20 && low.length === 0, 'dark theme: every badge and muted text has contrast >= 4.5:1 (WCAG AA)',
      low.map((r) => `${r.what} ${r.ratio.toFixed(2)}`).join('; ') || `${report.length} elements, lowest ${Math.min(...report.map((r) => r.ratio)).toFixed(2)}`);
    await d.page.evaluate(() => window.scrollTo(0, 0));
    await d.page.screenshot({ path: path.join(artifacts, 'dashboard-dark.png'), fullPage: true });
    await d.page.setViewportSize({ width: 390, height: 844 });
    await sleep(800);
    await d.page.screenshot({ path: path.join(artifacts, 'dashboard-phone-dark.png'), fullPage: true });
    await d.context.close();
    // The toggle: dark on a light system, and back.
    await act('the theme toggle', () => page.click('#theme-toggle'));
    const toggled = await backgroundLuminance(page);
    await act('the theme toggle back', () => page.click('#theme-toggle'));
    const back = await backgroundLuminance(page);
    check(toggled < 0.15 && back > 0.8, 'the header\'s toggle switches to dark and back', `${toggled.toFixed(2)}, then ${back.toFixed(2)}`);
  }

  // --- issue 26: load time with 7 days of history ------------------------------------------
  {
    const file = (await api('GET', hp)).json;
    delete file.status;
    file.id = 'load-test';
    const created = (await api('POST', '/api/v1/houses', file, true)).status === 201;
    const lp = '/api/v1/houses/load-test';
    const t0 = Date.parse('2021-02-01T00:00:00Z') / 1000;
    const iso = (t) => new Date(t * 1000).toISOString().replace('.000Z', 'Z');
    let batch = []; let posted = created;
    for (let t = t0; t <= t0 + 7 * 86400; t += 900) {
      const rooms = {}; const valves = {};
      file.rooms.forEach((r, i) => { rooms[r.id] = 21 + 0.5 * Math.sin((2 * Math.PI * (t - t0)) / 86400 + i); valves[r.id] = (Math.floor(t / 900) + i) % 3 !== 0; });
      const on = Math.floor(t / 3600) % 2 === 0;
      batch.push({ time: iso(t), room_temperatures_c: rooms, outdoor_temperature_c: 2, solar_irradiance_w_m2: 0,
        supply_temperature_c: on ? 30 : 22, return_temperature_c: on ? 26 : 21, heat_pump_electric_power_w: on ? 800 : 0, valves_open: valves });
      if (batch.length === 96) { posted = posted && (await api('POST', `${lp}/measurements`, { samples: batch }, true)).status === 200; batch = []; }
    }
    if (batch.length) posted = posted && (await api('POST', `${lp}/measurements`, { samples: batch }, true)).status === 200;
    check(posted, 'a house with 7 days of 15-minute samples is created for the load measurement');
    const l = await openPage('about:blank');
    const started = Date.now();
    await l.page.goto(`${base}/#house=load-test`, { waitUntil: 'load' });
    await until(() => l.page.evaluate(() => window.heatmpcDashboard?.ready === true), 60000, 20);
    const readyMs = Date.now() - started;
    const before7 = await l.page.evaluate(() => window.heatmpcDashboard.refreshed.window || 0);
    const t7 = Date.now();
    await l.page.evaluate(() => document.querySelector('input[name=window][value="7d"]').click());
    await until(() => l.page.evaluate((b) => (window.heatmpcDashboard.refreshed.window || 0) > b, before7), 60000, 20);
    const sevenMs = Date.now() - t7;
    const drawn = (await chartState(l.page)).rooms;
    console.log(`# load time, 7 days of history (house load-test, ${file.rooms.length} rooms, 15-min samples): ` +
      `page ready ${readyMs} ms (navigation to every first request answered and drawn); ` +
      `7-day window ${sevenMs} ms (click to charts redrawn, ${drawn.points} times on the room chart)`);
    await l.context.close();
    await api('DELETE', lp, undefined, true);
  }

  // --- screenshots at both sizes; the page fits a phone -----------------------------------
  await act('the room chart goes back to the rooms off their band', () => page.click('#room-picker button[data-action="auto"]'));
  await windowRefreshed(page, () => selectWindow(page, '24h'));
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: path.join(artifacts, 'dashboard.png'), fullPage: true });
  await page.setViewportSize({ width: 390, height: 844 });
  await sleep(800);
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  check(overflow <= 1, 'nothing sticks out sideways on a 390 px phone screen', `${overflow} px`);
  const tileBoxes = await page.evaluate(() => [...document.querySelectorAll('#tiles .tile')].map((t) => t.getBoundingClientRect().toJSON()));
  check(tileBoxes.length === roomIds.length && tileBoxes.every((b) => b.width >= 140 && b.right <= 390) &&
      new Set(tileBoxes.map((b) => Math.round(b.top))).size <= Math.ceil(roomIds.length / 2),
    'on a phone the tiles sit two to a row, inside the screen', tileBoxes.map((b) => `${Math.round(b.width)}@${Math.round(b.left)}`).join(' '));
  await page.screenshot({ path: path.join(artifacts, 'dashboard-phone.png'), fullPage: true });
  console.log(`screenshots in ${artifacts}`);

  // --- a server that closes reads: the token asked once, refusals in words ---------------
  if (readBase) {
    const r = await openPage(`${readBase}/`);
    const asked = await until(() => r.page.evaluate(() => document.getElementById('token-dialog').open), 15000, 100);
    check(asked, 'a server that needs a token for reads: the page asks for it');
    await r.page.fill('#token-input', `${readToken}-wrong`);
    await r.page.click('#token-ok');
    const again = await until(async () => (await r.page.evaluate(() => document.getElementById('token-dialog').open)) &&
      (await text(r.page, '#token-error')), 15000, 100);
    check(!!again && /did not accept/.test(again) && !/Authorization|Bearer|<token>/i.test(again),
      'a wrong read token is answered in words and asked for again', again || 'no second request for the token');
    await r.page.fill('#token-input', readToken);
    await r.page.click('#token-ok');
    const readHouses = (await api('GET', '/api/v1/houses', undefined, true, readBase, readToken)).json;
    const name = await until(async () => (await text(r.page, '#house-name')) || null, 15000, 200);
    check(name === readHouses[0].name, 'with the read token the page shows the house', name || '');
    const prompts = await until(() => r.page.evaluate(() => document.getElementById('token-dialog').open), 12000, 200);
    const afterToken = r.requests.filter((q) => new URL(q.url).pathname.startsWith('/api/v1/') && !q.url.endsWith('/health'));
    const lastReads = afterToken.slice(-5);
    check(!prompts && lastReads.length > 0 && lastReads.every((q) => q.auth === `Bearer ${readToken}`),
      'the token is asked for once and sent with every read after', `${lastReads.length} reads, dialog open again: ${!!prompts}`);
    const readProblems = r.problems.filter((e) => !/status of 401|HTTP 401 for GET/.test(e));
    check(readProblems.length === 0, 'no console errors on the read-token server but the refused reads', readProblems.join(' | '));
    await r.context.close();
  } else {
    check(false, 'the read-token checks ran', 'HEATMPC_READ_URL and HEATMPC_READ_TOKEN are not set');
  }
} catch (e) {
  check(false, 'test ran to the end', e.stack || String(e));
} finally {
  if (mainContext) await mainContext.close();
  await browser.close();
}
console.log(failures ? `${failures} check(s) failed` : 'all checks passed');
process.exit(failures ? 1 : 0);
