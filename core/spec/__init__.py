"""The experiment spec: its pydantic model, loading from YAML with ``--set`` patches, the JSON
Schema, experiments (extends, variants, sweeps, Monte Carlo) and the shipped examples."""
