"""The simulation: plant, observer, baseline, controllers and RK4 (the kernel), its parameters,
the noise, the time grid, and the block-wise driver ``Simulation``."""
