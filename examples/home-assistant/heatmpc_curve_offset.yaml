# Forwards heatmpc's heating-curve offset to your heat pump's offset number entity (profile
# "heating_curve_offset": Nibe, Daikin Altherma, Vaillant via ebus, Panasonic via HeishaMon).
blueprint:
  name: heatmpc - heating curve offset
  description: >-
    Sets the heat pump's heating-curve offset (a number entity, K) as heatmpc commands it on
    <prefix>/<house>/actuation/heat_pump/curve_offset_k (retained).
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
    offset:
      name: Curve offset
      selector:
        entity:
          filter:
            - domain: number
            - domain: input_number
trigger_variables:
  prefix: !input prefix
  house: !input house
variables:
  offset_entity: !input offset
trigger:
  - platform: mqtt
    topic: "{{ prefix }}/{{ house }}/actuation/heat_pump/curve_offset_k"
condition:
  - condition: template
    value_template: "{{ trigger.payload | float(none) is not none }}"
action:
  - service: "{{ offset_entity.split('.')[0] }}.set_value"
    target:
      entity_id: !input offset
    data:
      value: "{{ trigger.payload | float }}"
mode: queued
