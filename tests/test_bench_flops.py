"""The training benchmark's FLOP counting and peak measurement (benchmarks/bench_train.py), against a
hand count on a Linear layer: forward 2*B*in*out, backward the same again for the weight's gradient
and again for the input's (when the input needs one); the optimiser step adds no matmul."""
import importlib.util
import os
from pathlib import Path

import pytest
import torch

_SPEC = importlib.util.spec_from_file_location(
    "bench_train", Path(__file__).resolve().parent.parent / "benchmarks" / "bench_train.py")
bench_train = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(bench_train)

B, IN, OUT = 8, 5, 3


def _update(layer, x, optimiser):
    optimiser.zero_grad()
    loss = layer(x).square().sum()
    loss.backward()
    optimiser.step()
    return loss.item()


@pytest.mark.parametrize("input_grad, matmuls", [(False, 2), (True, 3)])
def test_linear_update_flops_by_hand(input_grad, matmuls):
    torch.manual_seed(0)
    layer = torch.nn.Linear(IN, OUT)
    x = torch.randn(B, IN, requires_grad=input_grad)
    optimiser = torch.optim.Adam(layer.parameters(), lr=1e-3)
    flops, loss = bench_train.count_flops(_update, layer, x, optimiser)
    assert flops == matmuls * 2 * B * IN * OUT
    assert isinstance(loss, float)  # the call's result comes back


def test_forward_only_and_kwargs():
    layer = torch.nn.Linear(IN, OUT, bias=False)
    with torch.no_grad():
        flops, y = bench_train.count_flops(layer, input=torch.randn(B, IN))
    assert flops == 2 * B * IN * OUT and y.shape == (B, OUT)


def test_matmul_peak_one_thread_and_all_cores():
    threads = torch.get_num_threads()
    peak = bench_train.matmul_peak(n=64, reps=2)
    assert set(peak) == {1, os.cpu_count() or 1}
    assert all(v > 0 for v in peak.values())
    assert torch.get_num_threads() == threads
