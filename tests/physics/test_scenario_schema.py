"""The scenario JSON Schema for editors (``spacecraft-sim schema``, ``scenarios/scenario.schema.json``):
the committed file is what the models give, and every shipped scenario validates against it -- with
``jsonschema`` when it is installed, else with the small validator below (the keywords pydantic
emits), which shares no code with the loader."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest
import yaml

from spacecraft_sim.scenario import json_schema

ROOT = Path(__file__).resolve().parents[2]
SCHEMA_FILE = ROOT / "scenarios" / "scenario.schema.json"
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))


def _errors(value: Any, schema: dict[str, Any], root: dict[str, Any], path: str = "") -> list[str]:
    """Draft 2020-12, the subset of keywords in the schema (an unknown keyword fails the test)."""
    known = {"$schema", "title", "description", "default", "$defs", "$ref", "anyOf", "oneOf", "const", "enum",
             "type", "properties", "required", "additionalProperties", "items", "minItems", "maxItems"}
    assert set(schema) <= known, set(schema) - known
    if "$ref" in schema:
        name = schema["$ref"].removeprefix("#/$defs/")
        return _errors(value, root["$defs"][name], root, path)
    out: list[str] = []
    if "anyOf" in schema and not any(not _errors(value, s, root, path) for s in schema["anyOf"]):
        out.append(f"{path}: matches none of anyOf")
    if "oneOf" in schema and sum(not _errors(value, s, root, path) for s in schema["oneOf"]) != 1:
        out.append(f"{path}: does not match exactly one of oneOf")
    if "const" in schema and value != schema["const"]:
        out.append(f"{path}: is not {schema['const']!r}")
    if "enum" in schema and value not in schema["enum"]:
        out.append(f"{path}: is not one of {schema['enum']}")
    kind = schema.get("type")
    checks = {"object": lambda v: isinstance(v, dict), "array": lambda v: isinstance(v, list),
              "string": lambda v: isinstance(v, str), "boolean": lambda v: isinstance(v, bool),
              "null": lambda v: v is None,
              "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
              "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)}
    if kind is not None and not checks[kind](value):
        return [*out, f"{path}: is not of type {kind}"]
    if isinstance(value, dict):
        props = schema.get("properties", {})
        out += [f"{path}.{k}: required" for k in schema.get("required", []) if k not in value]
        for k, v in value.items():
            if k in props:
                out += _errors(v, props[k], root, f"{path}.{k}")
            elif schema.get("additionalProperties") is False:
                out.append(f"{path}.{k}: not allowed")
    if isinstance(value, list):
        if "minItems" in schema and len(value) < schema["minItems"]:
            out.append(f"{path}: fewer than {schema['minItems']} items")
        if "maxItems" in schema and len(value) > schema["maxItems"]:
            out.append(f"{path}: more than {schema['maxItems']} items")
        if "items" in schema:
            for i, v in enumerate(value):
                out += _errors(v, schema["items"], root, f"{path}[{i}]")
    return out


def schema_errors(value: Any, schema: dict[str, Any]) -> list[str]:
    try:
        import jsonschema
    except ImportError:
        return _errors(value, schema, schema)
    return [e.message for e in jsonschema.Draft202012Validator(schema).iter_errors(value)]


def test_the_committed_schema_is_what_the_models_give():
    assert json.loads(SCHEMA_FILE.read_text()) == json_schema(), (
        "scenarios/scenario.schema.json is stale: spacecraft-sim schema > scenarios/scenario.schema.json")


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.name for p in SCENARIOS])
def test_every_shipped_scenario_validates(path):
    assert len(SCENARIOS) >= 10
    assert schema_errors(yaml.safe_load(path.read_text()), json_schema()) == []


def test_the_arrs_geometry_file_is_a_surface_model_of_the_schema():
    schema = json_schema()
    data = yaml.safe_load((ROOT / "scenarios" / "surfaces" / "arrs.yaml").read_text())
    assert schema_errors(data, {"$defs": schema["$defs"], **schema["$defs"]["SurfaceSpec"]}) == []


def _arrs() -> dict[str, Any]:
    return yaml.safe_load((ROOT / "scenarios" / "arrs.yaml").read_text())


@pytest.mark.parametrize("edit", [
    lambda d: d["orbit"].__setitem__("bogus", 1),                       # an unknown key
    lambda d: d.pop("spacecraft"),                                      # a missing section
    lambda d: d["environment"].__setitem__("magnetic_field", "igrf99"),  # not one of the choices
    lambda d: d.__setitem__("seed", 1.5),                               # not a whole number
    lambda d: d["spacecraft"].__setitem__("surfaces", {"parts": [{"type": "sphere", "radius": 1}]}),
    lambda d: d["spacecraft"]["inertia"]["value"].pop(),                # a 2 x 3 inertia
], ids=["unknown key", "missing section", "choice", "integer", "part type", "shape"])
def test_the_schema_refuses_what_the_loader_refuses(edit):
    d = copy.deepcopy(_arrs())
    edit(d)
    assert schema_errors(d, json_schema()) != []
