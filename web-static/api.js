// Talking to the heatmpc REST API (docs/api.md): JSON in and out, UTC ISO-8601 times, the
// bearer token (kept for the browser session only; sent with every call once known, for
// servers that close reads too), errors as ApiError with messages in words.

const TOKEN_KEY = 'heatmpc.token';

export class ApiError extends Error {
  // status: HTTP status (0 when the server could not be reached); code, field: from the
  // API's {"error": {"code", "message", "field"}} body when it sent one.
  // token: the token the request carried ('' for none), to tell a refusal of an old
  // token from one of the current.
  constructor(status, code, message, field, token = '') {
    super(message);
    this.status = status;
    this.code = code;
    this.field = field || null;
    this.token = token;
  }
}

export function getToken() {
  try { return sessionStorage.getItem(TOKEN_KEY) || ''; } catch { return ''; }
}

export function setToken(token) {
  try {
    if (token) sessionStorage.setItem(TOKEN_KEY, token);
    else sessionStorage.removeItem(TOKEN_KEY);
  } catch { /* storage disabled: the token lives until the next write prompt */ }
}

// Splits a JSON pointer (RFC 6901) into its unescaped tokens: "/rooms/0.1" -> ["rooms", "0.1"].
export function parsePointer(pointer) {
  if (typeof pointer !== 'string' || pointer === '') return [];
  if (pointer[0] !== '/') return [pointer];
  return pointer.slice(1).split('/').map((t) => t.replace(/~1/g, '/').replace(/~0/g, '~'));
}

export function isoUtc(date) {
  // The API wants seconds and a Z: 2021-01-04T06:15:00Z.
  return new Date(Math.floor(date.getTime() / 1000) * 1000).toISOString().replace('.000Z', 'Z');
}

async function request(method, path, body, { auth = false, signal } = {}) {
  const headers = { Accept: 'application/json' };
  const token = getToken();
  if (token) headers.Authorization = `Bearer ${token}`;
  else if (auth) throw new ApiError(401, 'token_required', 'A token is needed to change settings.', null);
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  let response;
  try {
    response = await fetch(path, {
      method, headers, signal, cache: 'no-store',
      body: body === undefined ? undefined : JSON.stringify(body),
    });
  } catch (e) {
    if (e.name === 'AbortError') throw e;
    throw new ApiError(0, 'unreachable', `The server cannot be reached (${e.message}).`, null);
  }
  const text = await response.text();
  let json = null;
  if (text) {
    try { json = JSON.parse(text); } catch { json = null; }
  }
  if (response.status === 401) {
    // The server's own message speaks HTTP ("needs 'Authorization: Bearer <token>'"); a
    // person needs to know whether a token was missing or not accepted.
    throw new ApiError(401, token ? 'token_refused' : 'token_required', token
      ? 'The server did not accept this token.'
      : 'The server needs a token for this.', null, token);
  }
  if (!response.ok) {
    const err = json && json.error ? json.error : {};
    throw new ApiError(response.status, err.code || `http_${response.status}`,
                       err.message || `The server could not answer (status ${response.status}).`, err.field);
  }
  if (json === null && text) throw new ApiError(response.status, 'bad_json', 'The server\'s answer was not JSON.', null);
  return json;
}

const enc = encodeURIComponent;

export function houseApi(houseId) {
  const base = `/api/v1/houses/${enc(houseId)}`;
  return {
    house: () => request('GET', base),
    setpoints: () => request('GET', `${base}/setpoints`),
    state: () => request('GET', `${base}/state`),
    budget: () => request('GET', `${base}/budget`),
    references: () => request('GET', `${base}/references`),
    schedule: () => request('GET', `${base}/schedule`),
    putSchedule: (rooms) => request('PUT', `${base}/schedule`, { rooms }, { auth: true }),
    putAway: (body) => request('PUT', `${base}/away`, body, { auth: true }),
    deleteAway: () => request('DELETE', `${base}/away`, undefined, { auth: true }),
    putReferences: (rooms) => request('PUT', `${base}/references`, { rooms }, { auth: true }),
    seriesCatalogue: () => request('GET', `${base}/history/series`),
    // The server caps the series per query (64 in the first server): ask in chunks of 32
    // and merge the answers into one {"series": {...}}.
    history: async (names, from, to) => {
      const chunks = [];
      for (let i = 0; i < names.length; i += 32) chunks.push(names.slice(i, i + 32));
      const answers = await Promise.all(chunks.map((chunk) => request('GET',
        `${base}/history?series=${chunk.map(enc).join(',')}&from=${enc(isoUtc(from))}&to=${enc(isoUtc(to))}`)));
      return { series: Object.assign({}, ...answers.map((a) => (a && a.series) || {})) };
    },
    kpis: (from, to) => request('GET', `${base}/kpis?from=${enc(isoUtc(from))}&to=${enc(isoUtc(to))}`),
    // Model versions and shadow mode (docs/identification.md).
    modelVersions: () => request('GET', `${base}/model/versions`),
    modelVersion: (v) => request('GET', `${base}/model/versions/${enc(v)}`),
    putActiveVersion: (version) => request('PUT', `${base}/model/active`, { version }, { auth: true }),
    putMode: (mode) => request('PUT', `${base}/mode`, { mode }, { auth: true }),
  };
}

export const listHouses = () => request('GET', '/api/v1/houses');
