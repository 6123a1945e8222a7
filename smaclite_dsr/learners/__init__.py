"""Losses and updates. No environments: learners see batches of tensors. `registry.LEARNERS` names them
for trainer files; `configs` holds their hyperparameters.

Nothing is imported here, so that reading a config (`configs`, `registry`) loads no torch: import a name
from the module that defines it.
"""
