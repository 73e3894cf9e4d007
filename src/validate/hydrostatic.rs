//! Hydrostatic tank: water at rest after a gravity ramp. Checks the bulk pressure against
//! `ρ0 g (d - y)`, the decay of the kinetic energy, and that no particle crosses a wall.

use serde_json::json;

use super::{ValidateError, ValidationReport};
use crate::batch::{hold, steps_until, Backend};
use crate::case::Case;

pub const CASE: &str = include_str!("../../assets/cases/validation/hydrostatic.toml");

/// Allowed bulk pressure error, relative to `ρ0 g d`.
pub const PRESSURE_TOLERANCE: f64 = 0.02;

pub fn run(
    case: &Case,
    backend: &Backend,
    progress: &mut dyn FnMut(f64),
) -> Result<ValidationReport, ValidateError> {
    let mut batch = backend.batch(case, 1)?;
    let (d, g, rho0) = (case.fluid.depth, case.gravity.g, case.fluid.density);
    let (length, height) = (case.tank.length as f32, case.tank.height as f32);
    let duration = case.output.duration;
    let ramp = case.gravity.ramp_time;
    let h = batch.params().h as f64;
    // Pressure is averaged over the last second, in horizontal layers 2 dp thick, over the bulk:
    // at least 2h (the kernel support) from the walls and from the free surface.
    let average_from = (duration - 1.0).max(ramp);
    let layer = 2.0 * case.resolution.dp;
    let layers = (d / layer).ceil() as usize;
    let mut p_sum = vec![0.0f64; layers];
    let mut y_sum = vec![0.0f64; layers];
    let mut count = vec![0u64; layers];
    let mut energy: Vec<(f64, f64)> = Vec::new();
    let mut escaped = 0usize;
    let mut next_sample = 0.0;
    while batch.time() < duration {
        // Every step's clock is checked against the next sample: run to the first one at or
        // after it (or at the end), then look.
        let n = steps_until(batch.as_ref(), |t| t >= next_sample || t >= duration);
        batch.advance(n, &mut hold)?;
        let t = batch.time();
        if t < next_sample {
            continue;
        }
        let sim = &batch.read_state()?[0];
        next_sample += case.output.interval;
        progress(t / duration);
        energy.push((t, sim.kinetic_energy()));
        escaped += sim
            .fluid
            .pos
            .iter()
            .filter(|p| !(p.x > 0.0 && p.x < length && p.y > 0.0 && p.y < height))
            .count();
        if t >= average_from {
            for (pos, &p) in sim.fluid.pos.iter().zip(&sim.fluid.p) {
                let (x, y) = (pos.x as f64, pos.y as f64);
                if x < 2.0 * h || x > length as f64 - 2.0 * h || y < 2.0 * h || y > d - 2.0 * h {
                    continue;
                }
                let k = ((y / layer) as usize).min(layers - 1);
                p_sum[k] += p as f64;
                y_sum[k] += y;
                count[k] += 1;
            }
        }
    }
    let scale = rho0 * g * d;
    let mut worst = 0.0f64;
    let mut profile = Vec::new();
    for k in 0..layers {
        if count[k] == 0 {
            continue;
        }
        let (p, y) = (p_sum[k] / count[k] as f64, y_sum[k] / count[k] as f64);
        let exact = rho0 * g * (d - y);
        worst = worst.max((p - exact).abs() / scale);
        profile.push(json!({"y_m": y, "p_Pa": p, "exact_Pa": exact}));
    }
    // Kinetic energy in 0.5 s windows after the ramp: the lattice settles (the energy rises
    // for a while after the ramp), then decays. "Decaying" means the mean over the last second is
    // below the largest window mean after the ramp.
    let mean_ke = |a: f64, b: f64| {
        let v: Vec<f64> = energy.iter().filter(|e| e.0 >= a && e.0 < b).map(|e| e.1).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    let windows: Vec<f64> = (0..((duration - ramp) / 0.5).floor() as usize)
        .map(|k| mean_ke(ramp + 0.5 * k as f64, ramp + 0.5 * (k + 1) as f64))
        .collect();
    let ke_peak = windows.iter().copied().fold(0.0, f64::max);
    let ke_late = mean_ke(duration - 1.0, duration + 1.0);
    let decaying = ke_late < ke_peak;
    let sim = &batch.read_state()?[0];
    let fluid_mass = sim.params.mass as f64 * sim.fluid.len() as f64;
    let v_rms = (2.0 * ke_late / fluid_mass).sqrt();
    let pass = worst <= PRESSURE_TOLERANCE && decaying && escaped == 0 && !profile.is_empty();
    Ok(ValidationReport {
        case: "hydrostatic".into(),
        metrics: json!({
            "dp_m": case.resolution.dp,
            "fluid_particles": sim.fluid.len(),
            "duration_s": sim.time(),
            "max_bulk_pressure_error_rel": worst,
            "kinetic_energy_windows_J": windows,
            "kinetic_energy_peak_J": ke_peak,
            "kinetic_energy_last_second_J": ke_late,
            "rms_speed_last_second_m_s": v_rms,
            "kinetic_energy_decaying": decaying,
            "particles_through_walls": escaped,
            "pressure_profile": profile,
        }),
        reference: json!({
            "pressure": "p = rho0 g (d - y), layer means over the last 1 s, bulk >= 2h from walls and surface",
            "rho0_g_d_Pa": scale,
        }),
        tolerance: json!({
            "max_bulk_pressure_error_rel": PRESSURE_TOLERANCE,
            "kinetic_energy": "mean over the last 1 s below the largest 0.5 s window mean after the ramp",
            "particles_through_walls": 0,
        }),
        pass,
    })
}
