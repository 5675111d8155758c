#!/usr/bin/env python3
"""Checks the Home Assistant blueprints in a folder and prints the MQTT topics they use.

Each file must parse as YAML (python3-yaml, Debian's PyYAML, with Home Assistant's !input
tag) and follow the blueprint schema: a `blueprint:` block with name, `domain: automation`
and `input:` (each input a mapping with a selector), every `!input` naming a declared input,
a trigger and an action. Prints one line per topic, "sub TOPIC" for an MQTT trigger and
"pub TOPIC" for mqtt.publish, with {{ prefix }}, {{ house }} and {{ room }} replaced by
heatmpc, + and + (MQTT wildcards), for tests/server/blueprints_test.cc to compare with the
bridge's topic list. Exit status 1 and a message naming the file on any problem.

usage: blueprint_topics.py FOLDER
"""
import os
import re
import sys

import yaml


class Input:
    def __init__(self, name):
        self.name = name


class Loader(yaml.SafeLoader):
    pass


Loader.add_constructor("!input", lambda loader, node: Input(loader.construct_scalar(node)))


def walk(value):
    yield value
    if isinstance(value, dict):
        for v in value.values():
            yield from walk(v)
    elif isinstance(value, list):
        for v in value:
            yield from walk(v)


def topic_of(text, where):
    # Only the placeholders heatmpc's layout has; anything else in a topic is a mistake.
    text = text.replace("{{ prefix }}", "heatmpc").replace("{{ house }}", "+")
    text = text.replace("{{ room }}", "+")
    if "{" in text or "}" in text:
        raise ValueError(f"{where}: topic {text!r} has a template other than prefix/house/room")
    return text


def check(path):
    with open(path, encoding="utf-8") as f:
        doc = yaml.load(f, Loader=Loader)
    where = os.path.basename(path)
    if not isinstance(doc, dict) or not isinstance(doc.get("blueprint"), dict):
        raise ValueError(f"{where}: no blueprint: block")
    bp = doc["blueprint"]
    for key in ("name", "domain", "input"):
        if key not in bp:
            raise ValueError(f"{where}: blueprint.{key} missing")
    if bp["domain"] != "automation":
        raise ValueError(f"{where}: blueprint.domain is {bp['domain']!r}, not automation")
    inputs = bp["input"]
    if not isinstance(inputs, dict) or not inputs:
        raise ValueError(f"{where}: blueprint.input must be a non-empty mapping")
    for name, spec in inputs.items():
        if not isinstance(spec, dict) or not isinstance(spec.get("selector"), dict):
            raise ValueError(f"{where}: input {name} has no selector")
    for v in walk(doc):
        if isinstance(v, Input) and v.name not in inputs:
            raise ValueError(f"{where}: !input {v.name} is not declared")
    triggers = doc.get("trigger", doc.get("triggers"))
    actions = doc.get("action", doc.get("actions"))
    if not triggers or not actions:
        raise ValueError(f"{where}: needs trigger and action")
    topics = []
    for t in triggers:
        if t.get("platform", t.get("trigger")) == "mqtt":
            topics.append(("sub", topic_of(t["topic"], where)))
    for a in walk(actions):
        if isinstance(a, dict) and a.get("service", a.get("action")) == "mqtt.publish":
            topics.append(("pub", topic_of(a["data"]["topic"], where)))
    if not topics:
        raise ValueError(f"{where}: uses no heatmpc topic")
    return topics


def main():
    folder = sys.argv[1]
    files = sorted(f for f in os.listdir(folder) if f.endswith(".yaml"))
    if not files:
        print(f"no blueprints in {folder}", file=sys.stderr)
        return 1
    try:
        for name in files:
            for kind, topic in check(os.path.join(folder, name)):
                print(f"{kind} {topic} {name}")
    except (ValueError, KeyError, TypeError, yaml.YAMLError) as e:
        print(f"blueprint check: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
