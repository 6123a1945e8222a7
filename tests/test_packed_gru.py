"""`packed_gru` computes `torch.nn.GRU`'s outputs and gradients on the real steps, and 0 past them."""
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from torch import nn

from smaclite_dsr.nets.packed_gru import Packing, _Recurrence, packed_gru
from smaclite_dsr.nets.row_buckets import bucket, pad_rows


def per_sequence(rnn: nn.GRU, x: torch.Tensor, lengths: torch.Tensor) -> torch.Tensor:
    """nn.GRU on each sequence alone, cut to its length, 0 after."""
    out = x.new_zeros(*x.shape[:2], rnn.hidden_size)
    for i, length in enumerate(lengths.tolist()):
        if length:
            out[i, :length] = rnn(x[i:i + 1, :length])[0][0]
    return out


def run_packed(rnn: nn.GRU, x: torch.Tensor, lengths: torch.Tensor) -> torch.Tensor:
    packing = Packing(lengths, x.shape[1], x.device)
    return packing.unpack(packed_gru(rnn, packing.pack(x), packing))


@settings(max_examples=25, deadline=None)
@given(st.lists(st.integers(0, 7), min_size=1, max_size=9).filter(any), st.integers(0, 2**16))
def test_outputs_and_gradients_equal_nn_gru(lengths, seed):
    torch.manual_seed(seed)
    steps = max(max(lengths), 1) + 1  # always some padding after the longest
    rnn = nn.GRU(3, 4, batch_first=True).double()
    x = torch.randn(len(lengths), steps, 3, dtype=torch.double, requires_grad=True)
    lengths = torch.tensor(lengths)
    out, ref = run_packed(rnn, x, lengths), per_sequence(rnn, x, lengths)
    torch.testing.assert_close(out, ref, rtol=1e-12, atol=1e-12)
    weight = torch.randn_like(out)
    params = [x, *rnn.parameters()]
    for got, want in zip(torch.autograd.grad((out * weight).sum(), params),
                         torch.autograd.grad((ref * weight).sum(), params)):
        torch.testing.assert_close(got, want, rtol=1e-10, atol=1e-12)


def test_recurrence_passes_gradcheck():
    torch.manual_seed(0)
    packing = Packing(torch.tensor([5, 2, 5, 1, 3]), 6, "cpu")
    gi = torch.randn(packing.offsets[-1], 12, dtype=torch.double, requires_grad=True)
    w = torch.randn(12, 4, dtype=torch.double, requires_grad=True)
    b = torch.randn(12, dtype=torch.double, requires_grad=True)
    assert torch.autograd.gradcheck(lambda *a: _Recurrence.apply(*a, packing.offsets, None, packing.real), (gi, w, b))


def test_full_length_batch_matches_the_padded_gru_in_float32():
    torch.manual_seed(1)
    rnn = nn.GRU(8, 16, batch_first=True)
    x = torch.randn(6, 10, 8)
    torch.testing.assert_close(run_packed(rnn, x, torch.full((6,), 10)), rnn(x)[0], rtol=1e-5, atol=1e-6)


def test_packing_layout_is_time_major_longest_first():
    packing = Packing(torch.tensor([2, 3, 1]), 4, "cpu")
    assert packing.sizes == [3, 2, 1] and packing.offsets == [0, 3, 5, 6]
    # step 0 of rows 1, 0, 2; step 1 of rows 1, 0; step 2 of row 1 (positions in the flat [3 * 4])
    assert packing.index.tolist() == [4, 0, 8, 5, 1, 6]


def test_lengths_past_the_batch_are_rejected():
    with pytest.raises(ValueError, match="exceeds the batch's 4 steps"):
        Packing(torch.tensor([5, 1]), 4, "cpu")


def test_multilayer_gru_is_rejected():
    packing = Packing(torch.tensor([2]), 2, "cpu")
    with pytest.raises(ValueError, match="one-layer"):
        packed_gru(nn.GRU(3, 3, num_layers=2), torch.zeros(2, 3), packing)


def _outputs_and_grads(fn, rnn, x, weight):
    out = fn()
    return out, torch.autograd.grad((out * weight).sum(), [x, *rnn.parameters()])


def test_under_autocast_it_follows_nn_grus_bfloat16_policy():
    """Under autocast nn.GRU takes bfloat16 products and returns float32 states and gradients; so does
    `packed_gru`, and both are as close to float32 as bfloat16's rounding (U = 2^-9) lets a 60-step
    recurrence be: within 8U in norm, the same bound for both (measured: ours 0.7-2.2U, its gates and
    states in float32; nn.GRU's 1.5-5.9U)."""
    torch.manual_seed(2)
    rnn = nn.GRU(32, 32, batch_first=True)
    x = torch.randn(16, 60, 32, requires_grad=True)
    full = torch.full((16,), 60)
    weight = torch.randn(16, 60, 32)
    exact = _outputs_and_grads(lambda: rnn(x)[0], rnn, x, weight)
    with torch.autocast("cpu", dtype=torch.bfloat16):
        ours = _outputs_and_grads(lambda: run_packed(rnn, x, full), rnn, x, weight)
        library = _outputs_and_grads(lambda: rnn(x)[0], rnn, x, weight)
    bound = 8 * 2.0 ** -9
    for got, lib, want in zip((ours[0], *ours[1]), (library[0], *library[1]), (exact[0], *exact[1])):
        assert got.dtype == lib.dtype == torch.float32
        assert not torch.equal(got, want)  # the products really ran in bfloat16
        got, lib, want = got.detach(), lib.detach(), want.detach()
        assert float((got - want).norm() / want.norm()) <= bound
        assert float((lib - want).norm() / want.norm()) <= bound


def test_row_buckets_by_hand():
    assert [bucket(n) for n in (1, 16, 17, 100, 5000, 5120, 5121)] == [1, 16, 18, 104, 5120, 5120, 5632]
    sizes = {bucket(n) for n in range(1024, 2048)}
    assert sizes == {1024 + 128 * k for k in range(9)}  # 8 sizes an octave, and its end
    assert all(n <= bucket(n) <= n * 9 / 8 for n in range(1, 5000))
    x = torch.ones(3, 2)
    assert pad_rows(x, 3) is x and pad_rows(x, 5).tolist() == [[1, 1]] * 3 + [[0, 0]] * 2


def test_bucketed_rows_change_no_real_output_or_gradient():
    """Under autocast the packed form carries zero rows up to a bucketed count; the outputs and every
    gradient are those of the exact count."""
    torch.manual_seed(3)
    rnn = nn.GRU(8, 16, batch_first=True)
    x = torch.randn(7, 12, 8, requires_grad=True)
    lengths = torch.tensor([12, 3, 9, 1, 12, 5, 7])
    weight = torch.randn(7, 12, 16)
    results = []
    for bucketed in (False, True):
        packing = Packing(lengths, 12, "cpu", bucketed=bucketed)
        with torch.autocast("cpu", dtype=torch.bfloat16):
            packed = packed_gru(rnn, packing.pack(x), packing)
            out = packing.unpack(packed)
        assert packed.shape[0] == packing.rows and (packing.rows > packing.real) == bucketed
        results.append((out, *torch.autograd.grad((out * weight).sum(), [x, *rnn.parameters()])))
    for exact, padded in zip(*results):
        torch.testing.assert_close(padded, exact, rtol=1e-6, atol=1e-7)
