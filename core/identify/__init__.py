"""Identification of the robot model from a log (docs/identify.md)."""
