//! The control environment (docs/method.md §5): one tank is one environment; many tanks form a
//! vector environment driven through [`VecEnv`] on either backend. The learner sees only this
//! trait.

/// What one environment reports for one step (docs/method.md §5 `info`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepInfo {
    /// Left and right gauge heights (m).
    pub eta_l: f64,
    pub eta_r: f64,
    /// Applied actuator value at the end of the interval: base velocity `u_x` (m/s) or χ.
    pub command: f64,
    /// Base displacement X_b (m).
    pub base_displacement: f64,
    /// The action was clipped to `[-1, 1]`, or the command to its limits.
    pub action_clipped: bool,
    pub command_clipped: bool,
    /// The base reached `|X_b| = 0.2 m` and stopped there.
    pub base_clipped: bool,
    /// A guard tripped in this tank during the step; the tank was reset from its warm start and
    /// `obs` is the first observation of the new episode. The message says what, where and when.
    pub blow_up: Option<String>,
}

/// The result of one step of one environment, in the usual vector-env contract.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Observation after the step; after an automatic reset, the first one of the new episode.
    pub obs: Vec<f32>,
    pub reward: f32,
    pub terminated: bool,
    /// The episode hit its length (200 actions).
    pub truncated: bool,
    /// When the episode ended (terminated or truncated), the last observation of that episode
    /// (before the automatic reset), for the learner's bootstrap target.
    pub final_obs: Option<Vec<f32>>,
    pub info: StepInfo,
}

impl Step {
    /// A step of an episode that goes on (`final_obs = None`), or that hit its length: then
    /// `obs` is the first observation of the next episode and `final_obs` the last of this one.
    pub fn of_episode(
        obs: Vec<f32>,
        reward: f32,
        final_obs: Option<Vec<f32>>,
        info: StepInfo,
    ) -> Self {
        let truncated = final_obs.is_some();
        Self { obs, reward, terminated: false, truncated, final_obs, info }
    }

    /// A guard tripped: the tank restarted from its warm start (`obs` is its first
    /// observation), the episode is truncated with no valid last state and reward 0, and
    /// `info.blow_up` says what happened.
    pub fn blow_up(obs: Vec<f32>, message: String) -> Self {
        let info = StepInfo { blow_up: Some(message), ..StepInfo::default() };
        Self { obs, reward: 0.0, terminated: false, truncated: true, final_obs: None, info }
    }
}

/// N environments stepped together (docs/method.md §5): automatic reset of finished ones.
pub trait VecEnv {
    fn num_envs(&self) -> usize;
    /// Length of one observation (65 elastic, 61 rigid and active strain).
    fn observation_len(&self) -> usize;
    /// Length of one action (1 for the baffle).
    fn action_len(&self) -> usize;
    /// Resets every environment; the same seed gives the same trajectories on the CPU path.
    fn reset(&mut self, seed: u64) -> anyhow::Result<Vec<Vec<f32>>>;
    /// Steps every environment with its action (`actions[k]` has `action_len` values in
    /// `[-1, 1]`; values outside are clipped and reported).
    fn step(&mut self, actions: &[Vec<f32>]) -> anyhow::Result<Vec<Step>>;
    /// The expert's action for the coming interval of every environment, where the environment
    /// has an expert (the tank's is the cosine of docs/method.md §5, defined for a moving baffle);
    /// `None` where it has none. The learner's demonstrations come from here.
    fn expert_actions(&self) -> Option<Vec<Vec<f32>>> {
        None
    }
}

/// A vector environment an evaluation drives (`slosh eval`, either backend): each tank's
/// policy context and first command, and the traces of its episodes.
pub trait TracedVecEnv: VecEnv {
    /// What a policy of tank k knows besides the observation, at the start of its next interval.
    fn context(&self, k: usize) -> PolicyContext;
    /// Sets tank k's command at the start of control for its next episodes (a policy's own
    /// first command).
    fn set_first_command(&mut self, k: usize, command: f64);
    /// Each tank's trace of its current episode (with `record_trace`), emptied.
    fn take_traces(&mut self) -> Vec<Vec<TraceSample>>;
}

/// A boxed environment of either backend (chosen at run time by `--backend`).
impl<E: VecEnv + ?Sized> VecEnv for Box<E> {
    fn num_envs(&self) -> usize {
        (**self).num_envs()
    }
    fn observation_len(&self) -> usize {
        (**self).observation_len()
    }
    fn action_len(&self) -> usize {
        (**self).action_len()
    }
    fn reset(&mut self, seed: u64) -> anyhow::Result<Vec<Vec<f32>>> {
        (**self).reset(seed)
    }
    fn step(&mut self, actions: &[Vec<f32>]) -> anyhow::Result<Vec<Step>> {
        (**self).step(actions)
    }
    fn expert_actions(&self) -> Option<Vec<Vec<f32>>> {
        (**self).expert_actions()
    }
}

pub mod bench;
pub mod eval;
pub mod policy;
pub mod soak;
pub mod tank;
pub mod vec_env;
pub mod warmup;

use policy::PolicyContext;
use tank::TraceSample;

pub use vec_env::{EnvOptions, TankVecEnv, Variation};
