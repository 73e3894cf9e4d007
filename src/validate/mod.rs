//! `slosh validate NAME`: physics checks against published data and closed forms. Each prints one
//! JSON object `{"case", "metrics", "reference", "tolerance", "pass"}`.

pub mod baffle_bending;
pub mod baffle_tank;
pub mod dam_break;
pub mod dry;
pub mod free_decay;
pub mod hydrostatic;
pub mod oscillating_plate;
pub mod standing_wave;

use serde::Serialize;
use serde_json::Value;

use crate::batch::{Backend, BatchError};
use crate::case::{Case, CaseError};
use crate::sph::simulation::GuardError;

/// The validation cases, by the name `slosh validate` takes.
pub const VALIDATIONS: [&str; 7] = [
    "hydrostatic",
    "dam-break",
    "standing-wave",
    "oscillating-plate",
    "baffle-bending",
    "free-decay",
    "baffle-tank",
];
/// The validations that take `--duration`.
pub const TIMED: [&str; 2] = ["free-decay", "baffle-tank"];
/// The validations of the default case's baffle, which take `--baffle-dp`.
pub const WITH_BAFFLE: [&str; 3] = ["baffle-bending", "free-decay", "baffle-tank"];

/// The outcome of one validation.
#[derive(Debug, Clone, Serialize)]
pub struct ValidationReport {
    /// Validation name.
    pub case: String,
    /// What was measured.
    pub metrics: Value,
    /// What it is compared with, and where that comes from.
    pub reference: Value,
    /// The allowed deviation.
    pub tolerance: Value,
    pub pass: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    #[error("unknown validation `{0}`; known: {list}", list = VALIDATIONS.join(", "))]
    Unknown(String),
    #[error(transparent)]
    Case(#[from] CaseError),
    #[error(transparent)]
    Batch(#[from] BatchError),
    #[error(transparent)]
    Solid(#[from] crate::solid::SolidError),
    #[error(
        "--duration is taken by free-decay and baffle-tank only; `{0}` runs for its own fixed time"
    )]
    DurationNotTaken(String),
    #[error("--duration must be a positive number of seconds, got {0}")]
    Duration(f64),
    #[error(
        "--baffle-dp is taken by the validations of the default case's baffle ({list}) only; \
         `{0}` has no baffle",
        list = WITH_BAFFLE.join(", ")
    )]
    BaffleDpNotTaken(String),
    #[error(
        "the solid has {particles} particles, more than the device's solid sub-cycle holds in \
         one workgroup ({capacity} on this adapter); run it coarser (--dp for \
         oscillating-plate, whose finer run has 4x the particles; --baffle-dp for \
         baffle-bending) or with --backend cpu"
    )]
    SolidTooLarge { particles: usize, capacity: u32 },
    #[error("the case has no baffle to bend")]
    NoBaffle,
}

impl From<GuardError> for ValidateError {
    fn from(e: GuardError) -> Self {
        ValidateError::Batch(e.into())
    }
}

/// The particle spacings a validation runs at, where given (else its case's).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Spacing {
    /// The fluid's `resolution.dp` (m), applied with [`Case::with_dp`].
    pub dp: Option<f64>,
    /// The baffle's own `baffle.dp` (m), for the validations of [`WITH_BAFFLE`].
    pub baffle_dp: Option<f64>,
}

/// Runs validation `name` on `backend`, at `dp` if given (else the case's default), for
/// `duration` seconds if given (free-decay and baffle-tank only; else their `DURATION`),
/// reporting progress as a fraction in [0, 1].
pub fn run(
    name: &str,
    dp: Option<f64>,
    duration: Option<f64>,
    backend: &Backend,
    progress: &mut dyn FnMut(f64),
) -> Result<ValidationReport, ValidateError> {
    run_at(name, Spacing { dp, baffle_dp: None }, duration, backend, progress)
}

/// As [`run`], at the fluid's and the baffle's spacing where given (else the case's).
pub fn run_at(
    name: &str,
    spacing: Spacing,
    duration: Option<f64>,
    backend: &Backend,
    progress: &mut dyn FnMut(f64),
) -> Result<ValidationReport, ValidateError> {
    let dp = spacing.dp;
    if spacing.baffle_dp.is_some() && VALIDATIONS.contains(&name) && !WITH_BAFFLE.contains(&name) {
        return Err(ValidateError::BaffleDpNotTaken(name.to_string()));
    }
    if let Some(d) = duration {
        if !VALIDATIONS.contains(&name) {
            return Err(ValidateError::Unknown(name.to_string()));
        }
        if !TIMED.contains(&name) {
            return Err(ValidateError::DurationNotTaken(name.to_string()));
        }
        if !(d.is_finite() && d > 0.0) {
            return Err(ValidateError::Duration(d));
        }
    }
    match name {
        "hydrostatic" => hydrostatic::run(&case(hydrostatic::CASE, dp)?, backend, progress),
        "dam-break" => dam_break::run(&case(dam_break::CASE, dp)?, backend, progress),
        "standing-wave" => standing_wave::run(&case(standing_wave::CASE, dp)?, backend, progress),
        "oscillating-plate" => oscillating_plate::run(dp, backend, progress),
        "baffle-bending" => baffle_bending::run(&default_case(spacing)?, backend, progress),
        "free-decay" => free_decay::run(
            &default_case(spacing)?,
            duration.unwrap_or(free_decay::DURATION),
            backend,
            progress,
        ),
        "baffle-tank" => baffle_tank::run(
            &default_case(spacing)?,
            duration.unwrap_or(baffle_tank::DURATION),
            backend,
            progress,
        ),
        other => Err(ValidateError::Unknown(other.to_string())),
    }
}

/// The built-in default case, at the fluid's and the baffle's spacing if given.
fn default_case(spacing: Spacing) -> Result<Case, CaseError> {
    let mut case = case(crate::case::DEFAULT_CASE_TOML, spacing.dp)?;
    if let (Some(b), Some(dp_s)) = (case.baffle.as_mut(), spacing.baffle_dp) {
        b.dp = Some(dp_s);
        case.validate()?;
    }
    Ok(case)
}

fn case(toml: &str, dp: Option<f64>) -> Result<Case, CaseError> {
    let case = Case::from_toml_str(toml)?;
    match dp {
        Some(dp) => {
            let c = case.with_dp(dp);
            c.validate()?;
            Ok(c)
        }
        None => Ok(case),
    }
}

/// Reads a two-column reference table, skipping `#` comments.
pub fn read_table(text: &str) -> Vec<(f64, f64)> {
    text.lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .filter_map(|l| {
            let mut it = l.split_whitespace().map(|v| v.parse::<f64>());
            match (it.next(), it.next()) {
                (Some(Ok(a)), Some(Ok(b))) => Some((a, b)),
                _ => None,
            }
        })
        .collect()
}

/// Linear interpolation of the series `(t, x)` at `t0` (clamped at the ends).
pub fn interpolate(t: &[f64], x: &[f64], t0: f64) -> f64 {
    match t.iter().position(|&ti| ti >= t0) {
        None => *x.last().unwrap_or(&f64::NAN),
        Some(0) => x[0],
        Some(k) => {
            let a = (t0 - t[k - 1]) / (t[k] - t[k - 1]);
            x[k - 1] + a * (x[k] - x[k - 1])
        }
    }
}
