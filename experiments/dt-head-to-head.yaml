# DSR against CAMA where IM-Qatten learns (issue 20, section 2): IM-Qatten, IM-Qatten + CAMA's
# attention-weight ranking (`cama`) and IM-Qatten + DSR over {3, 6, 9} (`dsr`, SW-UCB with c = 2,
# w = 5000), 5 seeds each, on a dynamic-team task, tested on the training team sizes and on larger ones
# (CAMA's generalisation test, logged as test/gen_win_rate):
#
#   smaclite-train sweep experiments/dt-head-to-head.yaml --order seed --workers 2 \
#       --out ~/smaclite-runs/dt-head-to-head --results docs/results/dt-head-to-head/runs
#   smaclite-train report docs/results/dt-head-to-head/runs --out docs/results/dt-head-to-head
#
# Task and budget, chosen before the study from one-seed pilots of IM-Qatten alone (seed 100, not a
# study seed; the paper's update rate, training_iters 8, and epsilon annealed over 200k steps; 48 test
# episodes a point; 2026-12-16, this 2-core machine). The issue asks for a task on which IM-Qatten
# reaches a test win rate of at least 0.3 within about 45 minutes a run. Test win rate at each point
# (training sizes), 25k steps apart:
#   dt-sz, 2-4 a side (test 5-6), width 128:        0.00 0.06 0.02 0.02 0.04 0.08 0.06 0.08 0.04 0.06 (to 250k)
#   dt-sz, 2-4 a side, width 64:                    0.00 0.00 0.02 0.02 0.04 0.04 0.04 (to 175k)
#   dt-sz, 2-4 a side, width 64, epsilon over 50k:  0.06 0.02 0.00 0.00 0.04 0.04 0.02 (to 175k)
#   dt-sz, 1-3 a side (test 4-5), width 64:         0.02 0.02 0.04 0.00 0.00 0.10 0.04 0.00 0.10 0.02 0.00 0.06 0.00 (to 325k)
#   marines and marauders, 2-4 a side, width 64:    0.00 0.02 0.00 0.04 (to 100k)
#   dt-sz, 2-4 a side, enemy_handicap 1, width 128: 0.65 0.69 0.27 0.19 (to 100k)
#   dt-sz, 2-4 a side, enemy_handicap 1, width 64:  0.65 0.44 0.23 0.50 0.44 0.21 0.33 0.35 (to 200k)
# On REFIL's symmetric teams nothing reached 0.1 within 325k steps (about an hour a run): there the
# scripted side is as strong as the learners' side, and SMAC's focus-fire heuristic itself wins only
# 0.33-0.38 of the battles (0.08-0.14 with marines and marauders;
# docs/results/dt-head-to-head/scripted_baselines.py). With one unit taken out of the scripted side
# (`enemy_handicap: 1`; focus fire then wins all of them) IM-Qatten passes 0.3 within 25k steps at both
# widths. Width 64 learned as well as 128 (0.65 against 0.65 at 25k; 0.50 against 0.19 at 100k) at
# 131 against 71 env steps/s side by side, so the study uses width 64 (attn_embed_dim, hypernet_embed).
# Budget 200k env steps (about 25-40 minutes a run here), a test point every 20k with 96 episodes on
# each size set. The task: dt-sz with stalkers and zealots, trained on 2-4 units a side, tested on
# 2-4 and on 5-6, the scripted side one unit short.
name: dt-head-to-head
description: IM-Qatten, + CAMA ranking and + DSR over {3, 6, 9} on dt-sz (2-4 a side, scripted side one unit short), tested on 2-4 and 5-6
seeds: 5
groups:
  - name: dt-sz-h1
    scenarios: [dt-sz]
    trainers: [im_qatten]
    variants: [default, cama, dsr]
    t_max: 200000
    overrides: {attn_embed_dim: 64, hypernet_embed: 64, test_episodes: 96, test_interval: 20000,
                log_interval: 20000, save_interval: 20000, test_generalisation: true,
                "env_args.groups": [{types: [stalker, zealot], size: [2, 8]}], env_args.train_sizes: [2, 3, 4],
                env_args.test_sizes: [5, 6], env_args.enemy_handicap: 1}
