//! The learner as a training checkpoint: everything a killed run needs to go on exactly where
//! it stopped (networks, targets, optimisers, normaliser, replay buffer, RNG state, counters),
//! written as one archive ([`crate::rl::checkpoint`]) of JSON metadata and raw arrays.

use std::path::Path;

use anyhow::Result;
use serde::{Deserialize, Serialize};

use crate::rl::checkpoint::{self, Array};
use crate::rl::config::TrainConfig;
use crate::rl::normalizer::Normalizer;
use crate::rl::rng::Rng;
use crate::rl::td3::to_vec;

use super::{Counters, Learner, CHECKPOINT_KIND};

/// The learner's format: 2 since demonstrations, BC and the critics' layer normalisation
/// (the `[train]` fields they added take other defaults than a run before them used); a
/// checkpoint without it is format 1.
const LEARNER_FORMAT: u32 = 2;

fn format_one() -> u32 {
    1
}

/// Everything but tensors and replay arrays, as the checkpoint's JSON metadata.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct CheckpointMeta {
    config: TrainConfig,
    seed: u64,
    obs_len: usize,
    action_len: usize,
    num_envs: usize,
    counters: Counters,
    rng: Rng,
    normalizer: Normalizer,
    critic_updates: u64,
    actor_updates: u64,
    actor_adam_step: u64,
    critic_adam_step: u64,
    replay_len: usize,
    replay_next: usize,
    replay_max_priority: f64,
    tensor_names: Vec<(String, Vec<i64>)>,
    /// [`TrainOptions::environment`] of the run that wrote it.
    #[serde(default)]
    environment: Option<String>,
    #[serde(default = "format_one")]
    learner_format: u32,
}

impl Learner {
    pub(super) fn checkpoint_bytes(&self, num_envs: usize) -> Vec<u8> {
        let tensors = self.agent.named_tensors();
        let meta = CheckpointMeta {
            config: self.config.clone(),
            seed: self.seed,
            obs_len: self.agent.obs_len,
            action_len: self.agent.action_len,
            num_envs,
            counters: self.counters.clone(),
            rng: self.rng.clone(),
            normalizer: self.normalizer.clone(),
            critic_updates: self.agent.critic_updates,
            actor_updates: self.agent.actor_updates,
            actor_adam_step: self.agent.actor_optimizer.step,
            critic_adam_step: self.agent.critic_optimizer.step,
            replay_len: self.replay.len(),
            replay_next: self.replay.next,
            replay_max_priority: self.replay.max_priority,
            tensor_names: tensors.iter().map(|(n, t)| (n.clone(), t.size())).collect(),
            environment: self.environment.clone(),
            learner_format: LEARNER_FORMAT,
        };
        let mut arrays: Vec<(String, Array)> =
            tensors.iter().map(|(n, t)| (n.clone(), Array::F32(to_vec(t)))).collect();
        let r = &self.replay;
        let n = r.len();
        let (o, a) = (r.obs_len, r.action_len);
        arrays.push(("replay.obs".into(), Array::F32(r.obs[..n * o].to_vec())));
        arrays.push(("replay.actions".into(), Array::F32(r.actions[..n * a].to_vec())));
        arrays.push(("replay.rewards".into(), Array::F32(r.rewards[..n].to_vec())));
        arrays.push(("replay.next_obs".into(), Array::F32(r.next_obs[..n * o].to_vec())));
        arrays.push(("replay.terminated".into(), Array::F32(r.terminated[..n].to_vec())));
        arrays.push(("replay.priorities".into(), Array::F64(r.priorities_alpha())));
        checkpoint::encode(CHECKPOINT_KIND, &meta, &arrays)
    }

    pub(super) fn from_checkpoint(path: &Path, device: tch::Device) -> Result<(Self, usize)> {
        let archive = checkpoint::load(path, CHECKPOINT_KIND)?;
        let meta: CheckpointMeta = archive.meta()?;
        let bad = |reason: String| checkpoint::CheckpointError { path: path.to_path_buf(), reason };
        if meta.learner_format != LEARNER_FORMAT {
            return Err(bad(format!(
                "written by a slosh whose learner has format {} (this one: {LEARNER_FORMAT}); \
                 its run cannot go on here: start a new one",
                meta.learner_format
            ))
            .into());
        }
        meta.config.validate().map_err(|e| bad(format!("stored config: {e}")))?;
        let mut learner =
            Self::new(meta.config.clone(), meta.seed, meta.obs_len, meta.action_len, device);
        let tensors = learner.agent.named_tensors();
        if tensors.len() != meta.tensor_names.len() {
            return Err(bad(format!(
                "{} tensors stored, the agent has {}",
                meta.tensor_names.len(),
                tensors.len()
            ))
            .into());
        }
        tch::no_grad(|| -> Result<()> {
            for ((name, t), (stored_name, shape)) in tensors.iter().zip(&meta.tensor_names) {
                if name != stored_name || &t.size() != shape {
                    return Err(bad(format!(
                        "tensor {stored_name} {shape:?} where the agent has {name} {:?}",
                        t.size()
                    ))
                    .into());
                }
                let values = archive.f32(name, t.numel())?;
                let src =
                    tch::Tensor::from_slice(values).reshape(shape.as_slice()).to_device(t.device());
                t.shallow_clone().copy_(&src);
            }
            Ok(())
        })?;
        drop(tensors);
        learner.agent.critic_updates = meta.critic_updates;
        learner.agent.actor_updates = meta.actor_updates;
        learner.agent.actor_optimizer.step = meta.actor_adam_step;
        learner.agent.critic_optimizer.step = meta.critic_adam_step;
        let n = meta.replay_len;
        let (o, a) = (meta.obs_len, meta.action_len);
        learner
            .replay
            .restore(
                n,
                meta.replay_next,
                meta.replay_max_priority,
                archive.f32("replay.obs", n * o)?,
                archive.f32("replay.actions", n * a)?,
                archive.f32("replay.rewards", n)?,
                archive.f32("replay.next_obs", n * o)?,
                archive.f32("replay.terminated", n)?,
                archive.f64("replay.priorities", n)?,
            )
            .map_err(bad)?;
        if meta.normalizer.len() != meta.obs_len {
            return Err(bad("normaliser length differs from the observation length".into()).into());
        }
        learner.normalizer = meta.normalizer;
        learner.rng = meta.rng;
        learner.counters = meta.counters;
        learner.environment = meta.environment;
        Ok((learner, meta.num_envs))
    }
}
