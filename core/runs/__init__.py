"""Runs and experiments: one run to MCAP with its checks and metrics, a batch of runs over
processes, a Monte Carlo advanced in slabs with its exact statistics."""
