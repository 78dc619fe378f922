"""Benchmarks, not tests: ``python tests/bench/run.py`` (or ``python -m tests.bench.run``).

The modules are named ``bench_*.py`` so pytest collects nothing here, and this file imports
nothing, so collecting ``tests/`` stays as it was.
"""
