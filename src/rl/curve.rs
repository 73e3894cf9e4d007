//! The learning-curve PNG: training returns per episode, their running mean over the last 20
//! episodes, the deterministic evaluation returns as markers (one evaluation is one visible
//! point), and horizontal reference lines (the expert's and the uncontrolled episode return),
//! on whole-episode ticks.

use std::path::Path;

use crate::output::plot::{chart, ChartStyle, Series};

/// `rows`: (episode, return, evaluation return on this row); `references`: (label, return).
pub fn plot(
    path: &Path,
    rows: &[(u64, f64, Option<f64>)],
    references: &[(String, f64)],
) -> anyhow::Result<()> {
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
    let (first, last) = match (rows.first(), rows.last()) {
        (Some(a), Some(b)) => (a.0 as f64, b.0 as f64),
        _ => (0.0, 1.0),
    };
    let lines: Vec<Vec<(f64, f64)>> =
        references.iter().map(|(_, v)| vec![(first, *v), (last.max(first + 1.0), *v)]).collect();
    let mut series = vec![
        Series { label: "training return", points: &returns },
        Series { label: "running mean (20 episodes)", points: &running },
        Series { label: "evaluation return (deterministic)", points: &evals },
    ];
    for ((label, _), points) in references.iter().zip(&lines) {
        series.push(Series { label, points });
    }
    let style = ChartStyle { markers: &[2], integer_x: true };
    chart(path, "TD3 learning curve", "training episode", "episode return", &series, style)
}
