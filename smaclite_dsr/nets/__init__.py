"""Torch modules: agent networks, mixers and critics. No environments, no sight controllers. Each kind
of part is chosen by name from its registry: `agents.AGENTS`, `critics.CRITICS`, `mixers.MIXERS`;
`catalogue` holds their names without torch, for checking a config before torch loads.

Nothing is imported here, so that importing `nets.catalogue` loads no torch: import a name from the
module that defines it.
"""
