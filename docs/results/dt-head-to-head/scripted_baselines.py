"""Win rate of the package's scripted policies on the candidate dynamic-team tasks (pilot context).

    python docs/results/dt-head-to-head/scripted_baselines.py

64 episodes per task and policy (16 envs, seed 1); both sides have the same composition, so a policy as
good as the scripted opponent wins about half its battles and timeouts count as losses.
"""
import numpy as np

from smaclite_dsr.envs import make_vec_env
from smaclite_dsr.envs.policies import POLICIES, play_episodes

TASKS = {
    "dt-sz, 1-3 a side": ("dt-sz", dict(groups=[{"types": ["stalker", "zealot"], "size": [1, 8]}],
                                        train_sizes=[1, 2, 3], test_sizes=[4, 5])),
    "dt-sz, 2-4 a side": ("dt-sz", dict(groups=[{"types": ["stalker", "zealot"], "size": [2, 8]}],
                                        train_sizes=[2, 3, 4], test_sizes=[5, 6])),
    "dt-sz, 3-5 a side (default)": ("dt-sz", {}),
    "marines and marauders, 2-4 a side": ("dt-MMM", dict(groups=[{"types": ["marine", "marauder"], "size": [2, 6]}],
                                                         train_sizes=[2, 3, 4], test_sizes=[5, 6])),
    "dt-MMM, 3-5 a side (default)": ("dt-MMM", {}),
    "dt-sz, 2-4 a side, enemy_handicap 1": ("dt-sz", dict(groups=[{"types": ["stalker", "zealot"], "size": [2, 8]}],
                                                          train_sizes=[2, 3, 4], test_sizes=[5, 6], enemy_handicap=1)),
    "dt-sz, 3-5 a side, enemy_handicap 1": ("dt-sz", dict(enemy_handicap=1)),
}

for task, (scenario, overrides) in TASKS.items():
    for name in ("focus_fire", "random", "stop"):
        episodes = play_episodes(make_vec_env(scenario, 16, seed=1, **overrides), POLICIES[name](), 64)
        wins, returns, lengths = ([ep[k] for ep in episodes] for k in ("battle_won", "return", "length"))
        print(f"{task:<36} {name:<10} win {np.mean(wins):.2f}  return {np.mean(returns):4.1f}  "
              f"length {np.mean(lengths):3.0f}", flush=True)
