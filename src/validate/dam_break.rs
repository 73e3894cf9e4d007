//! Dam break (Koshizuka & Oka 1996): a water column L wide and 2L high released at the left wall
//! of the tank. The surge front `x/L` is compared, for `T = t·sqrt(2g/L) ∈ [1, 3]`, with Koshizuka
//! & Oka's own MPS simulation of the column: a converged particle method, the pass/fail
//! reference. Their experiment's front runs 11–22 % behind that simulation at the same points
//! (T = 1.153: the MPS front +12.7 % ahead, T = 2.719: +21.6 %), as slosh's front does, so the
//! gap to the experiment is reported as information only. A run at dp/2 follows and its front is reported beside the
//! first, to show what resolution changes.

use serde_json::{json, Value};

use super::{interpolate, read_table, ValidateError, ValidationReport};
use crate::batch::{hold, Backend};
use crate::case::Case;
use crate::sph::measure::front_position;

pub const CASE: &str = include_str!("../../assets/cases/validation/dam_break.toml");
/// The pass/fail reference: Koshizuka & Oka's MPS simulation.
pub const REFERENCE: &str = include_str!("../../assets/validation/koshizuka_oka_1996_mps.dat");
/// Information: Koshizuka & Oka's experiment.
pub const EXPERIMENT: &str = include_str!("../../assets/validation/koshizuka_oka_1996_exp.dat");

/// Allowed relative error of the front position at each point of the reference in the window.
pub const FRONT_TOLERANCE: f64 = 0.05;
/// The compared window of dimensionless time `T = t sqrt(2g/L)`.
pub const WINDOW: [f64; 2] = [1.0, 3.0];

/// The surge front of one run: dimensionless time and front position.
struct Front {
    dp: f64,
    particles: usize,
    t: Vec<f64>,
    z: Vec<f64>,
}

impl Front {
    /// The front compared with `table` at its points inside the window: the largest relative
    /// error and one JSON object per point.
    fn compare(&self, table: &[(f64, f64)], key: &str) -> (f64, Vec<Value>) {
        let mut worst = 0.0f64;
        let mut points = Vec::new();
        for &(t, z_ref) in table.iter().filter(|p| p.0 >= WINDOW[0] && p.0 <= WINDOW[1]) {
            let z = interpolate(&self.t, &self.z, t);
            let err = (z - z_ref) / z_ref;
            worst = worst.max(err.abs());
            points.push(json!({"T": t, "Z_sim": z, key: z_ref, "error_rel": err}));
        }
        (worst, points)
    }
}

/// The column's width L (m): the first fluid block's, else the tank's length.
fn column(case: &Case) -> f64 {
    case.fluid.blocks.first().map(|b| b.x[1] - b.x[0]).unwrap_or(case.tank.length)
}

/// Runs `case` to the end of the window, recording the front after every advection step.
fn front(
    case: &Case,
    backend: &Backend,
    progress: &mut dyn FnMut(f64),
) -> Result<Front, ValidateError> {
    let column = column(case);
    let time_scale = (2.0 * case.gravity.g / column).sqrt();
    // Up to the end of the window: the surge reaches the far wall near T = 3 and its run-up jet
    // is not part of the comparison.
    let t_end = WINDOW[1] / time_scale;
    let mut batch = backend.batch(case, 1)?;
    let dp = batch.params().dp;
    let z0 = front_position(&batch.read_state()?[0].fluid, dp) as f64 / column;
    let (mut t, mut z) = (vec![0.0], vec![z0]);
    while batch.time() < t_end {
        batch.advance(1, &mut hold)?;
        let sim = &batch.read_state()?[0];
        t.push(sim.time() * time_scale);
        z.push(front_position(&sim.fluid, dp) as f64 / column);
        progress(sim.time() / t_end);
    }
    let particles = batch.read_state()?[0].fluid.len();
    Ok(Front { dp: case.resolution.dp, particles, t, z })
}

pub fn run(
    case: &Case,
    backend: &Backend,
    progress: &mut dyn FnMut(f64),
) -> Result<ValidationReport, ValidateError> {
    let column = column(case);
    // The finer run has 4× the particles and half the steps: about 8× the cost.
    let coarse = front(case, backend, &mut |f| progress(f / 9.0))?;
    let finer_case = case.with_dp(case.resolution.dp / 2.0);
    finer_case.validate()?;
    let finer = front(&finer_case, backend, &mut |f| progress((1.0 + 8.0 * f) / 9.0))?;
    progress(1.0);

    let reference = read_table(REFERENCE);
    let experiment = read_table(EXPERIMENT);
    let (worst, points) = coarse.compare(&reference, "Z_mps");
    let (worst_exp, points_exp) = coarse.compare(&experiment, "Z_exp");
    let (worst_finer, points_finer) = finer.compare(&reference, "Z_mps");
    // The two resolutions against each other at the reference's points.
    let resolution_change = reference
        .iter()
        .filter(|p| p.0 >= WINDOW[0] && p.0 <= WINDOW[1])
        .map(|&(t, _)| {
            let (zc, zf) =
                (interpolate(&coarse.t, &coarse.z, t), interpolate(&finer.t, &finer.z, t));
            ((zf - zc) / zc).abs()
        })
        .fold(0.0f64, f64::max);
    Ok(ValidationReport {
        case: "dam-break".into(),
        metrics: json!({
            "dp_m": coarse.dp,
            "column_over_dp": column / coarse.dp,
            "fluid_particles": coarse.particles,
            "max_front_error_rel": worst,
            "points": points,
            "experiment": {
                "note": "information, not the pass/fail reference",
                "max_front_error_rel": worst_exp,
                "points": points_exp,
            },
            "finer": {
                "dp_m": finer.dp,
                "column_over_dp": column / finer.dp,
                "fluid_particles": finer.particles,
                "max_front_error_rel": worst_finer,
                "points": points_finer,
            },
            "max_front_change_rel_finer": resolution_change,
        }),
        reference: json!({
            "data": "Koshizuka & Oka 1996, their MPS simulation of the column (a converged \
                     particle method, not the experiment), Z = x_front/L against T = t sqrt(2g/L)",
            "experiment": "Koshizuka & Oka 1996 experiment, reported under metrics.experiment",
            "column_L_m": column,
        }),
        tolerance: json!({"max_front_error_rel": FRONT_TOLERANCE, "T_window": WINDOW}),
        pass: worst <= FRONT_TOLERANCE && !points.is_empty(),
    })
}
