// Checks Home Assistant MQTT discovery messages as the broker holds them against the rules
// of Home Assistant's MQTT discovery and entity documentation (the options each component
// takes and needs, the device classes and the units and state classes each allows), and
// checks that every state topic and template points at a field the bridge really publishes.
// This encodes Home Assistant's documented schema; it is not Home Assistant itself.
//
// usage: node ha_discovery_check.mjs RETAINED_FILE DISCOVERY_PREFIX HOUSE_ID ROOM_COUNT
// RETAINED_FILE: one retained message a line, "topic payload" (mosquitto_sub -v).
import { readFileSync } from 'node:fs';

const [file, prefix, house, roomCount] = process.argv.slice(2);
const problems = [];
const fail = (what) => problems.push(what);

const retained = new Map();
for (const line of readFileSync(file, 'utf8').split('\n')) {
  if (!line) continue;
  const space = line.indexOf(' ');
  retained.set(line.slice(0, space), line.slice(space + 1));
}

// Options every MQTT entity takes (availability, device, entity options).
const common = new Set([
  'availability', 'availability_mode', 'availability_template', 'availability_topic', 'device',
  'enabled_by_default', 'encoding', 'entity_category', 'entity_picture', 'icon',
  'json_attributes_template', 'json_attributes_topic', 'name', 'object_id', 'origin',
  'payload_available', 'payload_not_available', 'qos', 'unique_id', 'default_entity_id']);
const components = {
  sensor: {
    required: ['state_topic'],
    allowed: ['device_class', 'expire_after', 'force_update', 'last_reset_value_template',
      'options', 'state_class', 'state_topic', 'suggested_display_precision',
      'unit_of_measurement', 'value_template'],
  },
  binary_sensor: {
    required: ['state_topic'],
    allowed: ['device_class', 'expire_after', 'force_update', 'off_delay', 'payload_off',
      'payload_on', 'state_topic', 'value_template'],
  },
  climate: {
    required: [],
    allowed: ['action_template', 'action_topic', 'current_humidity_template',
      'current_humidity_topic', 'current_temperature_template', 'current_temperature_topic',
      'fan_mode_command_template', 'fan_mode_command_topic', 'fan_mode_state_template',
      'fan_mode_state_topic', 'fan_modes', 'initial', 'max_humidity', 'max_temp', 'min_humidity',
      'min_temp', 'mode_command_template', 'mode_command_topic', 'mode_state_template',
      'mode_state_topic', 'modes', 'optimistic', 'payload_off', 'payload_on',
      'power_command_template', 'power_command_topic', 'precision', 'preset_mode_command_template',
      'preset_mode_command_topic', 'preset_mode_state_topic', 'preset_mode_value_template',
      'preset_modes', 'retain', 'swing_mode_command_template', 'swing_mode_command_topic',
      'swing_mode_state_template', 'swing_mode_state_topic', 'swing_modes',
      'target_humidity_command_template', 'target_humidity_command_topic',
      'target_humidity_state_template', 'target_humidity_state_topic',
      'temperature_command_template', 'temperature_command_topic',
      'temperature_high_command_template', 'temperature_high_command_topic',
      'temperature_high_state_template', 'temperature_high_state_topic',
      'temperature_low_command_template', 'temperature_low_command_topic',
      'temperature_low_state_template', 'temperature_low_state_topic',
      'temperature_state_template', 'temperature_state_topic', 'temperature_unit', 'temp_step',
      'value_template'],
  },
  select: {
    required: ['command_topic', 'options'],
    allowed: ['command_template', 'command_topic', 'optimistic', 'options', 'retain',
      'state_topic', 'value_template'],
  },
  number: {
    required: ['command_topic'],
    allowed: ['command_template', 'command_topic', 'device_class', 'max', 'min', 'mode',
      'optimistic', 'payload_reset', 'retain', 'state_topic', 'step', 'unit_of_measurement',
      'value_template'],
  },
};
// Sensor device classes and the units Home Assistant accepts for those used here.
const sensorClasses = new Set(['apparent_power', 'aqi', 'area', 'atmospheric_pressure',
  'battery', 'blood_glucose_concentration', 'carbon_dioxide', 'carbon_monoxide', 'conductivity',
  'current', 'data_rate', 'data_size', 'date', 'distance', 'duration', 'energy',
  'energy_distance', 'energy_storage', 'enum', 'frequency', 'gas', 'humidity', 'illuminance',
  'irradiance', 'moisture', 'monetary', 'nitrogen_dioxide', 'nitrogen_monoxide', 'nitrous_oxide',
  'ozone', 'ph', 'pm1', 'pm10', 'pm25', 'power_factor', 'power', 'precipitation',
  'precipitation_intensity', 'pressure', 'reactive_power', 'signal_strength', 'sound_pressure',
  'speed', 'sulphur_dioxide', 'temperature', 'timestamp', 'volatile_organic_compounds',
  'volatile_organic_compounds_parts', 'voltage', 'volume', 'volume_flow_rate', 'volume_storage',
  'water', 'weight', 'wind_direction', 'wind_speed']);
const units = {
  temperature: ['°C', '°F', 'K'],
  power: ['mW', 'W', 'kW', 'MW', 'GW', 'TW'],
  energy: ['J', 'kJ', 'MJ', 'GJ', 'mWh', 'Wh', 'kWh', 'MWh', 'GWh', 'TWh', 'cal', 'kcal', 'Mcal',
    'Gcal'],
  irradiance: ['W/m²', 'BTU/(h⋅ft²)'],
};
const stateClassesAllowed = {
  energy: ['total', 'total_increasing'],
  monetary: ['total'],
};
const binaryClasses = new Set(['battery', 'battery_charging', 'carbon_monoxide', 'cold',
  'connectivity', 'door', 'garage_door', 'gas', 'heat', 'light', 'lock', 'moisture', 'motion',
  'moving', 'occupancy', 'opening', 'plug', 'power', 'presence', 'problem', 'running', 'safety',
  'smoke', 'sound', 'tamper', 'update', 'vibration', 'window']);
const climateModes = new Set(['auto', 'off', 'cool', 'heat', 'dry', 'fan_only']);
const climateActions = new Set(['off', 'preheating', 'heating', 'cooling', 'drying', 'idle',
  'fan', 'defrosting']);

// Resolves value_json.a.b['c'][0] in a payload; undefined when a step is missing.
function resolve(path, value) {
  const steps = [...path.matchAll(/\.([A-Za-z_][A-Za-z0-9_]*)|\['([^']*)'\]|\[(\d+)\]/g)];
  for (const s of steps) {
    if (value === null || value === undefined) return undefined;
    value = value[s[1] ?? s[2] ?? Number(s[3])];
  }
  return value;
}

function checkTemplate(where, template, topic, numeric) {
  if (typeof template !== 'string') return fail(`${where}: template is not a string`);
  if (!/^\{\{.*\}\}$/.test(template) && !/^[a-z_]+$/.test(template)) {
    return fail(`${where}: template ${template} is neither a Jinja expression nor a constant`);
  }
  const payload = retained.get(topic);
  if (payload === undefined) return fail(`${where}: nothing retained on ${topic}`);
  let json;
  try { json = JSON.parse(payload); } catch { return fail(`${where}: ${topic} is not JSON`); }
  const guarded = / if .* else None/.test(template);
  // The state is what comes before a guard's " if " (the condition may read any field).
  const valueEnd = guarded ? template.indexOf(' if ') : template.length;
  for (const m of template.matchAll(/value_json((?:\.[A-Za-z_][A-Za-z0-9_]*|\['[^']*'\]|\[\d+\])+)/g)) {
    const v = resolve(m[1], json);
    if (v === undefined && !guarded) fail(`${where}: ${m[0]} is not in ${topic}: ${payload.slice(0, 200)}`);
    if (numeric && m.index < valueEnd && v !== undefined && v !== null && typeof v !== 'number' && typeof v !== 'object') {
      fail(`${where}: ${m[0]} is ${JSON.stringify(v)}, not a number`);
    }
  }
}

const uniqueIds = new Set();
const counts = {};
const topicPattern = new RegExp(`^${prefix}/([a-z_]+)/([A-Za-z0-9_-]+/)?([A-Za-z0-9_-]+)/config$`);
for (const [topic, payload] of retained) {
  if (!topic.startsWith(prefix + '/')) continue;
  if (topic === `${prefix}/status`) continue;
  const m = topicPattern.exec(topic);
  if (!m) { fail(`${topic}: not <prefix>/<component>/[<node_id>/]<object_id>/config`); continue; }
  const component = m[1];
  const rules = components[component];
  if (!rules) { fail(`${topic}: component ${component} is not one heatmpc should announce`); continue; }
  counts[component] = (counts[component] ?? 0) + 1;
  let c;
  try { c = JSON.parse(payload); } catch { fail(`${topic}: payload is not JSON`); continue; }
  const where = `${topic}`;
  for (const key of Object.keys(c)) {
    if (!common.has(key) && !rules.allowed.includes(key)) fail(`${where}: unknown option ${key}`);
  }
  for (const key of rules.required) if (!(key in c)) fail(`${where}: missing ${key}`);
  if (!c.unique_id) fail(`${where}: no unique_id`);
  if (uniqueIds.has(c.unique_id)) fail(`${where}: unique_id ${c.unique_id} repeats`);
  uniqueIds.add(c.unique_id);
  if (!c.device || !Array.isArray(c.device.identifiers) || c.device.identifiers.length === 0) {
    fail(`${where}: device without identifiers`);
  } else if (c.device.identifiers[0] !== `heatmpc_${house}`) {
    fail(`${where}: not grouped under the house's device (${c.device.identifiers[0]})`);
  }
  if (!c.name) fail(`${where}: no name`);
  if (c.availability_topic !== 'heatmpc/status' || retained.get('heatmpc/status') !== 'online') {
    fail(`${where}: availability topic ${c.availability_topic} does not hold "online"`);
  }
  if (c.qos !== undefined && ![0, 1, 2].includes(c.qos)) fail(`${where}: qos ${c.qos}`);
  if (component === 'sensor') {
    if (c.device_class !== undefined && !sensorClasses.has(c.device_class)) {
      fail(`${where}: sensor device_class ${c.device_class}`);
    }
    if (c.state_class !== undefined && !['measurement', 'total', 'total_increasing'].includes(c.state_class)) {
      fail(`${where}: state_class ${c.state_class}`);
    }
    const allowedUnits = units[c.device_class];
    if (allowedUnits && !allowedUnits.includes(c.unit_of_measurement)) {
      fail(`${where}: unit ${c.unit_of_measurement} for ${c.device_class}`);
    }
    if (c.device_class === 'monetary' && !/^[A-Z]{3}$/.test(c.unit_of_measurement ?? '')) {
      fail(`${where}: monetary needs an ISO 4217 currency, not ${c.unit_of_measurement}`);
    }
    const stateClasses = stateClassesAllowed[c.device_class];
    if (stateClasses && c.state_class !== undefined && !stateClasses.includes(c.state_class)) {
      fail(`${where}: state_class ${c.state_class} with device_class ${c.device_class}`);
    }
    if (c.state_class && c.unit_of_measurement === undefined && c.device_class !== 'monetary') {
      fail(`${where}: a numeric state_class without a unit`);
    }
    checkTemplate(where, c.value_template, c.state_topic, c.unit_of_measurement !== undefined);
  }
  if (component === 'binary_sensor') {
    if (!binaryClasses.has(c.device_class)) fail(`${where}: binary_sensor device_class ${c.device_class}`);
    const outs = [...(c.value_template ?? '').matchAll(/'([A-Z]+)'/g)].map((x) => x[1]);
    for (const o of outs) if (o !== c.payload_on && o !== c.payload_off) fail(`${where}: template yields ${o}`);
    checkTemplate(where, c.value_template, c.state_topic, false);
  }
  if (component === 'climate') {
    for (const mode of c.modes ?? []) if (!climateModes.has(mode)) fail(`${where}: mode ${mode}`);
    if (!c.temperature_command_topic) fail(`${where}: no temperature_command_topic (target)`);
    if (!/^heatmpc\/[^/]+\/rooms\/[^/]+\/reference\/set$/.test(c.temperature_command_topic ?? '')) {
      fail(`${where}: command topic ${c.temperature_command_topic} is no reference command`);
    }
    if (!['C', 'F'].includes(c.temperature_unit)) fail(`${where}: temperature_unit ${c.temperature_unit}`);
    if (!(c.min_temp < c.max_temp)) fail(`${where}: min_temp ${c.min_temp} >= max_temp ${c.max_temp}`);
    const actions = [...(c.action_template ?? '').matchAll(/'([a-z_]+)'/g)].map((x) => x[1]);
    for (const a of actions) if (!climateActions.has(a)) fail(`${where}: action ${a}`);
    checkTemplate(where, c.temperature_state_template, c.temperature_state_topic, true);
    checkTemplate(where, c.current_temperature_template, c.current_temperature_topic, true);
    checkTemplate(where, c.action_template, c.action_topic, false);
    if (c.mode_state_topic) checkTemplate(where, c.mode_state_template, c.mode_state_topic, false);
  }
  if (component === 'select') {
    if (!Array.isArray(c.options) || c.options.length === 0) fail(`${where}: no options`);
    if (!/^heatmpc\/[^/]+\/mode\/set$/.test(c.command_topic ?? '')) {
      fail(`${where}: command topic ${c.command_topic} is no mode command`);
    }
    if (c.retain === true) fail(`${where}: a retained command is refused by heatmpc`);
    const outs = [...(c.value_template ?? '').matchAll(/'([a-z_]+)'/g)].map((x) => x[1]);
    for (const o of outs) if (!c.options.includes(o)) fail(`${where}: template yields ${o}, not an option`);
    checkTemplate(where, c.value_template, c.state_topic, false);
  }
}
const rooms = Number(roomCount);
if ((counts.climate ?? 0) !== rooms) fail(`${counts.climate ?? 0} climate entities for ${rooms} rooms`);
// Per room the valve and its relay command; the heat pump and its enable command (the
// default actuation profile, supply_setpoint and relays).
if ((counts.binary_sensor ?? 0) !== 2 * rooms + 3) fail(`${counts.binary_sensor ?? 0} binary sensors, expected ${2 * rooms + 3} (per room the valve and its command; the heat pump, its enable command, not following)`);
if ((counts.select ?? 0) !== 1) fail(`${counts.select ?? 0} select entities, expected 1 (mode)`);
if ((counts.sensor ?? 0) < 2 * rooms + 10) fail(`only ${counts.sensor ?? 0} sensors`);
if (problems.length) {
  console.error(problems.join('\n'));
  console.error(`${problems.length} problems`);
  process.exit(1);
}
console.log(`discovery ok: ${uniqueIds.size} entities (${JSON.stringify(counts)}), one device heatmpc_${house}`);
