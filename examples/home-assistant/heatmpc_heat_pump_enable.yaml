# Forwards heatmpc's heat-pump enable command to your switch (profiles "enable_relay" and
# "supply_setpoint"), and optionally the supply temperature setpoint to a number entity.
blueprint:
  name: heatmpc - heat pump enable and supply setpoint
  description: >-
    Switches the heat pump's enable input as heatmpc commands it on
    <prefix>/<house>/actuation/heat_pump/enable (retained ON/OFF) and sets the supply
    temperature from <prefix>/<house>/actuation/heat_pump/supply_temperature_c (C).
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
    enable:
      name: Heat pump enable switch
      selector:
        entity:
          filter:
            - domain: switch
    supply:
      name: Supply temperature setpoint (optional)
      description: A number entity taking the supply temperature in C; leave empty for none.
      default: ""
      selector:
        entity:
          filter:
            - domain: number
            - domain: input_number
trigger_variables:
  prefix: !input prefix
  house: !input house
variables:
  enable_entity: !input enable
  supply_entity: !input supply
trigger:
  - platform: mqtt
    topic: "{{ prefix }}/{{ house }}/actuation/heat_pump/enable"
    id: enable
  - platform: mqtt
    topic: "{{ prefix }}/{{ house }}/actuation/heat_pump/supply_temperature_c"
    id: supply
action:
  - choose:
      - conditions:
          - condition: template
            value_template: "{{ trigger.id == 'enable' and trigger.payload in ['ON', 'OFF'] }}"
        sequence:
          - service: "switch.turn_{{ trigger.payload | lower }}"
            target:
              entity_id: "{{ enable_entity }}"
      - conditions:
          - condition: template
            value_template: >-
              {{ trigger.id == 'supply' and supply_entity != '' and
                 trigger.payload | float(none) is not none }}
        sequence:
          - service: "{{ supply_entity.split('.')[0] }}.set_value"
            target:
              entity_id: "{{ supply_entity }}"
            data:
              value: "{{ trigger.payload | float }}"
mode: queued
