"""An observer declares output fields of its own (docs/design.md §Declared fields): the
registry adds each as a column after the contract's and a field at the end of its
channel, with its unit; the plug-in's runs log them, every other observer's runs are what
they were, byte for byte; removing the plug-in restores the contract."""

from __future__ import annotations

import json
import math
from collections import namedtuple
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Literal

import declaring_observer
import numpy as np
import pytest
from diffobs.core import load_spec, run_spec, signals
from diffobs.core.sim.observers import register, unregister
from diffobs.core.spec.fields import ObserverSpec
from mcap.reader import make_reader
from pydantic import Field

SPEC = ["observer={kind: toy-declaring, bandwidth_hz: 5}", "checks=[]", "duration=0.5"]
CONTRACT = (signals.COLUMNS, {t: f for t, f in signals.CHANNELS.items()}, dict(signals.UNITS))


@pytest.fixture
def declaring() -> Iterator[str]:
    register(declaring_observer.OBSERVER)
    try:
        yield declaring_observer.KIND
    finally:
        unregister(declaring_observer.KIND)


def _raw_channels(path: Path) -> dict[str, tuple[bytes, list[bytes]]]:
    """topic → (its schema's bytes, its messages' bytes) of a run's contract channels."""
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        out: dict[str, tuple[bytes, list[bytes]]] = {}
        for schema, channel, message in reader.iter_messages():
            if schema is not None and schema.name.startswith("diffobs."):
                out.setdefault(channel.topic, (schema.data, []))[1].append(message.data)
    return out


def _channels(path: Path) -> dict[str, tuple[bytes, list[dict]]]:
    """topic → (its schema's bytes, its messages as JSON) of a run's contract channels."""
    return {t: (schema, [json.loads(m) for m in messages])
            for t, (schema, messages) in _raw_channels(path).items()}  # fmt: skip


def test_a_declared_field_is_a_new_column_and_channel_field(declaring):
    columns, channels, units = CONTRACT
    assert signals.COLUMNS == (*columns, "toy_gain", "toy_residual")
    assert signals.n_columns() == len(columns) + 2
    assert [signals.COL[c] for c in columns] == list(range(len(columns)))  # theirs kept
    assert signals.CHANNELS["/observer/estimate"][-1] == ("toy_gain", "toy_gain")
    assert signals.CHANNELS["/observer/error"][-1] == ("toy_residual", "toy_residual")
    assert signals.UNITS["toy_gain"] == "1/s" and signals.UNITS["toy_residual"] == "rad"
    assert all(signals.CHANNELS[t] == f for t, f in channels.items() if "/observer/" not in t)


def test_the_plug_ins_run_logs_its_fields_with_their_units(
    declaring, tmp_path, paper_open_loop_path
):
    path = tmp_path / "declaring.mcap"
    run_spec(load_spec(paper_open_loop_path, SPEC), path)
    got = _channels(path)
    schema, estimates = got["/observer/estimate"]
    assert json.loads(schema)["required"] == ["t", "v_hat", "omega_hat", "theta_hat", "toy_gain"]
    assert json.loads(schema)["properties"]["toy_gain"]["description"] == "[1/s]"
    assert json.loads(got["/observer/error"][0])["properties"]["toy_residual"] == {
        "type": "number", "description": "[rad]",
    }  # fmt: skip
    # ω_n = 2π·5 Hz in every message; θ_m − ξ_θ, with ξ_θ the logged θ̂, exactly
    assert {m["toy_gain"] for m in estimates} == {2.0 * math.pi * 5.0}
    theta_m = np.array([m["theta"] for m in got["/robot/measurement"][1]])
    theta_hat = np.array([m["theta_hat"] for m in estimates])
    residual = np.array([m["toy_residual"] for m in got["/observer/error"][1]])
    assert len(residual) == 501 and np.array_equal(residual, theta_m - theta_hat)
    assert np.abs(residual[1:]).max() > 0  # the tracker lags the noisy θ_m


def test_other_observers_runs_are_unchanged_byte_for_byte(tmp_path, paper_open_loop_path):
    """A shipped observer's run with the plug-in registered against one without: the same
    schemas and messages (the plug-in's fields are absent from its channels)."""
    spec = ["checks=[]", "duration=0.5"]
    for kind in ("immersion-invariance", "ekf"):
        alone = tmp_path / f"{kind}-alone.mcap"
        run_spec(load_spec(paper_open_loop_path, [*spec, f"observer.kind={kind}"]), alone)
        register(declaring_observer.OBSERVER)
        try:
            beside = tmp_path / f"{kind}-beside.mcap"
            run_spec(load_spec(paper_open_loop_path, [*spec, f"observer.kind={kind}"]), beside)
        finally:
            unregister(declaring_observer.KIND)
        assert _raw_channels(beside) == _raw_channels(alone), kind


def test_removing_the_plug_in_restores_the_contract(declaring):
    unregister(declaring)
    columns, channels, units = CONTRACT
    assert signals.COLUMNS == columns and signals.n_columns() == len(columns)
    assert signals.CHANNELS == channels and signals.UNITS == units
    assert "toy_gain" not in signals.COL
    register(declaring_observer.OBSERVER)  # for the fixture to remove


@pytest.mark.parametrize(
    "declared, message",
    [
        ({"theta_hat": ("/observer/estimate", "rad")}, "a contract column already"),
        ({"toy_gain": ("/robot/state", "1")}, "its topic is one of"),
        ({"Toy-Gain": ("/observer/estimate", "1")}, "a lowercase name"),
        ({"toy_gain": ("/observer/estimate", "")}, "its unit is a non-empty string"),
    ],
)
def test_a_bad_declaration_is_refused_and_changes_nothing(declared, message):
    with pytest.raises(ValueError, match=message):
        signals.declare_fields(declared)
    assert signals.COLUMNS == CONTRACT[0]


class ToyOtherSpec(ObserverSpec):
    kind: Literal["toy-other"]
    bandwidth_hz: float = Field(gt=0)


ToyOtherParams = namedtuple("ToyOtherParams", declaring_observer.ToyDeclaringParams._fields)


def test_two_observers_declaring_one_field_otherwise_are_refused(declaring):
    other = replace(
        declaring_observer.OBSERVER,
        kind="toy-other",
        spec=ToyOtherSpec,
        params_type=ToyOtherParams,
        declares={"toy_gain": ("/observer/estimate", "rad")},
    )
    with pytest.raises(
        ValueError, match="'toy_gain' is declared by observer 'toy-declaring' already"
    ):
        register(other)
    assert signals.UNITS["toy_gain"] == "1/s"


def test_the_facade_gives_the_row_as_it_is_now(declaring):
    import diffobs.core as core

    assert core.COLUMNS[-2:] == ("toy_gain", "toy_residual")
    unregister(declaring)
    assert core.COLUMNS == CONTRACT[0]
    register(declaring_observer.OBSERVER)
