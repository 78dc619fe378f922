"""``diffobs tune``: an estimator's settings from a recording, where no truth is needed
(docs/design.md §Tuning)."""
