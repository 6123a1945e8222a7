"""Skipping padding is exact: every learner's update with `skip_padding` (packed sequences, mixers
on real transitions, absent entity slots dropped) equals the plain padded update on the same batch:
the same loss statistics and the same gradients, to float tolerance."""
import copy
import dataclasses

import pytest
import torch
from batches import real_batch

from smaclite_dsr.learners.padding import drop_absent_slots, on_rows, present_slot_index, sequence_lengths
from smaclite_dsr.learners.registry import LEARNERS
from smaclite_dsr.train.config import resolve_config


def assert_lengths_vary_and_some_time_out(batch):
    """The cases padding can get wrong: short episodes beside long ones, and a timeout (whose target
    bootstraps from the value at the final observation, the step after the last transition)."""
    lengths = batch.filled.sum(1)
    assert len(set(lengths.tolist())) > 1
    assert bool(((lengths == batch.max_t) & (batch.terminated.sum(1) == 0)).any())


def update_with_grads(learner, batch):
    """The update's statistics and the gradients of every optimiser step it takes (PPO takes several)."""
    grads = []

    def record(opt, args, kwargs):
        grads.extend(p.grad.clone() if p.grad is not None else None for g in opt.param_groups for p in g["params"])

    hooks = [opt.register_step_pre_hook(record) for opt in vars(learner).values()
             if isinstance(opt, torch.optim.Optimizer)]
    stats = learner.train(batch, 0)
    for hook in hooks:
        hook.remove()
    return stats, grads


def assert_same_update(make_learner, batch):
    torch.manual_seed(0)
    fast = make_learner(True)
    plain = make_learner(False)
    for name, module in vars(fast).items():
        if isinstance(module, torch.nn.Module):
            getattr(plain, name).load_state_dict(module.state_dict())
    fast_stats, fast_grads = update_with_grads(fast, copy.deepcopy(batch))
    plain_stats, plain_grads = update_with_grads(plain, copy.deepcopy(batch))
    assert fast_stats.keys() == plain_stats.keys()
    for key in fast_stats:
        assert fast_stats[key] == pytest.approx(plain_stats[key], rel=1e-4, abs=1e-5), key
    assert len(fast_grads) == len(plain_grads) > 0
    for g_fast, g_plain in zip(fast_grads, plain_grads):
        assert (g_fast is None) == (g_plain is None)
        if g_fast is not None:
            torch.testing.assert_close(g_fast, g_plain, rtol=1e-4, atol=1e-6)


def test_present_slot_index_by_hand():
    # 3 agent slots, 3 enemy slots; episode 0 fills agents 0, 2 and enemy 4; episode 1 agent 1, enemies 3, 5
    mask = torch.tensor([[0, 1, 0, 1, 0, 1], [1, 0, 1, 0, 1, 0]], dtype=torch.int8)
    index, a = present_slot_index(mask, 3)
    assert a == 2
    assert index.tolist() == [[0, 2, 4, 3], [1, 0, 3, 5]]


def test_drop_absent_slots_keeps_every_present_value():
    batch, info = real_batch("dt-sz", LEARNERS["im_qatten"].cls, episode_limit=60, test_sizes=(6, 7, 8))
    n = info["n_agents"]
    assert n == 8 and bool((batch.entity_mask[:, :n] == 1).any())  # the train sizes 3-5 leave slots empty
    packed, a = drop_absent_slots(batch, n)
    present = batch.entity_mask < 0.5
    assert a == int(present[:, :n].sum(1).max()) < n
    assert packed.entities.shape[2] == int(present[:, :n].sum(1).max() + present[:, n:].sum(1).max())
    for b in range(batch.batch_size):
        slots = torch.nonzero(present[b]).flatten()
        kept = torch.nonzero(packed.entity_mask[b] < 0.5).flatten()
        torch.testing.assert_close(packed.entities[b][:, kept], batch.entities[b][:, slots], rtol=0, atol=0)
        agents = slots[slots < n]
        kept_agents = kept[kept < a]
        torch.testing.assert_close(packed.actions[b][:, kept_agents], batch.actions[b][:, agents], rtol=0, atol=0)
        torch.testing.assert_close(packed.obs_mask[b][:, kept_agents][:, :, kept],
                                   batch.obs_mask[b][:, agents][:, :, slots], rtol=0, atol=0)


def test_on_rows_and_sequence_lengths():
    filled = torch.tensor([[1.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    assert sequence_lengths(filled).tolist() == [3, 2]
    x = torch.arange(6.0).view(2, 3, 1)
    out = on_rows(lambda v: v * 10 + 1, filled, x)
    assert out.squeeze(-1).tolist() == [[1.0, 11.0, 0.0], [31.0, 0.0, 0.0]]


@pytest.mark.parametrize("mixer,cama", [("attention_qmix", False), ("attention_qmix", True), ("qatten", False)])
def test_im_qatten_update_equals_plain(mixer, cama):
    cls, cfg_cls = LEARNERS["im_qatten"].cls, LEARNERS["im_qatten"].config
    batch, info = real_batch("dt-sz", cls, episode_limit=60, test_sizes=(6, 7, 8))
    assert_lengths_vary_and_some_time_out(batch)
    cfg = cfg_cls(mixer=mixer, cama_ranking=cama, attn_embed_dim=32, hypernet_embed=32, inverse_model_weight=1.0)
    assert_same_update(lambda skip: cls.from_env_info(dataclasses.replace(cfg, skip_padding=skip), info), batch)


@pytest.mark.parametrize("trainer,sets", [("qmix", {}), ("qmix", {"agent": "mlp", "hidden_dim": 32}), ("vdn", {}),
                                          ("iql", {}), ("mappo", {}), ("ippo", {})])
def test_update_equals_plain(trainer, sets):
    run_cfg = resolve_config("3m", trainer)
    cls = LEARNERS[run_cfg.learner].cls
    batch, info = real_batch("3m", cls, episode_limit=40)
    assert_lengths_vary_and_some_time_out(batch)
    cfg = dataclasses.replace(run_cfg.algo, **sets)
    assert_same_update(lambda skip: cls.from_env_info(dataclasses.replace(cfg, skip_padding=skip), info), batch)
