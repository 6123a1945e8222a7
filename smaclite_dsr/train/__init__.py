"""The training loop and what it needs: configs (`config`), episode buffer, logger, checkpoints,
evaluation, and a run's policy restored from its folder (`policy.load_policy`).

Nothing is imported here, so that reading a config (`train.config`) loads no torch: import a name from
the module that defines it (`train.loop.train`, `train.config.resolve_config`).
"""
