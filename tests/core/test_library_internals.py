"""The private parts of the libraries diffobs leans on, each named, so that a version which
changes one fails here saying which, rather than somewhere deep in a run. pyproject.toml bounds
each library at the versions this was tested with (docs/design.md §Library internals)."""

from __future__ import annotations

import importlib

import pytest

# (module, attribute path, where diffobs uses it and what for)
INTERNALS = [
    ("numba.core.caching", "CompileResultCacheImpl._locator_classes",
     "core/sim/numba_jit.py: the folder-stamped cache locators of diffobs's own functions"),
    ("numba.core.caching", "FunctionCache._impl_class",
     "core/sim/numba_jit.py: _PackageCache's cache implementation"),
    ("numba.core.caching", "Cache._load_overload",
     "core/sim/numba_jit.py: loading cached code without refreshing the target context"),
    ("numba.core.caching", "Cache._guard_against_spurious_io_errors",
     "core/sim/numba_jit.py: the same guard numba's own load takes"),
    ("numba.core.runtime", "rtsys.initialize",
     "core/sim/numba_jit.py: NRT initialised before a cached load"),
    ("numba.core.event", "install_listener",
     "core/runs/warm_up.py: a cache miss seen before anything compiles (numba:compile)"),
    ("numba.core.event", "Listener.on_start", "core/runs/warm_up.py: the listener it installs"),
    ("diffobs.core.spec.model", "Spec.__pydantic_fields__",
     "core/spec/model.py: the spec's observer union rebuilt when an observer registers"),
    ("mcap.data_stream", "RecordBuilder.end",
     "core/record/writer.py: records serialised in bulk"),
    ("mcap.data_stream", "RecordBuilder.count",
     "core/record/writer.py: the summary's offsets"),
    ("mcap.data_stream", "ReadDataStream",
     "core/record/scan.py, core/record/summary.py: records parsed from a chunk's bytes"),
    ("mcap.writer", "MCAP0_MAGIC", "core/record/writer.py: the file's magic"),
]  # fmt: skip


@pytest.mark.parametrize("module, path, use", INTERNALS, ids=[f"{m}.{p}" for m, p, _ in INTERNALS])
def test_the_private_api_is_there(module, path, use):
    value = importlib.import_module(module)
    for part in path.split("."):
        assert hasattr(value, part), f"{module}.{path} is gone; diffobs uses it in {use}"
        value = getattr(value, part)


def test_the_spec_fields_pydantic_holds_are_the_ones_rebuilt():
    """``_rebuild`` replaces the ``observer`` and ``initial`` entries of the class's own field
    dict: pydantic must still keep the fields there, as FieldInfo."""
    from diffobs.core.spec.model import Spec
    from pydantic.fields import FieldInfo

    fields = Spec.__pydantic_fields__
    assert isinstance(fields["observer"], FieldInfo) and isinstance(fields["initial"], FieldInfo)
    assert fields is Spec.__pydantic_fields__ and set(fields) == set(Spec.model_fields)


def test_diffobs_functions_use_the_folder_stamped_locator():
    """A compiled function of core/sim/ finds its cache through the folder-stamped locator;
    numba's own functions keep numba's locators (the list numba ships is not patched)."""
    from diffobs.core.sim import numba_jit, plant
    from numba.core import caching

    locator = plant.plant_rates._cache._impl.locator
    assert type(locator).__name__.startswith("FolderStamped"), type(locator)
    assert not any(
        c.__name__.startswith("FolderStamped")
        for c in caching.CompileResultCacheImpl._locator_classes
    )
    assert numba_jit._PackageCache._impl_class is numba_jit._FolderCacheImpl


def _twice(x):
    return 2.0 * x


def test_without_numbas_internals_the_cached_code_loads_as_numba_loads_it(monkeypatch):
    """The fallback of the cached load: with ``rtsys.initialize`` missing, numba's own
    ``load_overload`` loads the same compiled function from the on-disk cache."""
    from diffobs.core.sim import numba_jit

    twice = numba_jit.jit(_twice)
    assert twice(1.5) == 3.0  # compiled (or loaded) and saved to the cache
    (sig,) = twice.signatures
    assert twice._cache._cache_file._index_path.endswith(".nbi")  # _PackageCache.save_overload
    fast = numba_jit._load_compiled(twice._cache, sig, twice.targetctx)
    monkeypatch.setattr(numba_jit, "rtsys", object())
    slow = numba_jit._load_compiled(twice._cache, sig, twice.targetctx)
    assert fast is not None and slow is not None
    assert fast.signature == slow.signature
    assert fast.entry_point(4.0) == slow.entry_point(4.0) == 8.0
