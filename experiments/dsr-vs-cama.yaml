# DSR against CAMA's attention selection at a budget where IM-Qatten settles (issue 51): IM-Qatten + DSR
# over {3, 6, 9} against IM-Qatten + CAMA's ranking on dynamic teams, 5 seeds each, then IM-Qatten alone.
#
# Precision: bfloat16 (`+bf16`). The precision check (docs/results/precision-equivalence) ran IM-Qatten
# on dt-sz (dt-head-to-head's task), seed 0, in both precisions on one commit: final test win rate 0.542
# in bfloat16 against 0.469 in float32, the curves within the learner's own swings of 0.3 between
# neighbouring points (one seed, as the issue asked: no interval).
#
# The pilot first (group `pilot-dtsz`, seeds 100 and 101, not study seeds), on the mended simulator:
# IM-Qatten alone on dt-sz with REFIL's symmetric teams of 3-5 stalkers and zealots a side (the paper's
# SMAC-DT setting), **without** the enemy handicap, the paper's CAMA test settings (160 test episodes
# every 50k) and CAMA's generalisation test on 6-8 a side; width 64 (dt-head-to-head's pilots: 64 learned
# as well as 128 at 1.8x the speed), epsilon over 200k (the trainer's). It runs to 1M steps or until
# the report's plateau check says the test win rate has stopped rising, whichever comes first; the
# study's budget is that point. If nothing is learned by 1M, the study keeps dt-head-to-head's handicap
# (the scripted side one unit short) and says why; if dt-csz or dt-MMM learn where dt-sz does not, the
# study moves there.
#
# Cost here: IM-Qatten's whole loop on dt-sz ran 161 env steps/s alone in bfloat16 at width 128
# (docs/speed.md#bfloat16-products), so a 1M run is at most about 1 h 45 min of one core; width 64 is
# faster. An enemy-handicap run of 200k (2-4 a side, width 64) took 1,495 s beside another run.
#
#   smaclite-train sweep experiments/dsr-vs-cama.yaml --only pilot-dtsz --order seed --workers 2 \
#       --out ~/smaclite-runs/dsr-vs-cama --results docs/results/dsr-vs-cama/runs
#
# Pilot results, first stage (seed 100 to 400k, `--set t_max=400000`, 2026-12-25, this 2-core machine,
# beside other runs; 5.2-6.7 minutes per 50k with the test points, so a 1M run is about 2 hours):
#   step                 50k 100k 150k 200k 250k 300k 350k 400k
#   test win, 3-5 a side 0.01 0.03 0.03 0.02 0.00 0.02 0.03 0.01
#   test win, 6-8 a side 0.01 0.00 0.00 0.00 0.00 0.00 0.00 0.00
# Nothing learned yet without the handicap (the unmended simulator's pilots: nothing reached 0.1 by
# 325k). Seed 100 continues to 1M (from its checkpoint where its run folder survives), seed 101 beside it.
# Second stage (same machine, side by side): seed 100 resumed from its 400k checkpoint to 650k
# (`--only '*/seed100' --set t_max=650000`, 2,469 s; a resumed run tests once more at its first
# step, here 400,312), seed 101 to 200k (`--only '*/seed101' --set t_max=200000`, 1,400 s):
#   step                 50k  100k 150k 200k 250k 300k 350k 400k 450k 500k 550k 600k 650k
#   seed 100, 3-5 a side 0.01 0.03 0.03 0.02 0.00 0.02 0.03 0.01 0.01 0.03 0.01 0.00 0.03
#   seed 100, 6-8 a side 0.01 0.00 0.00 0.00 0.00 0.00 0.00 0.00 0.00 0.00 0.00 0.00 0.00
#   seed 101, 3-5 a side 0.01 0.00 0.01 0.00
#   seed 101, 6-8 a side 0.00 0.00 0.00 0.00
# Still no win rate above 0.03 by 650k; the test return creeps up (seed 100: 4.6 of 20 at 400k, 5.5 at
# 650k; on 6-8 a side 7.0 to 8.0), so the rule's 1M is still to be reached before the handicap is kept.
#
# The study groups (`dsr`: +dsr over {3, 6, 9}, `cama`: +cama, then `alone`), 5 seeds each at the
# pilot's budget, are added here once the pilot has fixed it.
name: dsr-vs-cama
description: IM-Qatten + DSR over {3, 6, 9} against IM-Qatten + CAMA's ranking on dt-sz (3-5 a side), bfloat16; the pilot first
seeds: 5
groups:
  - name: pilot-dtsz
    scenarios: [dt-sz]
    trainers: [im_qatten]
    variants: [bf16]
    seeds: [100, 101]
    t_max: 1000000
    overrides: {attn_embed_dim: 64, hypernet_embed: 64, test_episodes: 160, test_interval: 50000,
                log_interval: 50000, save_interval: 50000, test_generalisation: true,
                env_args.test_sizes: [6, 7, 8]}
