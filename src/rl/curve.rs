//! The learning-curve PNG: training returns per episode, their running mean over the last 20
//! episodes, and the deterministic evaluation returns.

use std::path::Path;

use crate::output::plot::{line_chart, Series};

/// `rows`: (episode, return, evaluation return on this row).
pub fn plot(path: &Path, rows: &[(u64, f64, Option<f64>)]) -> anyhow::Result<()> {
    let returns: Vec<(f64, f64)> = rows.iter().map(|r| (r.0 as f64, r.1)).collect();
    let window = 20;
    let running: Vec<(f64, f64)> = (0..rows.len())
        .map(|i| {
            let lo = i.saturating_sub(window - 1);
            let mean = rows[lo..=i].iter().map(|r| r.1).sum::<f64>() / (i + 1 - lo) as f64;
            (rows[i].0 as f64, mean)
        })
        .collect();
    let evals: Vec<(f64, f64)> = rows.iter().filter_map(|r| r.2.map(|e| (r.0 as f64, e))).collect();
    line_chart(
        path,
        "TD3 learning curve",
        "training episode",
        "episode return",
        &[
            Series { label: "training return", points: &returns },
            Series { label: "running mean (20 episodes)", points: &running },
            Series { label: "evaluation return (deterministic)", points: &evals },
        ],
    )
}
