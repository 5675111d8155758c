// A local HTTP server standing in for Energi Data Service and Open-Meteo in the forecast
// fetchers' tests: it serves the recorded-format responses of tests/fixtures/forecasts/
// and logs every request. Loopback only; prints "listening PORT" when ready.
//   GET /dataset/DayAheadPrices?...  the DK1 quarter-hour prices (or what the mode says)
//   GET /v1/forecast?...             the Lyngby hourly forecast
//   GET /_mode?prices=M&weather=M    M: ok, http400, http500, malformed
// usage: node fixture_server.mjs FIXTURE_DIR REQUEST_LOG
import { appendFileSync, readFileSync } from 'node:fs';
import { createServer } from 'node:http';
import { join } from 'node:path';

const [dir, log] = process.argv.slice(2);
const modes = { prices: 'ok', weather: 'ok' };
const files = {
  prices: { ok: 'eds_dayaheadprices_dk1_2025-10-01.json', http400: 'eds_error_400.json' },
  weather: { ok: 'open_meteo_forecast_lyngby_2025-09-30.json', http400: 'open_meteo_error_400.json' },
};

function answer(res, kind) {
  const mode = modes[kind];
  if (mode === 'http500') {
    res.writeHead(500, { 'Content-Type': 'text/plain' });
    return res.end('Internal Server Error');
  }
  if (mode === 'malformed') {
    res.writeHead(200, { 'Content-Type': 'application/json' });
    return res.end('{"records": [');
  }
  const body = readFileSync(join(dir, files[kind][mode === 'http400' ? 'http400' : 'ok']));
  res.writeHead(mode === 'http400' ? 400 : 200, { 'Content-Type': 'application/json; charset=utf-8' });
  res.end(body);
}

const server = createServer((req, res) => {
  const url = new URL(req.url, 'http://localhost');
  if (url.pathname === '/_mode') {
    for (const kind of ['prices', 'weather']) {
      if (url.searchParams.has(kind)) modes[kind] = url.searchParams.get(kind);
    }
    res.writeHead(200, { 'Content-Type': 'application/json' });
    return res.end(JSON.stringify(modes));
  }
  appendFileSync(log, `${req.method} ${req.url} ${req.headers['user-agent'] ?? ''}\n`);
  if (url.pathname === '/dataset/DayAheadPrices') return answer(res, 'prices');
  if (url.pathname === '/v1/forecast') return answer(res, 'weather');
  res.writeHead(404, { 'Content-Type': 'text/plain' });
  res.end('not found');
});
server.listen(0, '127.0.0.1', () => console.log(`listening ${server.address().port}`));
