//! `progress.csv`, one row per finished training episode, and the learning curve drawn from it.
//! A resumed run cuts the file back to the rows its checkpoint counted.

use std::path::{Path, PathBuf};

use anyhow::{ensure, Context, Result};

use super::checkpoint;

pub const PROGRESS_FILE: &str = "progress.csv";
pub const CURVE_FILE: &str = "learning_curve.png";
/// The final evaluation's figures, `DIR/eval/final.json` (written by `slosh train`).
pub const FINAL_FILE: &str = "final.json";

/// Columns of `progress.csv`.
pub const PROGRESS_HEADER: &str = "episode,round,env,env_steps,wall_time_s,return,length,\
critic_loss,actor_loss,blow_ups,eval_return,eval_eta_mean_m,gradient_steps,bc_weight";

/// One finished training episode (a row of `progress.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeRecord {
    pub episode: u64,
    pub round: u64,
    pub env: usize,
    pub env_steps: u64,
    pub wall_time_s: f64,
    pub episode_return: f64,
    pub length: u64,
    pub critic_loss: Option<f64>,
    pub actor_loss: Option<f64>,
    pub blow_ups: u64,
    pub eval_return: Option<f64>,
    pub eval_eta_mean: Option<f64>,
    /// Gradient steps so far (pre-training included), at the end of the episode's round.
    pub gradient_steps: u64,
    /// The behaviour-cloning weight β at the end of the round (0 for pure TD3).
    pub bc_weight: f64,
}

impl EpisodeRecord {
    pub(crate) fn csv_row(&self) -> String {
        let opt = |v: Option<f64>| v.map(|x| format!("{x}")).unwrap_or_default();
        format!(
            "{},{},{},{},{:.3},{},{},{},{},{},{},{},{},{}",
            self.episode,
            self.round,
            self.env,
            self.env_steps,
            self.wall_time_s,
            self.episode_return,
            self.length,
            opt(self.critic_loss),
            opt(self.actor_loss),
            self.blow_ups,
            opt(self.eval_return),
            opt(self.eval_eta_mean),
            self.gradient_steps,
            self.bc_weight
        )
    }
}

/// Keeps the first `rows` data rows of `progress.csv` (the header stays).
pub(crate) fn truncate_progress(path: &Path, rows: u64) -> Result<()> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default();
    ensure!(header == PROGRESS_HEADER, "{}: unexpected header {header:?}", path.display());
    let kept: Vec<&str> = lines.take(rows as usize).collect();
    ensure!(
        kept.len() as u64 == rows,
        "{}: has {} rows, the checkpoint counted {rows}",
        path.display(),
        kept.len()
    );
    let mut out = String::with_capacity(text.len());
    out.push_str(PROGRESS_HEADER);
    out.push('\n');
    for l in kept {
        out.push_str(l);
        out.push('\n');
    }
    checkpoint::write_atomic(path, out.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

/// Reads `progress.csv` back as (episode, return) and evaluation points, for the curve.
pub fn read_progress(path: &Path) -> Result<Vec<(u64, f64, Option<f64>)>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        ensure!(
            cols.len() == 14,
            "{}:{}: {} columns, expected 14",
            path.display(),
            i + 1,
            cols.len()
        );
        let episode: u64 =
            cols[0].parse().with_context(|| format!("{}:{}", path.display(), i + 1))?;
        let ret: f64 = cols[5].parse().with_context(|| format!("{}:{}", path.display(), i + 1))?;
        let eval = if cols[10].is_empty() { None } else { cols[10].parse().ok() };
        out.push((episode, ret, eval));
    }
    Ok(out)
}

/// The reference returns in `DIR/eval/final.json`, when it is there: the expert's and the
/// uncontrolled run's return over their first training episode's worth of actions.
fn reference_returns(dir: &Path) -> Vec<(String, f64)> {
    let path = dir.join("eval").join(FINAL_FILE);
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Vec::new();
    };
    let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) else {
        tracing::warn!("{}: not JSON; the curve has no reference lines", path.display());
        return Vec::new();
    };
    let n = v["episode_actions"].as_u64().unwrap_or(0);
    [("expert", &v["expert"]["episode_return"]), ("no control", &v["episode_return_uncontrolled"])]
        .into_iter()
        .filter_map(|(label, x)| {
            Some((format!("{label} (final evaluation, {n} actions)"), x.as_f64()?))
        })
        .collect()
}

/// `DIR/learning_curve.png` from `DIR/progress.csv`: episode returns, their running mean, the
/// evaluation returns as markers, and (after the final evaluation) the expert's and the
/// uncontrolled episode returns as horizontal lines.
pub fn write_learning_curve(dir: &Path) -> Result<PathBuf> {
    let rows = read_progress(&dir.join(PROGRESS_FILE))?;
    let path = dir.join(CURVE_FILE);
    super::curve::plot(&path, &rows, &reference_returns(dir))?;
    Ok(path)
}
