"""The comparison figures of a page of several runs: each run's panels and traces, how each
run is drawn, the small multiples' grid and scales, the ranking, the runs thinned for the page."""
