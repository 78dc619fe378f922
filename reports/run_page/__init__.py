"""A run's page, or a comparison of several as one page (``html``): its figures, by which
set a run draws, its metrics, estimators and diagnostics tables, its Notes."""
