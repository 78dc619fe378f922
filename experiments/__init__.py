"""The experiment specs shipped with diffobs (YAML files beside this one)."""
