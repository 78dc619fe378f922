# experiments/estimators.yaml's independent-noise comparison over noise seeds: a Monte Carlo
# of the paper's observer; `make reproduce-paper` runs it again for each of the other
# estimators with --set (the same seeds: run i of each sees the same noise), each from the
# same start as estimators.yaml's (a filter's prior told it).
extends: paper_open_loop.yaml
name: estimators-mc
description: The paper's observer over 20 noise seeds, its noise drawn independently on x, y, θ.
noise: {shared: false}
observer:
  initial_estimate: {v: 0.5, omega: 0.5}                                   # chosen
checks: []
monte_carlo: {runs: 20, keep: 0}      # chosen
