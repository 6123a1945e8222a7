"""Every learner end to end on a GPU where one exists (skipped otherwise): a short run with
`device=cuda`, then its checkpoint loaded on the CPU and the two networks' actions compared."""
import pytest
import torch

from smaclite_dsr.learners.registry import LEARNERS
from smaclite_dsr.train import checkpoint
from smaclite_dsr.train.config import load_run_config, parse_set, resolve_config
from smaclite_dsr.train.loop import Run, resolve_sight

pytestmark = pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device")

SMALL = ["batch_size=4", "buffer_size=8", "test_episodes=2", "test_parallel_envs=2", "test_interval=100000",
         "save_interval=200", "device=cuda"]


@pytest.mark.parametrize("scenario,trainer,extra", [
    ("lbf-8x8-2p-2f-coop", "qmix", []), ("lbf-8x8-2p-2f-coop", "vdn", []), ("lbf-8x8-2p-2f-coop", "iql", []),
    ("lbf-8x8-2p-2f-coop", "mappo", ["batch_size=2", "buffer_size=2", "parallel_envs=2"]),
    ("lbf-8x8-2p-2f-coop", "ippo", ["batch_size=2", "buffer_size=2", "parallel_envs=2"]),
    ("dt-sz", "im_qatten", ["parallel_envs=2", "training_iters=1", "attn_embed_dim=16", "hypernet_embed=16",
                            "env_args.episode_limit=30"]),
    ("3m", "qmix", ["precision=bfloat16"]),  # padded episodes: the packed GRU under CUDA's autocast
    ("lbf-8x8-2p-2f-coop", "mappo", ["batch_size=2", "buffer_size=2", "parallel_envs=2", "precision=bfloat16"]),
    ("dt-sz", "im_qatten", ["parallel_envs=2", "training_iters=1", "attn_embed_dim=16", "hypernet_embed=16",
                            "env_args.episode_limit=30", "precision=bfloat16"]),
])
def test_learner_trains_on_cuda_and_loads_on_cpu(tmp_path, scenario, trainer, extra):
    cfg = resolve_sight(resolve_config(scenario, trainer, parse_set(SMALL + extra), {"t_max": 400}))
    run = Run(cfg, tmp_path / "run", tensorboard=False)
    try:
        run.train(progress=False)
        info = run.env.get_env_info()
        trained = {k: v.cpu() for k, v in run.learner.agent.state_dict().items()}
        assert run.counters.updates > 0
        assert next(run.learner.agent.parameters()).device.type == "cuda"
    finally:
        run.close()
    model = sorted((tmp_path / "run" / "checkpoints").glob("model_*.pt"))[-1]
    state = checkpoint.load_model(model, "cpu")
    loaded = load_run_config(tmp_path / "run")
    cpu = LEARNERS[loaded.learner].cls.from_env_info(loaded.algo, info, "cpu")
    cpu.load_state_dict(state["learner"], agent_only=True)
    for name, tensor in cpu.agent.state_dict().items():
        assert tensor.device.type == "cpu"
        torch.testing.assert_close(tensor, trained[name])
