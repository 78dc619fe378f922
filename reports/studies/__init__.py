"""The pages of what is not a run: a trade-off study's (``tradeoff.json``) and an
identification's (``diffobs identify --report``)."""
