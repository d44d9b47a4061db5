#!/usr/bin/env python3
"""Checks a swarm recording with readers independent of ours: the official `mcap` package
(which checks the chunk and data CRCs) and `jsonschema`.

Usage: check_mcap.py FILE.mcap

Every message must validate against its channel's schema; the channels and schema names
must be the ones Foxglove and our own reader expect; `/scene` must hold the arena and one
entity per body, named by the body's stable id, at the positions `/bodies` gives at the
same time. Prints one JSON line of counts on success, exits 1 naming the first failure.
"""

import json
import sys

import jsonschema
from mcap.reader import make_reader

EXPECTED = {
    "/arena": "swarm.Arena",
    "/bodies": "swarm.Frame",
    "/detections": "swarm.Detection",
    "/resolution": "swarm.Resolution",
    "/scene": "foxglove.SceneUpdate",
    "/detectors": "swarm.Detectors",
}


def fail(message):
    print(f"check_mcap: {message}", file=sys.stderr)
    sys.exit(1)


def main(path):
    validators = {}
    counts = {topic: 0 for topic in EXPECTED}
    bodies_at = {}
    scenes = []
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        if summary is None:
            fail("no summary section")
        topics = {c.topic: c for c in summary.channels.values()}
        if sorted(topics) != sorted(EXPECTED):
            fail(f"channels {sorted(topics)}, expected {sorted(EXPECTED)}")
        for topic, channel in topics.items():
            schema = summary.schemas[channel.schema_id]
            if schema.name != EXPECTED[topic]:
                fail(f"{topic}: schema {schema.name}, expected {EXPECTED[topic]}")
            if schema.encoding != "jsonschema" or channel.message_encoding != "json":
                fail(f"{topic}: encodings {schema.encoding}/{channel.message_encoding}")
            doc = json.loads(schema.data)
            jsonschema.Draft202012Validator.check_schema(doc)
            if not doc.get("required") or not doc.get("description"):
                fail(f"{topic}: the schema has no required fields or no description")
            validators[channel.id] = (topic, jsonschema.Draft202012Validator(doc))
        for _schema, channel, message in reader.iter_messages():
            topic, validator = validators[channel.id]
            value = json.loads(message.data)
            errors = sorted(validator.iter_errors(value), key=lambda e: list(e.path))
            if errors:
                fail(f"{topic} at {message.log_time} ns: {errors[0].message} at {list(errors[0].path)}")
            counts[topic] += 1
            if topic == "/bodies":
                bodies_at[message.log_time] = value["bodies"]
            elif topic == "/scene":
                scenes.append((message.log_time, value))
    checked = 0
    for time, scene in scenes:
        ids = [e["id"] for e in scene["entities"]]
        if ids[0] != "arena":
            fail(f"/scene at {time} ns: first entity {ids[0]}, expected arena")
        bodies = bodies_at.get(time)
        if bodies is None:
            fail(f"/scene at {time} ns: no /bodies message at the same time")
        if ids[1:] != [f"body {b['id']}" for b in bodies]:
            fail(f"/scene at {time} ns: entities {ids[1:]} are not the bodies of /bodies")
        for entity, body in zip(scene["entities"][1:], bodies):
            robot = entity["cylinders"][-1] if not body["carrying"] else entity["cylinders"][-2]
            p = robot["pose"]["position"]
            if abs(p["x"] - body["x"]) > 1e-9 or abs(p["y"] - body["y"]) > 1e-9:
                fail(f"/scene at {time} ns: {entity['id']} at ({p['x']}, {p['y']}), /bodies says ({body['x']}, {body['y']})")
            checked += 1
    print(json.dumps({"messages": counts, "scene_bodies_checked": checked}))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        fail("usage: check_mcap.py FILE.mcap")
    main(sys.argv[1])
