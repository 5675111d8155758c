# Posts your own sensors to heatmpc every 15 minutes over MQTT (the body of POST
# .../measurements on <prefix>/<house>/measurements). States go as Home Assistant has them:
# "20.9" and "on"/"off" are accepted, "unavailable"/"unknown" count as no value.
blueprint:
  name: heatmpc - post measurements
  description: >-
    Publishes the room temperatures, the valves' states, the outdoor temperature and the
    heat pump's electric power from your entities to heatmpc, once per 15-minute slot.
  domain: automation
  input:
    prefix:
      name: heatmpc topic prefix
      description: heatmpc serve --mqtt-prefix (default heatmpc).
      default: heatmpc
      selector:
        text: {}
    house:
      name: heatmpc house id
      description: The house's id in heatmpc (GET /api/v1/houses).
      default: default
      selector:
        text: {}
    room_sensors:
      name: Room temperature sensors
      description: 'heatmpc room id -> temperature sensor, e.g. {"0.1": "sensor.living_room_temperature"}'
      selector:
        object: {}
    valve_sensors:
      name: Valve states (optional)
      description: 'heatmpc room id -> binary_sensor or switch of the valve; {} for none'
      default: {}
      selector:
        object: {}
    outdoor_sensor:
      name: Outdoor temperature sensor (optional)
      default: ""
      selector:
        entity:
          filter:
            - domain: sensor
    power_sensor:
      name: Heat pump electric power sensor, W (optional)
      default: ""
      selector:
        entity:
          filter:
            - domain: sensor
variables:
  prefix: !input prefix
  house: !input house
  room_sensors: !input room_sensors
  valve_sensors: !input valve_sensors
  outdoor_sensor: !input outdoor_sensor
  power_sensor: !input power_sensor
trigger:
  - platform: time_pattern
    minutes: "/15"
action:
  - service: mqtt.publish
    data:
      topic: "{{ prefix }}/{{ house }}/measurements"
      qos: 1
      retain: false
      payload: >-
        {% set rooms = namespace(t={}, v={}) %}
        {% for room, entity in room_sensors.items() %}
        {% set rooms.t = dict(rooms.t, **{room: states(entity)}) %}
        {% endfor %}
        {% for room, entity in valve_sensors.items() %}
        {% set rooms.v = dict(rooms.v, **{room: states(entity)}) %}
        {% endfor %}
        {% set body = {"time": utcnow().replace(second=0, microsecond=0).isoformat(),
                       "room_temperatures_c": rooms.t} %}
        {% if rooms.v %}{% set body = dict(body, valves_open=rooms.v) %}{% endif %}
        {% if outdoor_sensor %}{% set body = dict(body, outdoor_temperature_c=states(outdoor_sensor)) %}{% endif %}
        {% if power_sensor %}{% set body = dict(body, heat_pump_electric_power_w=states(power_sensor)) %}{% endif %}
        {{ body | to_json }}
mode: single
