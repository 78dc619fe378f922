"""Foxglove layouts for a run and for several runs side by side in one MCAP, and the shipped
layout ``foxglove_layout.json``."""
