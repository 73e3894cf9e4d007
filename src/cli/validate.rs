//! `slosh validate`: one validation case with a progress bar; prints its JSON report and exits
//! with status 1 when it fails.

use anyhow::Result;

use super::progress::Progress;
use super::Backend;

/// `slosh validate`'s arguments.
#[derive(clap::Args)]
pub struct ValidateCmd {
    /// One of: hydrostatic, dam-break, standing-wave, oscillating-plate, baffle-bending,
    /// free-decay, baffle-tank.
    name: String,
    /// Override the particle spacing dp (m), e.g. to run finer than the default (baffle-bending:
    /// the default case's; the paper case's baffle runs at its own).
    #[arg(long)]
    dp: Option<f64>,
    /// Override the baffle's own particle spacing `baffle.dp` (m) of the default case, for
    /// baffle-bending, free-decay and baffle-tank (default: 4 particles across its model
    /// thickness; the paper case's baffle in baffle-bending keeps its own).
    #[arg(long, value_name = "M")]
    baffle_dp: Option<f64>,
    /// Seconds of simulated time for free-decay (each ring-down; default 10) and baffle-tank
    /// (default 60: a 20 s start-up, then the 40 s that its spectrum and its two 10-period
    /// settle windows are taken over).
    #[arg(long)]
    duration: Option<f64>,
    /// Print the report as one line of JSON (default: pretty-printed).
    #[arg(long)]
    json: bool,
    /// The backend the validation's tank runs on (oscillating-plate and baffle-bending: the
    /// solid alone, the device's baffle sub-cycle with no fluid, within one workgroup). The
    /// measurements are the CPU path's code on either, the device's state read back for them.
    #[arg(long, value_enum, default_value_t = Backend::Cpu)]
    backend: Backend,
    /// Use the GPU adapter whose name contains NAME (see `slosh info`).
    #[arg(long, value_name = "NAME")]
    adapter: Option<String>,
}

impl ValidateCmd {
    pub fn run(self) -> Result<()> {
        let ValidateCmd { name, dp, baffle_dp, duration, json, backend, adapter } = self;
        let backend = backend.open(adapter.as_deref())?;
        let mut bar = Progress::new(1.0, &name, "");
        let spacing = slosh::validate::Spacing { dp, baffle_dp };
        let report = slosh::validate::run_at(&name, spacing, duration, &backend, &mut |f| {
            bar.set(f, format!("{:.0} %", 100.0 * f))
        })?;
        bar.finish();
        if json {
            println!("{}", serde_json::to_string(&report)?);
        } else {
            println!("{}", serde_json::to_string_pretty(&report)?);
        }
        if !report.pass {
            eprintln!("validation {name} FAILED");
            std::process::exit(1);
        }
        Ok(())
    }
}
