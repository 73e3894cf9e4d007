//! `slosh train`: the tank environment, the learner's loop, a progress bar, SIGINT, and the final
//! evaluation of the best policy against no control and the expert.

use std::path::PathBuf;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};

use slosh::case::Case;

use crate::cli::progress::{crossed_tenth, Progress};
use slosh::batch::Backend;
use slosh::env::tank::ACTION_INTERVAL;
use slosh::env::{EnvOptions, TankVecEnv};
use slosh::rl::config::TrainConfig;
use slosh::rl::train::{self, EnvTiming, TrainEvent, TrainOptions};

pub struct TrainArgs {
    pub envs: usize,
    pub episodes: Option<u64>,
    pub seed: u64,
    pub out: PathBuf,
    pub resume: Option<PathBuf>,
    pub config: Option<PathBuf>,
    pub set: Vec<String>,
    pub no_eval: bool,
    pub eval_actions: usize,
    pub eval_periods: usize,
    pub episode_actions: usize,
    pub cache: PathBuf,
    /// Run the tanks on the GPU backend (default: the CPU backend).
    pub gpu: bool,
    /// GPU adapter whose name contains this (default: the first one).
    pub adapter: Option<String>,
}

/// The `[train]` config from `--config` and `--set KEY=VALUE` overrides (unknown keys refused).
pub fn config_from_args(config: Option<&PathBuf>, set: &[String]) -> Result<TrainConfig> {
    let base = match config {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            TrainConfig::from_toml_str(&text)
                .map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?
        }
        None => TrainConfig::default(),
    };
    if set.is_empty() {
        return Ok(base);
    }
    let mut table = toml::Value::try_from(&base)?;
    for kv in set {
        let (key, value) = kv
            .split_once('=')
            .with_context(|| format!("--set {kv}: expected KEY=VALUE, e.g. batch_size=128"))?;
        let key = key.trim().trim_start_matches("train.");
        let value: toml::Value = toml::from_str::<toml::Table>(&format!("v = {value}"))
            .map(|mut t| t.remove("v").expect("parsed key"))
            .unwrap_or_else(|_| toml::Value::String(value.trim().to_string()));
        table.as_table_mut().expect("config is a table").insert(key.to_string(), value);
    }
    let config: TrainConfig =
        table.try_into().map_err(|e: toml::de::Error| anyhow::anyhow!("--set: {e}"))?;
    config.validate().map_err(|e| anyhow::anyhow!("--set: {e}"))?;
    Ok(config)
}

/// The training environment as text for the checkpoint: the case (by name and a hash of every
/// field but its output settings) and the episode settings, so a resume on another case is refused.
fn environment(case: &Case, args: &TrainArgs) -> String {
    let mut c = case.clone();
    c.output = Default::default();
    let text = toml::to_string(&c).expect("a case serializes to TOML");
    format!(
        "case {} ({:016x}), {} actions per episode",
        case.name,
        slosh::env::warmup::fnv1a64(text.as_bytes()),
        args.episode_actions
    )
}

extern "C" fn on_sigint(_: libc::c_int) {
    train::request_stop();
}

pub fn run(case: &Case, args: &TrainArgs) -> Result<()> {
    anyhow::ensure!(args.envs >= 1, "--envs must be at least 1, got {}", args.envs);
    let mut config = config_from_args(args.config.as_ref(), &args.set)?;
    if let Some(e) = args.episodes {
        anyhow::ensure!(e >= 1, "--episodes must be at least 1");
        config.episodes = e;
    }
    let (out, resume) = match &args.resume {
        Some(dir) => (dir.clone(), true),
        None => (args.out.clone(), false),
    };
    let info = slosh::rl::torch::torch_info();
    eprintln!(
        "torch {} ({}), learner on {:?}",
        info.version,
        if info.cuda_available { "CUDA available" } else { "CPU only" },
        slosh::rl::torch::device()
    );
    let env_opts = EnvOptions {
        num_envs: args.envs,
        cache_dir: args.cache.clone(),
        episode_actions: args.episode_actions,
        ..EnvOptions::default()
    };
    let runtime = match args.gpu {
        true => Some(slosh::gpu::GpuRuntime::new(args.adapter.as_deref())?),
        false => None,
    };
    let backend = match &runtime {
        None => Backend::Cpu,
        Some(runtime) => {
            eprintln!("tanks on {} ({})", runtime.ctx.adapter.name, runtime.ctx.adapter.backend);
            Backend::gpu(runtime.clone())
        }
    };
    let mut env = TankVecEnv::on(&backend, case, env_opts)?;
    let opts = TrainOptions {
        out: out.clone(),
        resume,
        seed: args.seed,
        episodes_override: if resume { args.episodes } else { None },
        max_rounds_this_call: None,
        timing: EnvTiming {
            action_interval_s: Some(ACTION_INTERVAL),
            excitation_period_s: Some(1.0 / case.excitation.frequency),
        },
        device: None,
        environment: Some(environment(case, args)),
        final_evaluation_follows: !args.no_eval,
    };
    // SAFETY: installs a handler that only stores to an atomic flag.
    unsafe {
        libc::signal(libc::SIGINT, on_sigint as extern "C" fn(libc::c_int) as libc::sighandler_t);
    }

    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template(
            "train [{bar:40}] {msg}, {elapsed_precise} elapsed, ETA {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    let (mut episodes, mut total, mut last_return, mut last_eval) = (0u64, 0u64, None, None);
    let message = |episodes: u64, total: u64, r: Option<f64>, e: Option<f64>| {
        let f = |v: Option<f64>| v.map(|x| format!("{x:.3}")).unwrap_or_else(|| "-".into());
        format!("episode {episodes}/{total}, return {}, eval return {}", f(r), f(e))
    };
    // Without a terminal the bar is hidden (and drops its lines): a run logged to a file
    // still gets every line, and one per episode in place of the bar.
    let say = |line: String| if bar.is_hidden() { eprintln!("{line}") } else { bar.println(line) };
    // In a log, a line at every tenth of the run's env-steps too (an episode of the default
    // case is half an hour here).
    let (started, mut tenths) = (std::time::Instant::now(), 0u64);
    let summary = train::train(&mut env, &config, &opts, &mut |event| match event {
        TrainEvent::Start { counters, total_episodes, resumed } => {
            episodes = counters.episodes;
            total = total_episodes;
            bar.set_length(total_episodes * args.episode_actions as u64);
            bar.set_position(counters.env_steps / args.envs as u64 * args.envs as u64);
            let length = bar.length().unwrap_or(0) as f64;
            crossed_tenth(&mut tenths, bar.position() as f64, length);
            if resumed {
                say(format!(
                    "resumed {} at episode {}, round {}, {} env-steps",
                    out.display(),
                    counters.episodes,
                    counters.rounds,
                    counters.env_steps
                ));
            }
            bar.set_message(message(episodes, total, None, None));
        }
        TrainEvent::Step { env_steps } => {
            bar.set_position(env_steps);
            let length = bar.length().unwrap_or(0);
            if bar.is_hidden() && crossed_tenth(&mut tenths, env_steps as f64, length as f64) {
                let elapsed = started.elapsed().as_secs_f64();
                eprintln!("train: {env_steps} of {length} env-steps, {elapsed:.0} s elapsed");
            }
        }
        TrainEvent::Episode(rec) => {
            episodes = rec.episode;
            last_return = Some(rec.episode_return);
            bar.set_message(message(episodes, total, last_return, last_eval));
            if bar.is_hidden() {
                eprintln!("{}", message(episodes, total, last_return, last_eval));
            }
        }
        TrainEvent::Eval { round, mean_return, eta_mean, best } => {
            last_eval = Some(mean_return);
            say(format!(
                "round {round}: evaluation return {mean_return:.4}, eta_mean {}{}",
                eta_mean.map(|e| format!("{:.2} mm", e * 1e3)).unwrap_or_else(|| "-".into()),
                if best { " (best so far)" } else { "" }
            ));
        }
        TrainEvent::BlowUp { env, round, message } => {
            say(format!("round {round}, tank {env}: blow-up, tank reset ({message})"));
        }
        TrainEvent::Evaluating { round } => {
            say(format!("round {round}: evaluating, {} actions of each tank", args.episode_actions))
        }
        TrainEvent::EvaluationSkipped { round } => say(format!(
            "round {round}: no evaluation round, its policy is the run's only one and the final \
             evaluation measures it"
        )),
        TrainEvent::Checkpoint { .. } => {}
    })?;
    bar.finish_and_clear();
    let c = &summary.counters;
    eprintln!(
        "{} episodes, {} env-steps, {} gradient steps, {} blow-ups in {:.0} s (env {:.0} s, \
         learner {:.0} s); best evaluation return {}; wrote {}",
        c.episodes,
        c.env_steps,
        c.gradient_steps,
        c.blow_ups,
        c.wall_time_s,
        c.env_time_s,
        c.learner_time_s,
        c.best_eval_return.map(|r| format!("{r:.4}")).unwrap_or_else(|| "-".into()),
        out.display()
    );
    if !summary.finished {
        eprintln!("stopped early; continue with: slosh train --resume {}", out.display());
        return Ok(());
    }
    if args.no_eval {
        return Ok(());
    }
    drop(env);
    final_eval(case, &summary, args, &out, runtime.as_ref())
}

/// `slosh eval` of the best policy and of the expert, each against no control, as one table
/// (on the training's device, if it trained on one); `OUT/eval/final.json` with the figures and
/// the run's counters; the learning curve redrawn with the expert's and the uncontrolled
/// episode returns as reference lines. The uncontrolled and the expert runs are deterministic:
/// they are read from the cache when a run before stored them.
fn final_eval(
    case: &Case,
    summary: &train::TrainSummary,
    args: &TrainArgs,
    out: &std::path::Path,
    gpu: Option<&std::sync::Arc<slosh::gpu::GpuRuntime>>,
) -> Result<()> {
    let started = std::time::Instant::now();
    let best = summary.best_policy.display().to_string();
    let labels = ["trained (best)", "expert"];
    let mut trained = slosh::env::policy::from_arg(&best, case, None)?;
    let mut expert = slosh::env::policy::from_arg("expert", case, None)?;
    let eval_dir = out.join("eval");
    let mut policies: [(&mut dyn slosh::env::policy::Policy, Option<std::path::PathBuf>); 2] = [
        (trained.as_mut(), Some(eval_dir.join("best"))),
        (expert.as_mut(), Some(eval_dir.join("expert"))),
    ];
    let opts = slosh::env::eval::EvalOptions {
        actions: args.eval_actions,
        periods: args.eval_periods,
        cache_dir: args.cache.clone(),
        show_progress: true,
        episode_actions: args.episode_actions,
        ..Default::default()
    };
    // The uncontrolled run is shared: three runs side by side, not four (fewer when cached).
    let total = 3 * args.eval_actions;
    let bar = Progress::new(total as f64, "final evaluation", " actions");
    if bar.is_hidden() {
        eprintln!(
            "final evaluation: no control, the best policy and the expert side by side, {} \
             actions each (no control and the expert from the cache when stored there)",
            args.eval_actions
        );
    }
    let bar = std::sync::Mutex::new(bar);
    let reports = slosh::env::eval::eval_many_on(gpu, case, &mut policies, &opts, |k, t| {
        let mut bar = bar.lock().expect("progress");
        bar.set_total(t as f64);
        bar.set(k as f64, format!("{k}/{t}"))
    })?;
    bar.into_inner().expect("progress").finish();
    let rows: Vec<_> = labels.into_iter().zip(reports).collect();
    let table: Vec<(&str, &slosh::env::eval::EvalReport)> =
        rows.iter().map(|(label, r)| (*label, r)).collect();
    print!("{}", slosh::env::eval::comparison_table(&case.name, &table));
    let final_eval_s = started.elapsed().as_secs_f64();
    let (t, e) = (&rows[0].1, &rows[1].1);
    let c = &summary.counters;
    let side = |r: &slosh::env::eval::EvalReport| {
        serde_json::json!({
            "eta_mean_controlled": r.eta_mean_controlled,
            "reduction": r.reduction,
            "eta_mean_first_harmonic_controlled": r.eta_mean_first_harmonic_controlled,
            "episode_return": r.episode_return_controlled,
            "cached": r.cached_controlled,
        })
    };
    let json = serde_json::json!({
        "case": case.name,
        "seed": args.seed,
        "eval_actions": args.eval_actions,
        "periods": t.periods,
        "eta_mean_uncontrolled": t.eta_mean_uncontrolled,
        "eta_mean_first_harmonic_uncontrolled": t.eta_mean_first_harmonic_uncontrolled,
        "episode_return_uncontrolled": t.episode_return_uncontrolled,
        "uncontrolled_cached": t.cached_uncontrolled,
        "episode_actions": args.episode_actions,
        "trained": side(t),
        "expert": side(e),
        "env_steps": c.env_steps,
        "gradient_steps": c.gradient_steps,
        "pretrain_steps": c.pretrain_steps,
        "episodes": c.episodes,
        "wall_time_s": c.wall_time_s + final_eval_s,
        "training_wall_time_s": c.wall_time_s,
        "final_eval_wall_time_s": final_eval_s,
    });
    std::fs::create_dir_all(&eval_dir)?;
    let path = eval_dir.join(train::FINAL_FILE);
    std::fs::write(&path, serde_json::to_string_pretty(&json)? + "\n")
        .with_context(|| format!("writing {}", path.display()))?;
    if let Err(e) = train::write_learning_curve(out) {
        tracing::warn!("learning curve not redrawn: {e:#}");
    }
    eprintln!("wrote {}", path.display());
    Ok(())
}
