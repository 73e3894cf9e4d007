//! The `slosh` command line: one `clap::Args` struct per subcommand, each in its module with the
//! function that runs it.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};

use slosh::case::Case;

pub mod bench;
pub mod eval;
pub mod info;
pub mod progress;
pub mod simulate;
pub mod train;
pub mod validate;
pub mod warmup;

#[derive(Parser)]
#[command(name = "slosh", version, about = "SPH sloshing tank with an elastic baffle")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Run a case and write probes.csv, energies.csv, summary.json (and VTK snapshots).
    Simulate(simulate::SimulateCmd),
    /// List GPU adapters, backends and limits, and the torch the learner links.
    Info(info::InfoCmd),
    /// Run a validation case and print its JSON report; exits non-zero when it fails.
    Validate(validate::ValidateCmd),
    /// Compute the warm-start state of a case (docs/method.md §5: uncontrolled from rest to t = 20
    /// s, the baffle fixed) into the cache, or check the cached one; prints its summary as JSON.
    Warmup(warmup::WarmupCmd),
    /// Evaluate a policy (docs/method.md §5): the uncontrolled and the controlled run from the same
    /// warm start, 400 actions each; prints η_mean of both and the reduction, writes CSV series and
    /// PNG plots to --out.
    Eval(eval::EvalCmd),
    /// Train a TD3 controller on N tanks of a case (docs/method.md §6), then evaluate the best
    /// policy against no control and the expert. Writes DIR/progress.csv, DIR/learning_curve.png,
    /// DIR/checkpoint.ckpt (resumable) and DIR/best/policy.ckpt.
    Train(train::TrainCmd),
    /// Measure solver throughput (fluid particle-acoustic-steps per second) and time per pass.
    Bench(bench::BenchCmd),
}

impl Command {
    pub fn run(self) -> Result<()> {
        match self {
            Command::Simulate(cmd) => cmd.run(),
            Command::Info(cmd) => cmd.run(),
            Command::Validate(cmd) => cmd.run(),
            Command::Warmup(cmd) => cmd.run(),
            Command::Eval(cmd) => cmd.run(),
            Command::Train(cmd) => cmd.run(),
            Command::Bench(cmd) => cmd.run(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    Cpu,
    /// wgpu compute shaders (any Vulkan/Metal/DX12 adapter, or lavapipe).
    Gpu,
}

impl Backend {
    /// The library's backend: the CPU, or the adapter whose name contains `adapter` (any
    /// without it), announced on stderr.
    pub fn open(self, adapter: Option<&str>) -> Result<slosh::batch::Backend> {
        Ok(match self {
            Backend::Cpu => slosh::batch::Backend::Cpu,
            Backend::Gpu => {
                let runtime = slosh::gpu::GpuRuntime::new(adapter)?;
                let a = &runtime.ctx.adapter;
                eprintln!("adapter: {} ({})", a.name, a.backend);
                slosh::batch::Backend::gpu(runtime)
            }
        })
    }
}

/// The case of a command: a case file or a shipped case's name (default: the built-in coarse
/// baseline), with `--dp` applied and checked; prints the baffle's summary.
pub fn load_case(path: Option<&PathBuf>, dp: Option<f64>) -> Result<Case> {
    let case = match path {
        Some(p) => Case::load_or_builtin(p)?,
        None => Case::default_case(),
    };
    let case = match dp {
        Some(dp) => {
            let c = case.with_dp(dp);
            c.validate().context("with --dp")?;
            c
        }
        None => case,
    };
    if let Some(b) = &case.baffle {
        eprintln!("{}", b.summary());
        eprintln!("{}", b.spacing_summary(case.resolution.dp));
    }
    Ok(case)
}

/// The error of a learner command in a build without the learner.
#[cfg(not(feature = "learner"))]
pub fn no_learner(what: &str) -> anyhow::Error {
    anyhow::anyhow!(
        "`{what}` needs the learner, and this slosh was built without it (no libtorch: \
         `--no-default-features`). Build the default features for it: ./scripts/setup-torch, \
         then cargo build --release"
    )
}
