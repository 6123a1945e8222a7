"""The learners' hyperparameters: one frozen dataclass per learner family, with EPyMARL's names, a
one-line doc under each field (what `--help` lists) and `check()`, which names each bad value.

They live apart from the learners, and import no torch, so that a trainer file or a `--set` is read
and checked before torch loads: a bad key or value is answered at once.
"""
from __future__ import annotations

from dataclasses import dataclass

from smaclite_dsr.nets import catalogue

PRECISIONS = ("float32", "bfloat16")
"""A run's `precision`: float32, or bfloat16 products with float32 everywhere else (`learners.precision`)."""


@dataclass(frozen=True)
class QLearningConfig:
    mixer: str | None = "qmix"
    """qmix, vdn, or null for IQL (independent Q-learners)."""
    agent: str = "gru"
    """Agent network: gru (EPyMARL use_rnn: True) or mlp."""
    hidden_dim: int = 128
    """Width of the agent network."""
    obs_agent_id: bool = True
    """Append a one-hot agent id to each agent's input (parameter sharing)."""
    obs_last_action: bool = False
    """Append the agent's previous action, one-hot, to its input."""
    lr: float = 0.0005
    """Learning rate."""
    optimizer: str = "adam"
    """adam or rmsprop."""
    optim_alpha: float = 0.99
    """RMSprop smoothing constant (rmsprop only)."""
    optim_eps: float = 1e-5
    """RMSprop epsilon (rmsprop only)."""
    gamma: float = 0.99
    """Discount factor."""
    batch_size: int = 32
    """Episodes per training batch."""
    buffer_size: int = 5000
    """Replay buffer capacity, in episodes."""
    grad_norm_clip: float = 10.0
    """Clip the gradient's global norm to this."""
    double_q: bool = True
    """Double Q-learning: the live network picks the target action."""
    target_update_interval: int = 200
    """Episodes between hard copies of the networks into the targets."""
    standardise_rewards: bool = True
    """Standardise rewards with running mean and std (EPyMARL's RunningMeanStd)."""
    epsilon_start: float = 1.0
    """Exploration epsilon at step 0."""
    epsilon_finish: float = 0.05
    """Exploration epsilon after annealing."""
    epsilon_anneal_time: int = 50000
    """Env steps of linear annealing from epsilon_start to epsilon_finish."""
    evaluation_epsilon: float = 0.05
    """Epsilon of test episodes (the DSR paper's tables: 0.05; EPyMARL's default: 0)."""
    mixing_embed_dim: int = 32
    """QMIX mixing network width."""
    hypernet_layers: int = 2
    """QMIX hypernetwork depth (1 or 2)."""
    hypernet_embed: int = 64
    """QMIX hypernetwork hidden width (hypernet_layers 2)."""
    skip_padding: bool = True
    """Skip most computation on padded steps in updates (exact; false runs the plain padded
    computation, kept to check that)."""

    def check(self) -> list[tuple[str, str]]:
        """(field, what is wrong) for each invalid value."""
        bad = []
        if self.mixer is not None and self.mixer not in catalogue.mixer_names("state"):
            bad.append(("mixer", f"one of {', '.join(catalogue.mixer_names('state'))}, null (IQL)"))
        if self.agent not in catalogue.AGENTS:
            bad.append(("agent", f"one of {list(catalogue.AGENTS)}"))
        if self.optimizer not in ("adam", "rmsprop"):
            bad.append(("optimizer", "adam or rmsprop"))
        for name in ("hidden_dim", "batch_size", "buffer_size", "target_update_interval", "mixing_embed_dim",
                     "hypernet_embed"):
            if getattr(self, name) < 1:
                bad.append((name, "a positive integer"))
        if self.hypernet_layers not in (1, 2):
            bad.append(("hypernet_layers", "1 or 2"))
        if self.buffer_size < self.batch_size:
            bad.append(("buffer_size", f"at least batch_size ({self.batch_size})"))
        if not 0 <= self.gamma <= 1:
            bad.append(("gamma", "a number in [0, 1]"))
        for name in ("epsilon_start", "epsilon_finish", "evaluation_epsilon"):
            if not 0 <= getattr(self, name) <= 1:
                bad.append((name, "a probability in [0, 1]"))
        if self.lr <= 0:
            bad.append(("lr", "a positive number"))
        if self.epsilon_anneal_time < 0:
            bad.append(("epsilon_anneal_time", "an integer >= 0"))
        return bad


@dataclass(frozen=True)
class PPOConfig:
    critic_type: str = "cv_critic"
    """ac_critic: V on the agent's observation (IPPO); cv_critic: V on the centralised state (MAPPO)."""
    agent: str = "gru"
    """Agent network: gru (EPyMARL use_rnn: True) or mlp."""
    hidden_dim: int = 64
    """Width of the agent network (and, for PPO, of the critic)."""
    obs_agent_id: bool = True
    """Append a one-hot agent id to each agent's input (parameter sharing)."""
    obs_last_action: bool = False
    """Append the agent's previous action, one-hot, to its input."""
    lr: float = 0.0003
    """Learning rate (PPO: of the actor and of the critic, each with its own Adam)."""
    gamma: float = 0.99
    """Discount factor."""
    batch_size: int = 10
    """Episodes per training batch."""
    buffer_size: int = 10
    """Episode buffer capacity, in episodes (PPO: equal to batch_size, the latest episodes only)."""
    grad_norm_clip: float = 10.0
    """Clip the gradient's global norm to this."""
    q_nstep: int = 5
    """PPO: steps of the n-step return targets of the critic (1: r + gamma V)."""
    epochs: int = 4
    """PPO: full-batch passes (critic step + actor step) per batch."""
    eps_clip: float = 0.2
    """PPO: clip of the probability ratio in the surrogate objective."""
    entropy_coef: float = 0.001
    """PPO: weight of the policy entropy bonus."""
    target_update_interval_or_tau: float = 0.01
    """PPO: > 1: copy the critic into the target every this many updates; <= 1: soft update with this tau."""
    standardise_rewards: bool = False
    """Standardise rewards with running mean and std (EPyMARL's RunningMeanStd)."""
    test_greedy: bool = False
    """PPO: test episodes take the most probable action (EPyMARL's PPO samples them: false)."""
    skip_padding: bool = True
    """Skip most computation on padded steps in updates (exact; false runs the plain padded
    computation, kept to check that)."""

    def check(self) -> list[tuple[str, str]]:
        """(field, what is wrong) for each invalid value."""
        bad = []
        if self.critic_type not in catalogue.CRITICS:
            bad.append(("critic_type", f"one of {list(catalogue.CRITICS)}"))
        if self.agent not in catalogue.AGENTS:
            bad.append(("agent", f"one of {list(catalogue.AGENTS)}"))
        for name in ("hidden_dim", "batch_size", "buffer_size", "q_nstep", "epochs"):
            if getattr(self, name) < 1:
                bad.append((name, "a positive integer"))
        if self.buffer_size != self.batch_size:
            bad.append(("buffer_size", f"equal to batch_size ({self.batch_size}): PPO learns from the latest "
                                       "episodes only"))
        if not 0 <= self.gamma <= 1:
            bad.append(("gamma", "a number in [0, 1]"))
        if self.lr <= 0:
            bad.append(("lr", "a positive number"))
        if not 0 < self.eps_clip < 1:
            bad.append(("eps_clip", "a number in (0, 1)"))
        if self.entropy_coef < 0:
            bad.append(("entropy_coef", "a number >= 0"))
        x = self.target_update_interval_or_tau
        if not (0 < x <= 1 or (x > 1 and float(x).is_integer())):
            bad.append(("target_update_interval_or_tau", "a tau in (0, 1] or a whole number of updates > 1"))
        return bad


@dataclass(frozen=True)
class ImQattenConfig:
    mixer: str = "attention_qmix"
    """attention_qmix (REFIL/CAMA's QMIX-Atten, softmax weights) or qatten (Yang et al.'s Qatten)."""
    attn_embed_dim: int = 128
    """Entity encoder and attention width."""
    attn_n_heads: int = 4
    """Attention heads (agent and mixer)."""
    hidden_dim: int = 64
    """GRU width of the agent (CAMA's rnn_hidden_dim)."""
    mixing_embed_dim: int = 32
    """Mixing network width."""
    hypernet_embed: int = 128
    """Width of the mixer's attention hypernetworks (Qatten: its query and head-weight MLPs)."""
    softmax_mixing_weights: bool = True
    """Attention QMIX: softmax (else abs) keeps mixing weights positive."""
    inverse_model_weight: float = 0.005
    """Weight of the inverse-model loss (CAMA's ce_weight)."""
    inverse_model_hidden: int = 64
    """Hidden width of the inverse model."""
    cama_ranking: bool = False
    """CAMA's attention-weight ranking (hard top-k per head, agent and step) in acting and training."""
    rank_alpha: float = 0.8
    """CAMA's rank_percent: k = ceil(rank_alpha x entities present)."""
    lr: float = 0.0005
    """Learning rate."""
    optimizer: str = "rmsprop"
    """rmsprop (CAMA) or adam."""
    optim_alpha: float = 0.99
    """RMSprop smoothing constant."""
    optim_eps: float = 1e-5
    """RMSprop epsilon."""
    gamma: float = 0.99
    """Discount factor."""
    batch_size: int = 32
    """Episodes per training batch."""
    buffer_size: int = 5000
    """Replay buffer capacity, in episodes."""
    training_iters: int = 8
    """Gradient steps per collection of `parallel_envs` episodes (CAMA: 8 per 8 episodes)."""
    grad_norm_clip: float = 10.0
    """Clip the gradient's global norm to this."""
    double_q: bool = True
    """Double Q-learning."""
    target_update_interval: int = 200
    """Episodes between hard copies of the networks into the targets."""
    standardise_rewards: bool = False
    """Standardise rewards with running statistics (off in CAMA)."""
    epsilon_start: float = 1.0
    """Exploration epsilon at step 0."""
    epsilon_finish: float = 0.05
    """Exploration epsilon after annealing."""
    epsilon_anneal_time: int = 200000
    """Env steps of linear annealing (DSR's table C.2; CAMA's own config: 500,000)."""
    evaluation_epsilon: float = 0.0
    """Epsilon of test episodes (greedy)."""
    skip_padding: bool = True
    """Skip padded steps and absent entity slots in updates (exact; false runs the plain padded
    computation, kept to check that). Qatten's mixer reads the padded state, so it keeps every slot."""

    def check(self) -> list[tuple[str, str]]:
        bad = []
        if self.mixer not in catalogue.mixer_names("entities"):
            bad.append(("mixer", " or ".join(catalogue.mixer_names("entities"))))
        if self.optimizer not in ("adam", "rmsprop"):
            bad.append(("optimizer", "adam or rmsprop"))
        for name in ("attn_embed_dim", "attn_n_heads", "hidden_dim", "mixing_embed_dim", "hypernet_embed",
                     "inverse_model_hidden", "batch_size", "buffer_size", "training_iters", "target_update_interval"):
            if getattr(self, name) < 1:
                bad.append((name, "a positive integer"))
        if self.attn_embed_dim % max(self.attn_n_heads, 1):
            bad.append(("attn_embed_dim", f"a multiple of attn_n_heads ({self.attn_n_heads})"))
        if not 0 < self.rank_alpha <= 1:
            bad.append(("rank_alpha", "a number in (0, 1]"))
        if self.inverse_model_weight < 0:
            bad.append(("inverse_model_weight", "a number >= 0"))
        if self.buffer_size < self.batch_size:
            bad.append(("buffer_size", f"at least batch_size ({self.batch_size})"))
        for name in ("epsilon_start", "epsilon_finish", "evaluation_epsilon"):
            if not 0 <= getattr(self, name) <= 1:
                bad.append((name, "a probability in [0, 1]"))
        if not 0 <= self.gamma <= 1:
            bad.append(("gamma", "a number in [0, 1]"))
        if self.lr <= 0:
            bad.append(("lr", "a positive number"))
        return bad
