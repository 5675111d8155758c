# Forwards heatmpc's SG-Ready relays to your two switches (profile "sg_ready"; BWP: state 1
# = relays 1:0 lock, 2 = 0:0 normal, 3 = 0:1 recommended on, 4 = 1:1 forced on).
blueprint:
  name: heatmpc - SG-Ready relays
  description: >-
    Switches the heat pump's two SG-Ready inputs as heatmpc commands them on
    <prefix>/<house>/actuation/heat_pump/relay_1 and relay_2 (retained ON/OFF).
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
    relay_1:
      name: SG-Ready relay 1
      selector:
        entity:
          filter:
            - domain: switch
    relay_2:
      name: SG-Ready relay 2
      selector:
        entity:
          filter:
            - domain: switch
trigger_variables:
  prefix: !input prefix
  house: !input house
variables:
  relay_1_entity: !input relay_1
  relay_2_entity: !input relay_2
trigger:
  - platform: mqtt
    topic: "{{ prefix }}/{{ house }}/actuation/heat_pump/relay_1"
    id: relay_1
  - platform: mqtt
    topic: "{{ prefix }}/{{ house }}/actuation/heat_pump/relay_2"
    id: relay_2
condition:
  - condition: template
    value_template: "{{ trigger.payload in ['ON', 'OFF'] }}"
action:
  - service: "switch.turn_{{ trigger.payload | lower }}"
    target:
      entity_id: "{{ relay_1_entity if trigger.id == 'relay_1' else relay_2_entity }}"
mode: queued
