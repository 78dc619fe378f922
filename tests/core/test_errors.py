"""core/errors.py: each error carries its message and code, and pickles whole (it crosses from
a worker process to the parent)."""

from __future__ import annotations

import pickle

import pytest
from diffobs.core.errors import DiffobsError, InputFileError, SpecError, WriteError

ERRORS = [
    SpecError("spec.yaml:3", "noise.kind", "unknown kind 'pink'; accepted: 'gaussian'"),
    SpecError("", None, "a spec is a YAML mapping of keys"),
    InputFileError("runs/a.mcap", "cannot write here: Is a directory"),
    WriteError("runs/a.mcap", "cannot write (No space left on device) after 4,096 bytes"),
]


@pytest.mark.parametrize("error", ERRORS, ids=lambda e: type(e).__name__)
def test_errors_pickle_whole(error):
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is type(error)
    assert str(back) == str(error) and back.args == error.args
    assert vars(back) == vars(error)
    assert back.exit_code == (1 if isinstance(error, WriteError) else 2)
    assert isinstance(back, DiffobsError)


def test_messages_name_the_place_the_key_and_the_reason():
    assert str(ERRORS[0]) == "spec.yaml:3: noise.kind: unknown kind 'pink'; accepted: 'gaussian'"
    assert str(ERRORS[1]) == "a spec is a YAML mapping of keys"
    assert str(ERRORS[2]) == "runs/a.mcap: cannot write here: Is a directory"
    assert isinstance(ERRORS[0], ValueError) and isinstance(ERRORS[2], OSError)
