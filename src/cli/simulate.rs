//! `slosh simulate`: one or more tanks of a case on either backend (`slosh::batch`); writes the
//! probe and energy series and the summary, prints the summary as JSON.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::ValueEnum;

use slosh::case::BaffleMode;
use slosh::simulate::{simulate, SimulateOptions};

use super::progress::Progress;
use super::{load_case, Backend};

/// `slosh simulate`'s arguments.
#[derive(clap::Args)]
pub struct SimulateCmd {
    /// Case file, or the name of a shipped case (baseline, baseline_medium, bench, …; default:
    /// the built-in coarse baseline).
    case: Option<PathBuf>,
    /// Simulated duration in seconds (default: the case's output.duration).
    #[arg(long)]
    duration: Option<f64>,
    /// Output folder.
    #[arg(long, default_value = "out/simulate")]
    out: PathBuf,
    /// Write a particle snapshot (.vtp, indexed by particles.pvd) every S seconds.
    #[arg(long, value_name = "S")]
    vtp_every: Option<f64>,
    /// Override the particle spacing dp (m).
    #[arg(long)]
    dp: Option<f64>,
    /// Baffle controller: `none` (base still, baffle straight) or `expert` (docs/method.md §5).
    #[arg(long, default_value = "none")]
    policy: String,
    /// Time at which the controller takes over (s).
    #[arg(long, default_value_t = 0.0)]
    control_start: f64,
    /// Override the baffle mode of the case.
    #[arg(long, value_enum)]
    mode: Option<Mode>,
    #[arg(long, value_enum, default_value_t = Backend::Cpu)]
    backend: Backend,
    /// Tanks advanced together (on the CPU in parallel, on the GPU in one batch); outputs go to
    /// OUT/env_KK when more than one.
    #[arg(long, default_value_t = 1)]
    envs: usize,
    /// Use the GPU adapter whose name contains NAME (see `slosh info`).
    #[arg(long, value_name = "NAME")]
    adapter: Option<String>,
}

/// The baffle modes of `--mode`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Mode {
    Fixed,
    MovingElastic,
    MovingRigid,
    ActiveStrain,
}

impl From<Mode> for BaffleMode {
    fn from(m: Mode) -> Self {
        match m {
            Mode::Fixed => BaffleMode::Fixed,
            Mode::MovingElastic => BaffleMode::MovingElastic,
            Mode::MovingRigid => BaffleMode::MovingRigid,
            Mode::ActiveStrain => BaffleMode::ActiveStrain,
        }
    }
}

impl SimulateCmd {
    pub fn run(self) -> Result<()> {
        let SimulateCmd {
            case,
            duration,
            out,
            vtp_every,
            dp,
            policy,
            control_start,
            mode,
            backend,
            envs,
            adapter,
        } = self;
        let mut case = load_case(case.as_ref(), dp)?;
        if let Some(m) = mode {
            let b = case.baffle.as_mut().context("--mode: the case has no baffle")?;
            b.mode = m.into();
        }
        anyhow::ensure!(
            control_start >= 0.0 && control_start.is_finite(),
            "--control-start must be a non-negative number of seconds, got {control_start}"
        );
        let duration = duration.unwrap_or(case.output.duration);
        anyhow::ensure!(
            duration > 0.0 && duration.is_finite(),
            "--duration must be a positive number of seconds, got {duration}"
        );
        if let Some(v) = vtp_every {
            anyhow::ensure!(v > 0.0 && v.is_finite(), "--vtp-every must be positive, got {v}");
        }
        anyhow::ensure!(envs >= 1, "--envs must be at least 1");
        let mut batch = backend.open(adapter.as_deref())?.batch(&case, envs)?;
        let mut bar = Progress::new(duration, &case.name, " simulated");
        let opts = SimulateOptions {
            vtp_every,
            policy,
            control_start,
            ..SimulateOptions::new(duration, out.clone())
        };
        let summaries =
            simulate(batch.as_mut(), &case, &opts, |t| bar.set(t, format!("{t:.2} s")))?;
        bar.finish();
        // One tank prints its summary, several the list of theirs.
        match summaries.as_slice() {
            [one] => println!("{}", serde_json::to_string_pretty(one)?),
            all => println!("{}", serde_json::to_string_pretty(all)?),
        }
        eprintln!("wrote {}", out.display());
        Ok(())
    }
}
