"""Entity attention, CAMA's ranking, the IM-Qatten agent and the entity mixers."""
import math

import pytest
import torch

from smaclite_dsr.nets.attention_mixers import AttentionQMixer, QattenMixer
from smaclite_dsr.nets.entity_agent import EntityAttentionAgent, InverseModel
from smaclite_dsr.nets.entity_attention import EntityAttention, cama_top_k, rank_keep_mask

INF = float("-inf")


def test_top_k_hand_examples():
    logits = torch.tensor([[3.0, 1.0, 2.0, 0.5, INF]])
    assert rank_keep_mask(logits, torch.tensor([2])).tolist() == [[True, False, True, False, False]]
    # ties keep the lower index
    tied = torch.tensor([[1.0, 2.0, 2.0, 2.0]])
    assert rank_keep_mask(tied, torch.tensor([2])).tolist() == [[False, True, True, False]]
    # fewer visible than k: the visible ones are all kept; hidden (-inf) ones sort last and get no weight
    few = torch.tensor([[INF, 0.3, INF, -1.0]])
    keep = rank_keep_mask(few, torch.tensor([3]))
    assert keep[0, 1] and keep[0, 3]
    w = torch.softmax(few.masked_fill(~keep, INF), -1)
    assert w[0, 0] == 0 and w[0, 2] == 0 and w[0, 1] > w[0, 3]


def test_cama_k_counts_present_entities():
    entity_mask = torch.tensor([[0, 0, 0, 0, 0, 0, 1, 1], [0, 0, 0, 1, 1, 1, 1, 1]])
    assert cama_top_k(entity_mask, 0.8).tolist() == [math.ceil(0.8 * 6), math.ceil(0.8 * 3)]  # [5, 3]


def test_attention_ranking_per_head_and_agent():
    torch.manual_seed(0)
    att = EntityAttention(8, 16, 4)
    x = torch.randn(2, 6, 8)
    mask = torch.zeros(2, 3, 6)
    mask[0, 0, 4:] = 1  # agent 0 of batch 0 sees 4 entities
    full = att(x, mask, 3)
    ranked = att(x, mask, 3, top_k=torch.tensor([6, 2]))
    assert torch.allclose(full[0], ranked[0])  # k >= everything seen: no pruning
    assert not torch.allclose(full[1], ranked[1])  # k = 2 of 6 prunes
    # agent sees nothing -> zero before the output projection
    mask[1, 2] = 1
    out = att(x, mask, 3)
    assert torch.allclose(out[1, 2], att.out.bias)


def test_hidden_entities_do_not_change_features():
    torch.manual_seed(0)
    agent = EntityAttentionAgent(entity_dim=10, n_agents=2, n_actions=7)
    ents = torch.randn(1, 5, 10)
    mask = torch.zeros(1, 2, 5)
    mask[0, :, 4] = 1
    last = torch.zeros(1, 2, 7)
    f1 = agent.features(ents, last, mask)
    ents2 = ents.clone()
    ents2[0, 4] += 5.0
    assert torch.allclose(f1, agent.features(ents2, last, mask))
    q, h, f = agent.step(ents, last, mask, agent.initial_hidden(1), torch.tensor([[0, 1]]))
    assert q.shape == (1, 2, 7) and (q[0, 1] == 0).all()
    assert InverseModel(128, 7)(f, f).shape == (1, 2, 7)


@pytest.mark.parametrize("make", [
    lambda: AttentionQMixer(n_agents=3, entity_dim=6),
    lambda: AttentionQMixer(n_agents=3, entity_dim=6, softmax_mixing_weights=False),
    lambda: QattenMixer(n_agents=3, n_entities=6, entity_dim=6),
])
def test_entity_mixers_monotonic_and_ignore_absent_agents(make):
    torch.manual_seed(1)
    mixer = make()
    ents = torch.randn(16, 6, 6)
    emask = torch.zeros(16, 6)
    emask[:8, 2] = 1  # agent 2 absent in half the batch
    qs = torch.randn(16, 3, requires_grad=True)
    q_tot = mixer(qs, ents, emask)
    grad, = torch.autograd.grad(q_tot.sum(), qs)
    assert (grad >= 0).all()
    assert (grad[:8, 2] == 0).all()  # an absent agent's Q does not count


@pytest.mark.parametrize("softmax", [True, False])
def test_attention_mixer_pooled_means_equal_the_mean_of_per_agent_outputs(softmax):
    """b1, W_final and V are means over present agents; the mixer pools before their linear output
    layers. It must equal REFIL's order (per-agent outputs, then the masked mean), including a step
    with no agent present (mixed to 0 there)."""
    torch.manual_seed(2)
    mixer = AttentionQMixer(n_agents=3, entity_dim=6, softmax_mixing_weights=softmax)
    ents, qs = torch.randn(9, 6, 6), torch.randn(9, 3)
    emask = (torch.rand(9, 6) < 0.3).float()
    emask[0, :3] = 1  # no agent present
    present = (emask[:, :3] < 0.5).float()
    count = present.sum(1, keepdim=True).clamp(min=1)

    def mean(hypernet):
        return (hypernet(ents, emask, 3) * present.unsqueeze(-1)).sum(1) / count

    positive = mixer._positive
    w1 = positive(mixer.hyper_w1(ents, emask, 3)) * present.unsqueeze(-1)
    hidden = torch.nn.functional.elu(torch.einsum("ba,bae->be", qs, w1) + mean(mixer.hyper_b1))
    want = (hidden * positive(mean(mixer.hyper_w_final))).sum(-1) + mean(mixer.hyper_v).squeeze(-1)
    want[0] = (torch.nn.functional.elu(torch.zeros(32)) * positive(torch.zeros(32))).sum()
    torch.testing.assert_close(mixer(qs, ents, emask), want, rtol=1e-5, atol=1e-6)


def test_sequence_forward_matches_stepwise_acting():
    torch.manual_seed(0)
    agent = EntityAttentionAgent(entity_dim=10, n_agents=3, n_actions=7, attn_embed_dim=16, hidden_dim=8)
    b, t = 2, 5
    ents = torch.randn(b, t, 6, 10)
    last = torch.nn.functional.one_hot(torch.randint(0, 7, (b, t, 3)), 7).float()
    mask = (torch.rand(b, t, 3, 6) > 0.5).to(torch.int8)
    agent_mask = torch.tensor([[0, 0, 1], [0, 0, 0]])
    q_seq, f_seq = agent(ents, last, mask, agent_mask, torch.ones(b, t), top_k=torch.tensor([4, 6]))
    h = agent.initial_hidden(b)
    for s in range(t):
        q, h, f = agent.step(ents[:, s], last[:, s], mask[:, s], h, agent_mask, top_k=torch.tensor([4, 6]))
        assert torch.allclose(q, q_seq[:, s], atol=1e-5) and torch.allclose(f, f_seq[:, s], atol=1e-5)


def test_inverse_model_loss_falls_on_real_episodes():
    from batches import real_batch

    from smaclite_dsr.learners.im_qatten import ImQattenConfig, ImQattenLearner

    torch.manual_seed(0)
    batch, info = real_batch("dt-sz", ImQattenLearner, n_episodes=8, episode_limit=20)
    learner = ImQattenLearner.from_env_info(
        ImQattenConfig(attn_embed_dim=32, hypernet_embed=32, inverse_model_weight=1.0, lr=0.003), info)
    losses = [learner.train(batch, 0)["im_loss"] for _ in range(40)]
    assert losses[-1] < 0.8 * losses[0]
