//! The sloshing measures of a run's `probes.csv`, as `summary.json` gives them: every period's
//! max−min amplitude and first harmonic of η − d at both gauges, `η_mean`, the first-harmonic
//! means, their coefficient of variation and the settle check. For a run written before
//! `summary.json` had the first harmonics, or a run stopped before it wrote its summary.
//!
//!     cargo run --release --example gauge_measures -- CASE DIR/probes.csv
//!
//! `CASE` is the case the run used (a file or a shipped name): it gives the excitation frequency
//! and the depth d. Prints one JSON object.

use std::path::Path;

use serde_json::json;
use slosh::analysis::{
    coefficient_of_variation, eta_mean, period_amplitudes, period_first_harmonics, settling,
};
use slosh::case::Case;
use slosh::simulate::ETA_MEAN_PERIODS;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [case, probes] = args.as_slice() else {
        return Err("usage: gauge_measures CASE PROBES_CSV".into());
    };
    let case = Case::load_or_builtin(Path::new(case))?;
    let text = std::fs::read_to_string(probes).map_err(|e| format!("{probes}: {e}"))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or("empty probes file")?.split(',').collect();
    let column = |name: &str| {
        header.iter().position(|h| *h == name).ok_or(format!("{probes}: no column {name}"))
    };
    let (ct, cl, cr) = (column("t_s")?, column("eta_l_m")?, column("eta_r_m")?);
    let (mut t, mut eta_l, mut eta_r) = (Vec::new(), Vec::new(), Vec::new());
    for (k, line) in lines.enumerate() {
        let row: Vec<f64> = line
            .split(',')
            .map(|v| v.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{probes}: row {}: {e}", k + 2))?;
        t.push(row[ct]);
        eta_l.push(row[cl]);
        eta_r.push(row[cr]);
    }
    let period = 1.0 / case.excitation.frequency;
    let d = case.fluid.depth;
    let amplitudes = period_amplitudes(&t, &eta_l, period, 0.0);
    let first_l = period_first_harmonics(&t, &eta_l, period, 0.0, d);
    let first_r = period_first_harmonics(&t, &eta_r, period, 0.0, d);
    let last = first_l.len().checked_sub(ETA_MEAN_PERIODS).map(|k| &first_l[k..]);
    let report = json!({
        "case": case.name,
        "duration_s": t.last(),
        "eta_mean": eta_mean(&amplitudes, ETA_MEAN_PERIODS),
        "eta_mean_first_harmonic": eta_mean(&first_l, ETA_MEAN_PERIODS),
        "eta_mean_first_harmonic_right": eta_mean(&first_r, ETA_MEAN_PERIODS),
        "first_harmonic_coefficient_of_variation": last.and_then(coefficient_of_variation),
        "settling": settling(&amplitudes, &first_l, ETA_MEAN_PERIODS),
        "period_amplitudes": amplitudes,
        "period_first_harmonic_left": first_l,
        "period_first_harmonic_right": first_r,
    });
    println!("{}", serde_json::to_string_pretty(&report)?);
    Ok(())
}
