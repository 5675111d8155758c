# Forwards heatmpc's command for one room's valve relay to your switch (profile "relays",
# docs/home-automation.md "Actuation"). One automation per room.
blueprint:
  name: heatmpc - room valve relay
  description: >-
    Switches a room's valve relay (a Shelly, a manifold controller channel) as heatmpc
    commands it on <prefix>/<house>/actuation/rooms/<room>/valve (retained ON/OFF).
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
      description: The room's id in the house file, e.g. 0.1.
      selector:
        text: {}
    relay:
      name: Valve relay
      description: The switch that opens the room's circuit.
      selector:
        entity:
          filter:
            - domain: switch
trigger_variables:
  prefix: !input prefix
  house: !input house
  room: !input room
trigger:
  - platform: mqtt
    topic: "{{ prefix }}/{{ house }}/actuation/rooms/{{ room }}/valve"
condition:
  # An empty payload clears the topic (profile changed, room deleted): nothing to do.
  - condition: template
    value_template: "{{ trigger.payload in ['ON', 'OFF'] }}"
action:
  - service: "switch.turn_{{ trigger.payload | lower }}"
    target:
      entity_id: !input relay
mode: queued
