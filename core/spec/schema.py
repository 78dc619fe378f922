"""The JSON Schema of the spec, as ``diffobs schema`` prints it."""

from __future__ import annotations

from .model import Spec


def spec_json_schema() -> dict:
    schema = Spec.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "diffobs experiment spec"
    schema["description"] = (
        "One YAML file describes one experiment (docs/spec.md). SI units: m, rad, s, kg. "
        "Angles may be numbers or arithmetic on numbers and pi, e.g. -pi/6."
    )
    return schema
