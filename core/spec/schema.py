"""The JSON Schema of the spec, as ``diffobs schema`` prints it."""

from __future__ import annotations

from .model import OBSERVERS, Spec


def spec_json_schema() -> dict:
    schema = Spec.model_json_schema()
    # The observer's union is chosen by a function (a missing kind is the paper's observer),
    # which pydantic cannot write as a mapping: it is written here, as for the other unions.
    mapping = {kind: f"#/$defs/{o.spec.__name__}" for kind, o in OBSERVERS.items()}
    schema["properties"]["observer"]["discriminator"] = {"propertyName": "kind", "mapping": mapping}
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "diffobs experiment spec"
    schema["description"] = (
        "One YAML file describes one experiment (docs/spec.md). SI units: m, rad, s, kg. "
        "Angles may be numbers or arithmetic on numbers and pi, e.g. -pi/6."
    )
    return schema
