"""Env adapters that run DSR themselves, for frameworks that know nothing of sight ranges: the env behind
the `-dsr` gymnasium ids (`sight_choosing_env`) and the BenchMARL tasks (`benchmarl_task`, the
`benchmarl` extra's). A layer above `envs` and `sight`, whose parts they join; nothing in the package
imports them (the gymnasium ids name their entry point as a string)."""
