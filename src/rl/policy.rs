//! A trained policy as stored at `DIR/best/policy.ckpt`: the actor's weights and the observation
//! normaliser it was trained with, enough to act deterministically (`a = π(normalise(o))`).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use tch::Device;

use super::checkpoint::{self, Array, CheckpointError};
use super::normalizer::Normalizer;
use super::td3::{to_vec, Mlp};

/// The archive kind of a stored policy.
pub const POLICY_KIND: &str = "slosh-policy";
/// File name inside a policy folder.
pub const POLICY_FILE: &str = "policy.ckpt";

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PolicyMeta {
    pub obs_len: usize,
    pub action_len: usize,
    /// Layer sizes of the actor, input to output.
    pub sizes: Vec<usize>,
    pub normalizer: Normalizer,
    /// Training episodes finished when it was stored.
    pub episodes: u64,
    /// Its deterministic evaluation return, when it was evaluated.
    pub eval_return: Option<f64>,
    /// `g` of a residual policy on the expert (`TrainConfig::residual_gain`): the action is
    /// [`on_expert`]`(a_e, g, π(s))`; 0 (and files written before it existed) is `π(s)` itself.
    #[serde(default)]
    pub residual_gain: f64,
}

/// The action a residual policy takes: `clip(a_e + g r, -1, 1)` for the expert's action `a_e`
/// and the actor's output `r`.
pub fn on_expert(expert: f32, gain: f64, residual: f32) -> f32 {
    (expert as f64 + gain * residual as f64).clamp(-1.0, 1.0) as f32
}

/// A deterministic policy on the CPU.
#[derive(Debug)]
pub struct TrainedPolicy {
    pub meta: PolicyMeta,
    pub actor: Mlp,
}

/// `DIR/best` or `DIR/best/policy.ckpt` → the file.
pub fn policy_file(path: &Path) -> PathBuf {
    if path.is_dir() {
        path.join(POLICY_FILE)
    } else {
        path.to_path_buf()
    }
}

impl TrainedPolicy {
    /// Writes the actor and normaliser to `dir/policy.ckpt` atomically.
    pub fn save(dir: &Path, actor: &Mlp, meta: &PolicyMeta) -> std::io::Result<()> {
        let arrays: Vec<(String, Array)> = actor
            .parameters()
            .into_iter()
            .enumerate()
            .map(|(k, p)| (format!("actor.{k}"), Array::F32(to_vec(p))))
            .collect();
        checkpoint::save(&dir.join(POLICY_FILE), POLICY_KIND, meta, &arrays)
    }

    /// Loads a policy folder (or file), checking format, checksum and shapes.
    pub fn load(path: &Path) -> Result<Self, CheckpointError> {
        let file = policy_file(path);
        let archive = checkpoint::load(&file, POLICY_KIND)?;
        let meta: PolicyMeta = archive.meta()?;
        let bad = |reason: String| CheckpointError { path: file.clone(), reason };
        if meta.sizes.len() < 2
            || meta.sizes[0] != meta.obs_len
            || *meta.sizes.last().unwrap() != meta.action_len
        {
            return Err(bad(format!(
                "actor sizes {:?} do not fit obs {} / action {}",
                meta.sizes, meta.obs_len, meta.action_len
            )));
        }
        if meta.normalizer.len() != meta.obs_len {
            return Err(bad(format!(
                "normaliser has {} components, expected {}",
                meta.normalizer.len(),
                meta.obs_len
            )));
        }
        let mut values = Vec::new();
        for (k, w) in meta.sizes.windows(2).enumerate() {
            let weight = archive.f32(&format!("actor.{}", 2 * k), w[0] * w[1])?.to_vec();
            let bias = archive.f32(&format!("actor.{}", 2 * k + 1), w[1])?.to_vec();
            values.push((weight, bias));
        }
        let actor = Mlp::from_values(&meta.sizes, &values, Device::Cpu);
        Ok(Self { meta, actor })
    }

    /// The deterministic action for one raw observation.
    pub fn act(&self, obs: &[f32]) -> Vec<f32> {
        assert_eq!(obs.len(), self.meta.obs_len, "observation length");
        let x = self.meta.normalizer.normalize(obs);
        tch::no_grad(|| {
            let s = tch::Tensor::from_slice(&x).reshape([1, -1]);
            to_vec(&self.actor.forward(&s).tanh())
        })
    }
}

/// A stored policy behind the environment's [`crate::env::policy::Policy`] trait, for
/// `slosh eval --policy DIR/best` and `simulate --policy DIR/best`; a residual one acts on top
/// of the case's expert.
pub struct CheckpointPolicy {
    name: String,
    policy: TrainedPolicy,
    expert: Option<crate::env::policy::Expert>,
}

impl crate::env::policy::Policy for CheckpointPolicy {
    fn name(&self) -> &str {
        &self.name
    }
    fn act(&mut self, obs: &[f32], ctx: &crate::env::policy::PolicyContext) -> f32 {
        let own = self.policy.act(obs)[0];
        match &mut self.expert {
            Some(expert) => on_expert(expert.act(obs, ctx), self.policy.meta.residual_gain, own),
            None => own,
        }
    }
}

/// Loads `path` for `case`, refusing a policy trained on another observation layout.
pub fn load_for_case(
    path: &Path,
    case: &crate::case::Case,
) -> anyhow::Result<Box<dyn crate::env::policy::Policy>> {
    let policy = TrainedPolicy::load(path)?;
    let want = crate::env::tank::ObservationLayout::for_case(case).len();
    anyhow::ensure!(
        policy.meta.obs_len == want && policy.meta.action_len == 1,
        "{}: trained on observations of length {} (actions {}), case {} has {want} (1); the \
         length follows the baffle's mode and `[control] observe_phase` (docs/method.md §5)",
        policy_file(path).display(),
        policy.meta.obs_len,
        policy.meta.action_len,
        case.name
    );
    let residual = policy.meta.residual_gain > 0.0;
    anyhow::ensure!(
        !residual || crate::env::tank::Actuator::for_case(case).moves_base(),
        "{}: a residual policy on the expert, and case {}'s baffle does not move its base, so it \
         has no expert (docs/method.md §5)",
        policy_file(path).display(),
        case.name
    );
    let expert = residual.then(|| crate::env::policy::Expert::for_case(case, None));
    Ok(Box::new(CheckpointPolicy { name: path.display().to_string(), policy, expert }))
}

/// Registers [`load_for_case`] as the environment's checkpoint loader (call once at start-up).
pub fn register_loader() {
    crate::env::policy::register_checkpoint_loader(load_for_case);
}
