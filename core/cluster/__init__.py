"""Experiments on a Dask cluster (``diffobs run --scheduler``, docs/cluster.md)."""
