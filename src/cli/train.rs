//! `slosh train`: its arguments, parsed in every build; the run needs the `learner` feature
//! ([`learner`]), and a build without it refuses the command.

use std::path::PathBuf;

use anyhow::Result;

#[cfg(feature = "learner")]
mod learner;

use super::Backend;

/// The arguments of `slosh train` (parsed in every build; run only with the `learner` feature).
#[derive(clap::Args)]
pub struct TrainCmd {
    /// Case file or shipped case name (default: the built-in coarse baseline with its moving
    /// elastic baffle, which `scripts/main` trains on).
    case: Option<PathBuf>,
    /// Number of tanks stepped together (one transition each per step).
    #[arg(long, default_value_t = 2)]
    envs: usize,
    #[arg(long, value_enum, default_value_t = Backend::Cpu)]
    backend: Backend,
    /// Use the GPU adapter whose name contains NAME (see `slosh info`).
    #[arg(long, value_name = "NAME")]
    adapter: Option<String>,
    /// Training episodes in all, over every tank (default: train.episodes, 6).
    #[arg(long)]
    episodes: Option<u64>,
    /// Seed of the run (network initialisation, exploration, replay, tank resets).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output folder.
    #[arg(long, default_value = "out/train")]
    out: PathBuf,
    /// Resume the run in DIR from its last checkpoint (DIR replaces --out).
    #[arg(long, value_name = "DIR")]
    resume: Option<PathBuf>,
    /// TOML file whose [train] section sets the learner (defaults: `slosh::rl::config`).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override one [train] field, e.g. `--set batch_size=128` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Skip the final evaluation against no control and the expert.
    #[arg(long)]
    no_eval: bool,
    /// Actions of the final evaluation runs.
    #[arg(long, default_value_t = 400)]
    eval_actions: usize,
    /// Excitation periods averaged in the final evaluation's eta_mean (the last ones).
    #[arg(long, default_value_t = 10)]
    eval_periods: usize,
    /// Actions per training episode (default 400, the final evaluation's 20 s: a policy trained
    /// on docs/method.md §5's 200-action episodes did better than the expert over their 10 s
    /// and worse over the next 10; README "Training"); shorter for quick checks.
    #[arg(long, default_value_t = 400)]
    episode_actions: usize,
    /// Cache folder: warm starts, and the final evaluation's uncontrolled and expert runs.
    #[arg(long, default_value = "cache")]
    cache: PathBuf,
    /// Override the particle spacing dp (m).
    #[arg(long)]
    dp: Option<f64>,
}

impl TrainCmd {
    /// `slosh train` (the `learner` feature).
    #[cfg(feature = "learner")]
    pub fn run(self) -> Result<()> {
        let case = super::load_case(self.case.as_ref(), self.dp)?;
        let args = learner::TrainArgs {
            envs: self.envs,
            episodes: self.episodes,
            seed: self.seed,
            out: self.out,
            resume: self.resume,
            config: self.config,
            set: self.set,
            no_eval: self.no_eval,
            eval_actions: self.eval_actions,
            eval_periods: self.eval_periods,
            episode_actions: self.episode_actions,
            cache: self.cache,
            gpu: self.backend == Backend::Gpu,
            adapter: self.adapter,
        };
        learner::run(&case, &args)
    }

    /// A build without the learner refuses `slosh train` (before it reads the case).
    #[cfg(not(feature = "learner"))]
    pub fn run(self) -> Result<()> {
        Err(super::no_learner("slosh train"))
    }
}
