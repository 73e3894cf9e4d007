//! `slosh bench`: solver throughput and time per pass (CPU path or GPU backend), or the GPU
//! backend's parity against the CPU path (`--parity`), the environment ([`env`], `--env`), or
//! the learner (`--learner`).

use std::path::PathBuf;

use anyhow::Result;
use indicatif::ProgressBar;

use slosh::bench::bench;
use slosh::case::Case;

use super::Backend;

pub mod env;

/// `slosh bench`'s arguments.
#[derive(clap::Args)]
pub struct BenchCmd {
    /// Case file or shipped case name (default: the built-in bench case, baseline tank at
    /// dp = 2 mm).
    case: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = Backend::Cpu)]
    backend: Backend,
    /// Advection steps timed.
    #[arg(long, default_value_t = 40)]
    steps: u64,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    /// Tanks advanced together: one count for the solver (default 1), a list of batch sizes
    /// with --env (default 1,8).
    #[arg(long, value_delimiter = ',')]
    envs: Option<Vec<usize>>,
    /// Use the GPU adapter whose name contains NAME (see `slosh info`).
    #[arg(long, value_name = "NAME")]
    adapter: Option<String>,
    /// GPU backend: also time the CPU path on the same case, in the same run.
    #[arg(long)]
    compare_cpu: bool,
    /// Time the --steps this many times; the report gives the median, each sample and their
    /// spread.
    #[arg(long, default_value_t = 1)]
    repeats: usize,
    /// GPU backend: instead of timing, run --steps advection steps of one tank on the device
    /// and on the CPU path from the same state and print the largest gaps between their
    /// fields (JSON).
    #[arg(long)]
    parity: bool,
    /// Measure the environment instead: env-steps/s (one env-step = 0.05 s simulated for one
    /// tank) for each --envs batch size, on the case (default: the coarse baseline).
    #[arg(long)]
    env: bool,
    /// Env-steps timed per batch size with --env.
    #[arg(long, default_value_t = 20)]
    env_steps: usize,
    /// Warm-start cache folder for --env.
    #[arg(long, default_value = "cache")]
    cache: PathBuf,
    /// With --env: a soak run instead of a timing, one batch of --envs tanks (default 16) for
    /// --env-steps vector steps with random-walk actions, reporting guard trips and whether
    /// memory (resident set, device allocations) grew (see benches/soak.sh).
    #[arg(long, requires = "env")]
    soak: bool,
    /// Actions per episode with --env (default: 200, docs/method.md §5); a soak with short episodes
    /// resets every tank many times.
    #[arg(long, default_value_t = slosh::env::tank::EPISODE_ACTIONS, requires = "env")]
    episode_actions: usize,
    /// Measure the learner instead: TD3 updates per second (batch 256, 256-256 networks,
    /// prioritised replay) on random transitions of the elastic observation length.
    #[arg(long)]
    learner: bool,
    /// Updates timed with --learner.
    #[arg(long, default_value_t = 200)]
    updates: u64,
}

impl BenchCmd {
    /// The first of `--learner`, `--env` and `--parity` given picks what is measured; without
    /// them, the solver.
    pub fn run(self) -> Result<()> {
        if self.learner {
            bench_learner(self.json, self.updates)
        } else if self.env {
            env::run(env::EnvBenchArgs {
                case: self.case,
                gpu: self.backend == Backend::Gpu,
                adapter: self.adapter,
                json: self.json,
                envs: self.envs,
                env_steps: self.env_steps,
                cache: self.cache,
                soak: self.soak,
                episode_actions: self.episode_actions,
            })
        } else if self.parity {
            self.parity()
        } else {
            self.solver()
        }
    }

    /// `slosh bench --parity`: the largest gaps between the GPU backend's and the CPU path's
    /// fields after --steps advection steps of one tank, as JSON.
    fn parity(self) -> Result<()> {
        let BenchCmd { case, backend, steps, adapter, .. } = self;
        anyhow::ensure!(backend == Backend::Gpu, "--parity needs --backend gpu");
        anyhow::ensure!(steps > 0, "--steps must be at least 1");
        let case = match case {
            Some(p) => Case::load_or_builtin(&p)?,
            None => Case::default_case(),
        };
        let runtime = slosh::gpu::GpuRuntime::new(adapter.as_deref())?;
        let report = slosh::gpu::parity::parity_check(runtime, &case, steps)?;
        println!("{}", serde_json::to_string(&report)?);
        Ok(())
    }

    /// `slosh bench`: the solver's throughput and time per pass of --envs tanks on the CPU
    /// path or the GPU backend (5 advection steps of warm-up, then --steps timed, --repeats
    /// times), with --compare-cpu the CPU path on the same case too.
    fn solver(self) -> Result<()> {
        let BenchCmd { case, backend, steps, json, envs, adapter, compare_cpu, repeats, .. } = self;
        let envs = match envs.as_deref() {
            None => 1,
            Some(&[n]) => n,
            Some(list) => anyhow::bail!("--envs takes one tank count here, got {list:?}"),
        };
        anyhow::ensure!(steps > 0, "--steps must be at least 1");
        anyhow::ensure!(envs >= 1, "--envs must be at least 1");
        anyhow::ensure!(repeats >= 1, "--repeats must be at least 1");
        anyhow::ensure!(
            !compare_cpu || backend == Backend::Gpu,
            "--compare-cpu compares the GPU backend with the CPU path: it needs --backend gpu"
        );
        let case = match case {
            Some(p) => Case::load_or_builtin(&p)?,
            None => slosh::bench::bench_case(),
        };
        let on = match backend.open(adapter.as_deref())? {
            // A submission of at most 64 steps: the timed steps' progress shows.
            slosh::batch::Backend::Gpu { runtime, .. } => slosh::batch::Backend::Gpu {
                runtime,
                steps_per_submission: steps.clamp(1, 64) as usize,
            },
            cpu => cpu,
        };
        let bar = ProgressBar::new(steps * repeats as u64);
        let mut batch = on.batch(&case, envs)?;
        let report = bench(batch.as_mut(), &case, 5, steps, repeats, |k| bar.set_position(k))?;
        drop(batch);
        bar.finish_and_clear();
        let cpu = if compare_cpu {
            let mut batch = slosh::batch::Backend::Cpu.batch(&case, 1)?;
            Some(bench(batch.as_mut(), &case, 5, steps, 1, |_| {})?)
        } else {
            None
        };
        let ratio = cpu.as_ref().map(|c| report.particle_steps_per_s / c.particle_steps_per_s);
        if json {
            let mut v = serde_json::to_value(&report)?;
            if let Some(c) = &cpu {
                v["cpu_particle_steps_per_s"] = c.particle_steps_per_s.into();
                v["gpu_to_cpu_ratio"] = ratio.into();
            }
            println!("{}", serde_json::to_string(&v)?);
            return Ok(());
        }
        let r = &report;
        let memory = r.device.as_ref().map_or(String::new(), |d| {
            format!(", {:.1} MB per tank", d.device_memory_per_tank_bytes as f64 / 1e6)
        });
        println!(
            "{} on {}: {} tank(s), {} fluid particles, {} acoustic steps ({} per advection step) \
             in {:.2} s: {:.3} M particle-steps/s ({:.3} M per tank), {:.1} wall s per \
             simulated s{memory}",
            r.case,
            r.adapter,
            r.envs,
            r.fluid_particles,
            r.acoustic_steps,
            r.acoustic_steps_per_advection_step,
            r.wall_time_s,
            r.particle_steps_per_s / 1e6,
            r.particle_steps_per_s_per_tank / 1e6,
            r.wall_s_per_simulated_s,
        );
        if let (Some(c), Some(ratio)) = (&cpu, ratio) {
            println!(
                "CPU path, same case: {:.3} M particle-steps/s; GPU/CPU = {ratio:.2}",
                c.particle_steps_per_s / 1e6
            );
        }
        if r.repeats > 1 {
            println!(
                "median of {} repeats, spread {:.1} %",
                r.repeats,
                100.0 * r.particle_steps_per_s_spread
            );
        }
        if let Some(d) = &r.device {
            println!(
                "{:.1} commands per acoustic step ({} dispatches, {} compute passes, {} copies \
                 per advection step)",
                d.commands_per_acoustic_step,
                d.commands_per_advection_step.dispatches,
                d.commands_per_advection_step.compute_passes,
                d.commands_per_advection_step.copies
            );
        }
        for (pass, s) in &r.passes {
            println!("  {pass:<22} {:.3} ms/call", s * 1e3);
        }
        if let Some(s) = r.solid_sub_step_s {
            println!(
                "  solid sub-step         {:.4} ms ({} baffle particles, {} sub-steps per \
                 acoustic step)",
                s * 1e3,
                r.solid_particles,
                r.solid_sub_steps
            );
        }
        Ok(())
    }
}

/// `slosh bench --learner` (the `learner` feature).
#[cfg(feature = "learner")]
fn bench_learner(json: bool, updates: u64) -> Result<()> {
    let r = slosh::rl::bench::bench_learner(
        &slosh::rl::config::TrainConfig::default(),
        slosh::env::tank::OBS_LEN_ELASTIC,
        updates,
    );
    if json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!(
            "{} TD3 updates (batch {}, hidden {:?}, {} replay) on {} with {} threads in \
             {:.2} s: {:.1} updates/s",
            r.updates,
            r.batch_size,
            r.hidden,
            r.replay,
            r.device,
            r.torch_threads,
            r.seconds,
            r.updates_per_s
        );
    }
    Ok(())
}

#[cfg(not(feature = "learner"))]
fn bench_learner(_: bool, _: u64) -> Result<()> {
    Err(super::no_learner("slosh bench --learner"))
}
