"""The figures of a Monte Carlo statistics file: the paper's figures as bands over the runs,
and the runs one by one."""
