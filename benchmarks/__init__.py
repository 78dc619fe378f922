"""The diffobs bench: every speed and memory target as a ratio of two measurements taken in
one process, run by ``python benchmarks/run.py`` (``make bench``) from the repository root.

The yardsticks are a C reference of the same RK4 and equations (:mod:`.c_reference`), a
bare interpreter start-up, mcap's plain writer and a bare matplotlib script; each module is
named for the targets it measures.
"""
