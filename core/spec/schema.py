"""The JSON Schema of a spec file, as ``diffobs schema`` prints it: one run's keys and an
experiment's (``extends``, ``variants``, ``sweep``, ``monte_carlo``, ``tradeoff``), so that an
editor validates every shipped spec as ``diffobs validate`` would shape it."""

from __future__ import annotations

from .experiment import MonteCarlo
from .model import OBSERVERS, Spec
from .tradeoff import Tradeoff

_EXPERIMENT_KEYS = {
    "extends": {
        "type": "string",
        "description": "the spec this file patches: a path beside this file, or a shipped "
        "spec's name (diffobs examples)",
    },
    "variants": {
        "type": "object",
        "description": "variant name → a patch over the base spec (any of the spec's keys); the "
        "base itself runs as 'base'",
        "propertyNames": {"pattern": "^[a-z0-9-]+$"},
        "additionalProperties": {"type": "object"},
    },
    "sweep": {
        "type": "object",
        "description": "dotted key → the list of its values: a grid crossed with the variants",
        "additionalProperties": {"type": "array", "minItems": 1},
    },
}


def spec_json_schema() -> dict:
    """The schema of a spec file: a whole spec (``else``), or, for a file that ``extends``
    another, a patch of it (``then``); the keys' definitions under ``$defs``."""
    schema = Spec.model_json_schema()
    # The observer's union is chosen by a function (a missing kind is the paper's observer),
    # which pydantic cannot write as a mapping: it is written here, as for the other unions.
    mapping = {kind: f"#/$defs/{o.spec.__name__}" for kind, o in OBSERVERS.items()}
    schema["properties"]["observer"]["discriminator"] = {"propertyName": "kind", "mapping": mapping}
    monte_carlo = MonteCarlo.model_json_schema()
    schema.setdefault("$defs", {}).update(monte_carlo.pop("$defs", {}))
    schema["$defs"]["MonteCarlo"] = monte_carlo
    tradeoff = Tradeoff.model_json_schema()
    schema["$defs"].update(tradeoff.pop("$defs", {}))
    schema["$defs"]["Tradeoff"] = tradeoff
    schema["properties"].update(_EXPERIMENT_KEYS)
    schema["properties"]["tradeoff"] = {
        "$ref": "#/$defs/Tradeoff",
        "description": "each estimator over its own settings, from one start: a noise-free "
        "twin and noisy runs a setting (docs/design.md §Trade-off study)",
    }
    schema["properties"]["monte_carlo"] = {
        "$ref": "#/$defs/MonteCarlo",
        "description": "N runs of the base spec, drawn (docs/design.md §Monte Carlo)",
    }
    # A file that extends another is a patch: its mappings are merged key by key over the
    # other's, so only its top-level keys are checked here (diffobs validate checks the
    # merged whole).
    patch = {
        "type": "object",
        "propertyNames": {"enum": list(schema["properties"])},
        "properties": {
            **{k: schema["properties"][k] for k in (*_EXPERIMENT_KEYS, "monte_carlo")},
            # a patch of the study it extends: its keys are merged too
            "tradeoff": {"type": "object", "propertyNames": {"enum": list(Tradeoff.model_fields)}},
        },
    }
    whole = {k: v for k, v in schema.items() if k != "$defs"}
    schema = {
        "type": "object",
        "$defs": schema.get("$defs", {}),
        "if": {"type": "object", "required": ["extends"]},
        "then": patch,
        "else": whole,
    }
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "diffobs experiment spec"
    schema["description"] = (
        "One YAML file describes one experiment (docs/spec.md). SI units: m, rad, s, kg. "
        "Angles may be numbers or arithmetic on numbers and pi, e.g. -pi/6. A file with "
        "`extends` is a patch of the spec it names: only its top-level keys are checked here."
    )
    return schema
