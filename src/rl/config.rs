//! The learner's one documented configuration (docs/method.md §6): the `[train]` section of a TOML
//! file, every field optional, every default stated here; `slosh train` flags override the loop's
//! fields. Units: steps are environment actions of one tank (one transition each).

use serde::{Deserialize, Serialize};

use super::replay::ReplayKind;

/// Which replay sampling to use (`replay = "prioritized" | "uniform"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReplayChoice {
    Prioritized,
    Uniform,
}

/// Where the warm-up transitions come from (`warmup_policy = "expert" | "random"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WarmupPolicy {
    /// The environment's expert (the docs/method.md §5 cosine on the tank) with Gaussian noise of
    /// `warmup_noise` on its actions: demonstrations.
    Expert,
    /// Uniformly random actions in `[-1, 1]`: the paper's pure TD3.
    Random,
}

/// TD3 (Fujimoto et al. 2018) with prioritised replay, and the training loop around it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    // --- networks and optimiser ---
    /// Hidden layer widths of the actor and of both critics, ReLU between (default: [256, 256]).
    pub hidden: Vec<usize>,
    /// Adam learning rate of the actor (default: 3e-4).
    pub actor_lr: f64,
    /// Adam learning rate of the critics (default: 3e-4).
    pub critic_lr: f64,
    /// Adam β1, β2, ε (defaults: 0.9, 0.999, 1e-8, PyTorch's).
    pub adam_betas: (f64, f64),
    pub adam_eps: f64,

    // --- TD3 ---
    /// Discount γ (default: 0.99).
    pub gamma: f64,
    /// Soft target update rate τ: `θ' ← τ θ + (1 - τ) θ'` (default: 0.005).
    pub tau: f64,
    /// Standard deviation of the Gaussian exploration noise added to actions in `[-1, 1]`
    /// (default: 0.1).
    pub exploration_noise: f64,
    /// Target policy smoothing: noise standard deviation σ̃ (default: 0.2) ...
    pub target_noise: f64,
    /// ... clipped to `[-c, c]` (default: c = 0.5).
    pub target_noise_clip: f64,
    /// The actor and the targets are updated once every `policy_delay` critic updates
    /// (default: 2).
    pub policy_delay: u64,
    /// Mini-batch size (default: 256).
    pub batch_size: usize,
    /// Transitions collected by the warm-up policy before the policy acts and learning starts
    /// (default: 400, one round of the default 2 tanks; docs/method.md §6's 1000 random ones are
    /// the paper's, set them with `warmup_policy = "random"` for its pure TD3).
    pub warmup_transitions: u64,
    /// Gradient steps per transition collected after the warm-up (default: 4; the learner costs
    /// about 2 s per 100 steps on one core beside the solver, the physics about 1 s per
    /// transition, so a high ratio is nearly free; README "Training" has what was measured).
    pub updates_per_transition: u64,

    // --- demonstrations (TD3 from demonstrations, TD3+BC) ---
    /// `expert` (default): the warm-up transitions are the environment's expert with noise;
    /// `random`: uniformly random, and then `pretrain_steps`, `bc_weight` are not used (the
    /// paper's pure TD3).
    pub warmup_policy: WarmupPolicy,
    /// Standard deviation of the Gaussian noise on the expert's actions in the warm-up, in
    /// action units (default: 0.2).
    pub warmup_noise: f64,
    /// Gradient steps on the warm-up transitions alone once they are collected, before the
    /// policy acts: TD updates of the critics and behaviour cloning of the actor
    /// (`mean (π(s) - a)²`), the delayed actor step and targets as in TD3 (default: 2000).
    pub pretrain_steps: u64,
    /// Behaviour-cloning weight β of TD3+BC (Fujimoto & Gu 2021): after pre-training the actor
    /// minimises `-mean q_φ1(s, π(s)) / mean|q_φ1| + β mean (π(s) - a)²` over the replayed
    /// `(s, a)` (their λ = α / mean|Q| with β = 1/α); 0 gives TD3's `-mean q_φ1` (default: 0.4,
    /// their α = 2.5).
    pub bc_weight: f64,
    /// β falls linearly from `bc_weight` to 0 over this many transitions after the warm-up;
    /// 0 keeps it constant (default: 800, two rounds of the default 2 tanks).
    pub bc_decay_transitions: u64,
    /// n-step returns: a stored transition carries `Σ_{i<n} γ^i r_i` and bootstraps from the
    /// state n actions later with `γ^n` (shorter at an episode's end); 1 is TD3's one-step
    /// target (default: 1).
    pub n_step: u64,
    /// Layer normalisation (no learned gain or bias) after every hidden layer of both critics
    /// and their targets, which keeps TD3 stable at high `updates_per_transition` (default:
    /// true).
    pub critic_layer_norm: bool,
    /// Residual policy on the expert (Johannink et al. 2019, docs/method.md §6):
    /// with `g > 0` the environment takes `clip(a_e + g r, -1, 1)`, `a_e` the environment's
    /// expert action (the cosine of docs/method.md §5, which steps the command to
    /// `A_b cos ω_e t`) and `r ∈ [-1, 1]` the actor's output; the replay, the critics, the
    /// exploration and target noise and behaviour cloning all act on `r`, and the expert warm-up
    /// is `r = clip(N(0, σ_w²))`. Since `a_e` steps the command back onto the cosine, `g r`
    /// is an offset of the command from it (`g r` times the actuator's step, 0.1 m/s), not an
    /// increment that accumulates. 0 is the plain policy `a = π(s)` (default: 0.1: on the tiny
    /// tank 0.1 kept the expert's reduction within 2 points over 200-action episodes where 0.3
    /// lost 20, and over 400-action ones beat it in both seeds; README "Training").
    pub residual_gain: f64,

    // --- replay ---
    /// `prioritized` (default) or `uniform`.
    pub replay: ReplayChoice,
    /// Ring capacity in transitions (default: 200000).
    pub replay_capacity: usize,
    /// Priority exponent α (default: 0.6).
    pub per_alpha: f64,
    /// Importance-weight exponent β (default: 0.4).
    pub per_beta: f64,

    // --- observations ---
    /// Normalised observations are clipped to `[-obs_clip, obs_clip]` (default: 10).
    pub obs_clip: f64,

    // --- loop ---
    /// The run stops after this many finished training episodes, counted over all tanks
    /// (default: 2, one round of the default 2 tanks of `slosh train`'s 400-action episodes:
    /// the first 200 actions of both tanks are the expert warm-up, then pre-training, then the
    /// policy acts and learns for the other 200 of each, then one evaluation round). Sized for
    /// about an hour of `./scripts/main` on a 2-core machine without a GPU on the default case
    /// (the loop before demonstrations took 1 h 03 min for 1,200 training and 800 evaluation
    /// env-steps and a final evaluation of 3 runs; this is 800, 800 and the same). On the tiny
    /// tank the policy after this round was the best of 4-episode runs in both seeds measured
    /// (README "Training"). Train longer with `--episodes`; on a GPU, name the paper case and
    /// many tanks.
    pub episodes: u64,
    /// A deterministic evaluation round (every tank, no noise, no learning) after every this
    /// many training rounds and after the last; 0 disables it (default: 2). The default run has
    /// one round, and `slosh train` skips its evaluation: the final evaluation measures the
    /// run's only policy (`TrainOptions::final_evaluation_follows`).
    pub eval_every_rounds: u64,
    /// A checkpoint after every this many training rounds (default: 1).
    pub checkpoint_every_rounds: u64,
    /// Torch CPU threads; 0 keeps torch's default (default: 1). On a shared 2-core machine
    /// torch's OpenMP threads spin against the solver and other processes: `slosh bench
    /// --learner` measured 67.9 updates/s with 1 thread and 8.2 with 2 at a load of 6.
    pub torch_threads: usize,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            hidden: vec![256, 256],
            actor_lr: 3e-4,
            critic_lr: 3e-4,
            adam_betas: (0.9, 0.999),
            adam_eps: 1e-8,
            gamma: 0.99,
            tau: 0.005,
            exploration_noise: 0.1,
            target_noise: 0.2,
            target_noise_clip: 0.5,
            policy_delay: 2,
            batch_size: 256,
            warmup_transitions: 400,
            updates_per_transition: 4,
            warmup_policy: WarmupPolicy::Expert,
            warmup_noise: 0.2,
            pretrain_steps: 2000,
            bc_weight: 0.4,
            bc_decay_transitions: 800,
            critic_layer_norm: true,
            n_step: 1,
            residual_gain: 0.1,
            replay: ReplayChoice::Prioritized,
            replay_capacity: 200_000,
            per_alpha: 0.6,
            per_beta: 0.4,
            obs_clip: 10.0,
            episodes: 2,
            eval_every_rounds: 2,
            checkpoint_every_rounds: 1,
            torch_threads: 1,
        }
    }
}

/// A `[train]` section wrapper, so a TOML file given to `slosh train --config` carries it (a case
/// file refuses unknown sections, `[train]` among them).
#[derive(Debug, Deserialize)]
struct TrainSection {
    #[serde(default)]
    train: Option<toml::Value>,
}

impl TrainConfig {
    pub fn replay_kind(&self) -> ReplayKind {
        match self.replay {
            ReplayChoice::Prioritized => {
                ReplayKind::Prioritized { alpha: self.per_alpha, beta: self.per_beta }
            }
            ReplayChoice::Uniform => ReplayKind::Uniform,
        }
    }

    /// Whether the warm-up comes from the expert (and so pre-training and BC apply).
    pub fn demonstrations(&self) -> bool {
        self.warmup_policy == WarmupPolicy::Expert
    }

    /// Whether the policy is a residual on the expert (`residual_gain > 0`).
    pub fn residual(&self) -> bool {
        self.residual_gain > 0.0
    }

    /// The behaviour-cloning weight β once `transitions` transitions were collected: 0 without
    /// demonstrations, else `bc_weight` falling linearly to 0 over `bc_decay_transitions` after
    /// the warm-up.
    pub fn bc_weight_at(&self, transitions: u64) -> f64 {
        if !self.demonstrations() || self.bc_weight == 0.0 {
            return 0.0;
        }
        if self.bc_decay_transitions == 0 {
            return self.bc_weight;
        }
        let after = transitions.saturating_sub(self.warmup_transitions) as f64;
        self.bc_weight * (1.0 - after / self.bc_decay_transitions as f64).max(0.0)
    }

    /// Reads the `[train]` section of a TOML document (other sections are ignored; unknown keys
    /// inside `[train]` are refused by name). No section gives the defaults.
    pub fn from_toml_str(text: &str) -> Result<Self, String> {
        let section: TrainSection = toml::from_str(text).map_err(|e| e.to_string())?;
        let config = match section.train {
            None => Self::default(),
            Some(value) => {
                value.try_into().map_err(|e: toml::de::Error| format!("[train]: {e}"))?
            }
        };
        config.validate()?;
        Ok(config)
    }

    /// Range checks; the message names the field and its allowed range.
    pub fn validate(&self) -> Result<(), String> {
        fn open01(name: &str, v: f64) -> Result<(), String> {
            if v > 0.0 && v < 1.0 {
                Ok(())
            } else {
                Err(format!("train.{name} must be in (0, 1), got {v}"))
            }
        }
        fn nonneg(name: &str, v: f64) -> Result<(), String> {
            if v >= 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(format!("train.{name} must be finite and >= 0, got {v}"))
            }
        }
        if self.hidden.is_empty() || self.hidden.iter().any(|&h| h == 0 || h > 65536) {
            return Err(format!(
                "train.hidden must list 1.. widths in 1..=65536, got {:?}",
                self.hidden
            ));
        }
        open01("actor_lr", self.actor_lr)?;
        open01("critic_lr", self.critic_lr)?;
        open01("adam_betas.0", self.adam_betas.0)?;
        open01("adam_betas.1", self.adam_betas.1)?;
        open01("adam_eps", self.adam_eps)?;
        if !(self.gamma >= 0.0 && self.gamma < 1.0) {
            return Err(format!("train.gamma must be in [0, 1), got {}", self.gamma));
        }
        if !(self.tau > 0.0 && self.tau <= 1.0) {
            return Err(format!("train.tau must be in (0, 1], got {}", self.tau));
        }
        nonneg("exploration_noise", self.exploration_noise)?;
        nonneg("target_noise", self.target_noise)?;
        nonneg("target_noise_clip", self.target_noise_clip)?;
        nonneg("obs_clip", self.obs_clip)?;
        nonneg("warmup_noise", self.warmup_noise)?;
        if self.n_step == 0 || self.n_step > 100 {
            return Err(format!("train.n_step must be in 1..=100, got {}", self.n_step));
        }
        nonneg("bc_weight", self.bc_weight)?;
        if !(0.0..=2.0).contains(&self.residual_gain) {
            return Err(format!(
                "train.residual_gain must be in [0, 2], got {}",
                self.residual_gain
            ));
        }
        if self.pretrain_steps > 10_000_000 {
            return Err(format!(
                "train.pretrain_steps must be in 0..=10000000, got {}",
                self.pretrain_steps
            ));
        }
        if self.obs_clip == 0.0 {
            return Err("train.obs_clip must be > 0, got 0".into());
        }
        if self.policy_delay == 0 {
            return Err("train.policy_delay must be >= 1, got 0".into());
        }
        if self.batch_size == 0 || self.batch_size > 1 << 20 {
            return Err(format!(
                "train.batch_size must be in 1..=1048576, got {}",
                self.batch_size
            ));
        }
        if self.replay_capacity < self.batch_size || self.replay_capacity > 50_000_000 {
            return Err(format!(
                "train.replay_capacity must be in batch_size..=50000000, got {}",
                self.replay_capacity
            ));
        }
        if self.per_alpha < 0.0 || self.per_alpha > 1.0 || !self.per_alpha.is_finite() {
            return Err(format!("train.per_alpha must be in [0, 1], got {}", self.per_alpha));
        }
        if self.per_beta < 0.0 || self.per_beta > 1.0 || !self.per_beta.is_finite() {
            return Err(format!("train.per_beta must be in [0, 1], got {}", self.per_beta));
        }
        if self.updates_per_transition > 64 {
            return Err(format!(
                "train.updates_per_transition must be in 0..=64, got {}",
                self.updates_per_transition
            ));
        }
        if self.episodes == 0 {
            return Err("train.episodes must be >= 1, got 0".into());
        }
        if self.checkpoint_every_rounds == 0 {
            return Err("train.checkpoint_every_rounds must be >= 1, got 0".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_spec_values() {
        let c = TrainConfig::default();
        assert_eq!(c.hidden, vec![256, 256]);
        assert_eq!((c.actor_lr, c.critic_lr), (3e-4, 3e-4));
        assert_eq!((c.gamma, c.tau), (0.99, 0.005));
        assert_eq!((c.exploration_noise, c.target_noise, c.target_noise_clip), (0.1, 0.2, 0.5));
        assert_eq!((c.policy_delay, c.batch_size, c.warmup_transitions), (2, 256, 400));
        assert_eq!(
            (c.warmup_policy, c.updates_per_transition, c.n_step),
            (WarmupPolicy::Expert, 4, 1)
        );
        assert_eq!((c.pretrain_steps, c.bc_weight, c.bc_decay_transitions), (2000, 0.4, 800));
        assert!(c.critic_layer_norm);
        assert_eq!((c.residual_gain, c.episodes), (0.1, 2));
        assert_eq!(c.replay_kind(), ReplayKind::Prioritized { alpha: 0.6, beta: 0.4 });
        c.validate().unwrap();
    }

    #[test]
    fn the_bc_weight_decays_linearly_after_the_warm_up_and_is_zero_without_demonstrations() {
        let c = TrainConfig {
            warmup_transitions: 100,
            bc_weight: 0.4,
            bc_decay_transitions: 200,
            ..TrainConfig::default()
        };
        assert_eq!(c.bc_weight_at(0), 0.4);
        assert_eq!(c.bc_weight_at(100), 0.4);
        assert!((c.bc_weight_at(200) - 0.2).abs() < 1e-12);
        assert_eq!(c.bc_weight_at(300), 0.0);
        assert_eq!(c.bc_weight_at(10_000), 0.0);
        let constant = TrainConfig { bc_decay_transitions: 0, ..c.clone() };
        assert_eq!(constant.bc_weight_at(10_000), 0.4);
        let random = TrainConfig { warmup_policy: WarmupPolicy::Random, ..c };
        assert_eq!(random.bc_weight_at(0), 0.0);
        let err = TrainConfig::from_toml_str("[train]\nwarmup_policy = \"cosine\"\n").unwrap_err();
        assert!(err.contains("cosine"), "{err}");
    }

    #[test]
    fn train_section_overrides_and_unknown_keys_are_named() {
        let c = TrainConfig::from_toml_str(
            "[tank]\nx = 1\n[train]\ngamma = 0.9\nreplay = \"uniform\"\n",
        )
        .unwrap();
        assert_eq!(c.gamma, 0.9);
        assert_eq!(c.replay_kind(), ReplayKind::Uniform);
        assert_eq!(c.tau, 0.005);
        let err = TrainConfig::from_toml_str("[train]\ngamma_typo = 0.9\n").unwrap_err();
        assert!(err.contains("gamma_typo"), "{err}");
        let err = TrainConfig::from_toml_str("[train]\ntau = 0.0\n").unwrap_err();
        assert!(err.contains("train.tau"), "{err}");
        let err = TrainConfig::from_toml_str("[train]\nresidual_gain = -0.1\n").unwrap_err();
        assert!(err.contains("train.residual_gain"), "{err}");
        let residual = TrainConfig::from_toml_str("[train]\nresidual_gain = 0.1\n").unwrap();
        assert!(residual.residual() && TrainConfig::default().residual());
        let plain = TrainConfig::from_toml_str("[train]\nresidual_gain = 0\n").unwrap();
        assert!(!plain.residual());
        assert_eq!(TrainConfig::from_toml_str("").unwrap(), TrainConfig::default());
    }
}
