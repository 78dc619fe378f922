"""The observer over recorded logs (``diffobs estimate``, docs/design.md §Estimate)."""
