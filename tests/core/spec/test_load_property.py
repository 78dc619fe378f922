"""Property test of the spec loader (Hypothesis): random YAML documents and random mutations
of the shipped specs raise only SpecError, never anything else, and never execute a thing.

2000 examples each in `make test`; `-m slow` runs 20 000 more."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest
import yaml
from diffobs.core import SpecError, load_experiment
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

EXPERIMENTS = Path(__file__).resolve().parents[3] / "experiments"
SHIPPED = sorted(p for p in EXPERIMENTS.glob("*.yaml"))
EXAMPLES = int(os.environ.get("DIFFOBS_HYPOTHESIS_EXAMPLES", "500"))
FAST = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
SLOW = settings(FAST, max_examples=20_000)

# A file that a spec value would create if diffobs ever executed it: in a folder of this
# process's own, checked after every load.
MARKER = Path(tempfile.mkdtemp(prefix="diffobs-property-")) / "executed"

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=20),
    st.sampled_from(
        [
            "pi",
            "-pi/6",
            f"__import__('os').system('touch {MARKER}')",
            "1e-4",
            "gaussian",
            "none",
            "position-feedback",
            "output-feedback",
            "excitation",
            ".nan",
            "{",
            "]",
        ]
    ),
)
documents = st.recursive(
    scalars,
    lambda inner: (
        st.lists(inner, max_size=4)
        | st.dictionaries(
            st.one_of(
                st.text(max_size=12),
                st.sampled_from(
                    [
                        "name",
                        "duration",
                        "seed",
                        "noise",
                        "observer",
                        "controller",
                        "kind",
                        "checks",
                        "variants",
                        "sweep",
                        "monte_carlo",
                        "extends",
                        "integrator",
                        "dt",
                    ]
                ),
            ),
            inner,
            max_size=5,
        )
    ),
    max_leaves=20,
)
KEYS = [
    "duration",
    "seed",
    "integrator.dt",
    "log.rate_hz",
    "observer.a1",
    "observer.friction",
    "noise",
    "noise.kind",
    "noise.std",
    "noise.targets",
    "controller.kind",
    "initial.r_v",
    "initial.theta",
    "checks",
    "name",
    "robot",
    "friction.alpha1",
    "sweep",
    "variants",
    "monte_carlo",
    "extends",
    "observer.kind",
    "controller.gains.K_I",
    "controller.band_hz",
    "controller.rms.u2",
]


def _load(path: Path, overrides=()) -> None:
    try:
        load_experiment(path, overrides)
    except SpecError:
        pass
    assert not MARKER.exists(), "a spec value was executed"


def _random_document(tmp_path_factory, document) -> None:
    path = tmp_path_factory.mktemp("h") / "spec.yaml"
    try:
        text = yaml.safe_dump(document, allow_unicode=True)
    except yaml.YAMLError:
        return
    path.write_text(text, encoding="utf-8")
    _load(path)


def _mutated(tmp_path_factory, base: Path, key: str, value) -> None:
    try:
        text = yaml.safe_dump(value, default_flow_style=True, allow_unicode=True).strip()
    except yaml.YAMLError:
        return
    text = text.removesuffix("\n...").strip()
    folder = tmp_path_factory.mktemp("m")
    copy = folder / base.name
    copy.write_text(base.read_text(encoding="utf-8"), encoding="utf-8")
    for sibling in SHIPPED:  # what an `extends:` may point at
        (folder / sibling.name).write_text(sibling.read_text(encoding="utf-8"), encoding="utf-8")
    _load(copy, [f"{key}={text}"])


@FAST
@given(document=documents)
def test_random_documents_raise_only_spec_errors(tmp_path_factory, document):
    _random_document(tmp_path_factory, document)


@pytest.mark.slow
@FAST
@given(base=st.sampled_from(SHIPPED), key=st.sampled_from(KEYS), value=documents)
def test_mutated_shipped_specs_raise_only_spec_errors(tmp_path_factory, base, key, value):
    _mutated(tmp_path_factory, base, key, value)


@pytest.mark.slow
@SLOW
@given(document=documents)
def test_random_documents_many(tmp_path_factory, document):
    _random_document(tmp_path_factory, document)


# The slow run's 20 000 mutations, a shard per shipped spec, so a parallel session spreads them
# over its workers (one test of them all took a worker for nine minutes).
PER_SPEC = settings(SLOW, max_examples=-(-SLOW.max_examples // len(SHIPPED)))


@pytest.mark.slow
@pytest.mark.parametrize("base", SHIPPED, ids=[p.stem for p in SHIPPED])
@PER_SPEC
@given(key=st.sampled_from(KEYS), value=documents)
def test_mutated_shipped_specs_many(tmp_path_factory, base, key, value):
    _mutated(tmp_path_factory, base, key, value)
