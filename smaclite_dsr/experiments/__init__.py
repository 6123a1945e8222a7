"""Experiments over many runs: methods, a local process pool (or Ray) that runs them resumably, and
the reports (tables and figures) of what they produced."""
