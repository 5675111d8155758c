# Forwards heatmpc's target for one room's own thermostat to your climate entity (profile
# "room_thermostats", docs/home-automation.md "Actuation"). One automation per room.
blueprint:
  name: heatmpc - room thermostat target
  description: >-
    Sets a room thermostat's target temperature as heatmpc commands it on
    <prefix>/<house>/actuation/rooms/<room>/target_c (retained, degrees C).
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
    room:
      name: heatmpc room id
      selector:
        text: {}
    thermostat:
      name: Room thermostat
      selector:
        entity:
          filter:
            - domain: climate
trigger_variables:
  prefix: !input prefix
  house: !input house
  room: !input room
trigger:
  - platform: mqtt
    topic: "{{ prefix }}/{{ house }}/actuation/rooms/{{ room }}/target_c"
condition:
  - condition: template
    value_template: "{{ trigger.payload | float(none) is not none }}"
action:
  - service: climate.set_temperature
    target:
      entity_id: !input thermostat
    data:
      temperature: "{{ trigger.payload | float }}"
mode: queued
