//! The runs of an evaluation as stored in the cache: the deterministic `none` and expert runs
//! are kept beside the warm start and read back by the next evaluation of the same case.

use std::path::{Path, PathBuf};

use crate::case::Case;
use crate::env::tank::TraceSample;

/// One run of a policy from the warm start: its trace and per-action rewards.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub(super) struct Run {
    pub(super) trace: Vec<TraceSample>,
    pub(super) rewards: Vec<f32>,
    #[serde(skip)]
    pub(super) cached: bool,
}

impl Run {
    pub(super) fn mean_reward(&self) -> f64 {
        self.rewards.iter().map(|&r| r as f64).sum::<f64>() / self.rewards.len().max(1) as f64
    }

    pub(super) fn episode_return(&self, actions: usize) -> Option<f64> {
        (self.rewards.len() >= actions)
            .then(|| self.rewards[..actions].iter().map(|&r| r as f64).sum())
    }
}

/// Version of the stored runs' format and of what their key covers.
const RUN_CACHE_FORMAT: u32 = 1;

/// Where the run of the deterministic policy `key` on `case` is stored: named after the case
/// and the policy, keyed by a hash of the whole case (its output interval sets the trace's
/// samples), the warm start's key, the physics version, the number of actions and the backend
/// (and adapter) that ran it.
pub(super) fn run_cache_path(
    dir: &Path,
    case: &Case,
    key: &str,
    actions: usize,
    backend: &str,
) -> PathBuf {
    use crate::env::warmup::{fnv1a64, warmup_key, PHYSICS_VERSION};
    let text = format!(
        "slosh eval run\nformat {RUN_CACHE_FORMAT}\nphysics {PHYSICS_VERSION}\nwarm start \
         {:016x}\npolicy {key}\nactions {actions}\nbackend {backend}\ncase\n{}",
        warmup_key(case),
        toml::to_string(case).expect("a case serializes to TOML")
    );
    let policy: String =
        key.split(' ').next().unwrap_or("run").chars().filter(|c| c.is_alphanumeric()).collect();
    dir.join(format!("eval-{}-{policy}-{:016x}.json", case.name, fnv1a64(text.as_bytes())))
}

/// The stored run at `path`, if it is there, parses and has `actions` rewards.
pub(super) fn load_run(path: &Path, actions: usize) -> Option<Run> {
    let text = std::fs::read_to_string(path).ok()?;
    match serde_json::from_str::<Run>(&text) {
        Ok(run) if run.rewards.len() == actions => Some(Run { cached: true, ..run }),
        Ok(_) | Err(_) => {
            tracing::warn!(
                "{}: not a stored run of {actions} actions; running it again",
                path.display()
            );
            None
        }
    }
}

/// Stores `run` at `path` (atomically; a failure is only logged: the cache is an optimisation).
pub(super) fn store_run(path: &Path, run: &Run) {
    let write = || -> anyhow::Result<()> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        let tmp = path.with_extension(format!("tmp{}", std::process::id()));
        std::fs::write(&tmp, serde_json::to_vec(run)?)?;
        std::fs::rename(&tmp, path)?;
        Ok(())
    };
    if let Err(e) = write() {
        tracing::warn!("evaluation run not cached at {}: {e:#}", path.display());
    }
}
