//! `slosh eval`: the uncontrolled and the controlled run of a policy from one warm start (or the
//! frequency and depth variants with `--sweep`), with a progress bar, the JSON or the table.

use std::path::PathBuf;

use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};

use slosh::case::Case;

use crate::Backend;

/// `slosh eval`'s arguments.
#[derive(clap::Args)]
pub struct EvalArgs {
    /// Case file (default: the built-in coarse baseline).
    pub case: Option<PathBuf>,
    /// `none`, `expert` or the path of a trained checkpoint.
    #[arg(long, default_value = "expert")]
    pub policy: String,
    /// Expert amplitude A_b (m/s; default: 0.16, 0.15, 0.12 at 0.9, 1.1, 1.3 Hz).
    #[arg(long)]
    pub amplitude: Option<f64>,
    /// Excitation periods averaged in η_mean (the last ones of each run).
    #[arg(long, default_value_t = 10)]
    pub periods: usize,
    /// Actions per run (0.05 s each).
    #[arg(long, default_value_t = 400)]
    pub actions: usize,
    /// Run the variants f = 0.9, 1.1, 1.3 Hz and d = 0.15, 0.25 m and print a table.
    #[arg(long)]
    pub sweep: bool,
    /// Print one JSON object (a list with --sweep).
    #[arg(long)]
    pub json: bool,
    /// Output folder (series, plots, summary; one subfolder per variant with --sweep).
    #[arg(long, default_value = "out/eval")]
    pub out: PathBuf,
    /// Warm-start cache folder.
    #[arg(long, default_value = "cache")]
    pub cache: PathBuf,
    /// Override the particle spacing dp (m).
    #[arg(long)]
    pub dp: Option<f64>,
    #[arg(long, value_enum, default_value_t = Backend::Cpu)]
    pub backend: Backend,
    /// Use the GPU adapter whose name contains NAME (see `slosh info`).
    #[arg(long, value_name = "NAME")]
    pub adapter: Option<String>,
}

pub fn run(case: &Case, args: EvalArgs) -> Result<()> {
    let EvalArgs {
        policy,
        amplitude,
        periods,
        actions,
        sweep,
        json,
        out,
        cache,
        backend,
        adapter,
        ..
    } = args;
    let runtime = if backend == Backend::Gpu {
        Some(slosh::gpu::GpuRuntime::new(adapter.as_deref())?)
    } else {
        None
    };
    if let Some(r) = &runtime {
        anyhow::bail!(
            "slosh eval --backend gpu found {} ({}), but the evaluation records the \
             η_l, energy and baffle traces every output interval, which the GPU \
             environment does not read back yet (use --backend cpu)",
            r.ctx.adapter.name,
            r.ctx.adapter.backend
        );
    }
    let cases = if sweep { slosh::env::eval::sweep_variants(case)? } else { vec![case.clone()] };
    let mut reports = Vec::new();
    for c in &cases {
        let mut p = slosh::env::policy::from_arg(&policy, c, amplitude)?;
        let opts = slosh::env::eval::EvalOptions {
            actions,
            periods,
            cache_dir: cache.clone(),
            out: Some(if sweep { out.join(&c.name) } else { out.clone() }),
            show_progress: true,
        };
        let bar = ProgressBar::new((2 * actions) as u64);
        bar.set_style(
            ProgressStyle::with_template(
                "{prefix} [{bar:40}] {pos}/{len} actions, {elapsed_precise} elapsed, ETA {eta}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar.set_prefix(c.name.clone());
        let r = slosh::env::eval::eval(c, p.as_mut(), &opts, |k, _| bar.set_position(k as u64))?;
        bar.finish_and_clear();
        if !r.baffle_driven {
            eprintln!("note: the baffle of {} is held fixed, so no policy can act on it", c.name);
        }
        reports.push(r);
    }
    let brief = |r: &slosh::env::eval::EvalReport| {
        serde_json::json!({
            "eta_mean_uncontrolled": r.eta_mean_uncontrolled,
            "eta_mean_controlled": r.eta_mean_controlled,
            "reduction": r.reduction,
            "case": r.case,
            "policy": r.policy,
            "backend": r.backend,
        })
    };
    if sweep {
        if json {
            let all: Vec<_> = reports.iter().map(brief).collect();
            println!("{}", serde_json::to_string(&all)?);
        } else {
            println!("{}", slosh::env::eval::sweep_table(&reports));
        }
    } else if json {
        println!("{}", serde_json::to_string(&brief(&reports[0]))?);
    } else {
        println!("{}", serde_json::to_string_pretty(&reports[0])?);
    }
    eprintln!("wrote {}", out.display());
    Ok(())
}
