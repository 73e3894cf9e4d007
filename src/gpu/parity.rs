//! `slosh bench --backend gpu --parity`: a few advection steps of one tank on the device and on
//! the CPU path from the same state, and the largest gaps between their fields. A check that an
//! adapter computes the schedule the CPU path computes, runnable on any machine (the parity tests
//! in `tests/` are the strict ones, with their tolerances argued there).
//!
//! The fluid is compared particle by nearest particle ([`nearest_match`]): the reorder by cell
//! of every advection step can order two particles of one cell differently on the two paths once
//! a rounding put one of them on the other side of a cell edge. The baffle's particles keep their
//! order and are compared by index.

use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

use serde::Serialize;

use crate::case::Case;
use crate::gpu::{GpuBatch, GpuRuntime};
use crate::math::Vec2;
use crate::probes::ProbeLayout;
use crate::sph::simulation::TankSimulation;

/// The largest gaps after `advection_steps` steps. A field's relative gap is its largest
/// difference over the largest magnitude of the CPU's field.
#[derive(Debug, Clone, Serialize)]
pub struct ParityReport {
    pub adapter: String,
    /// The adapter's kind: `discrete_gpu`, `integrated_gpu`, `cpu`, ...
    pub device_type: String,
    pub case: String,
    pub advection_steps: u64,
    pub acoustic_steps: u64,
    pub fluid_particles: usize,
    /// Largest distance between a device particle and its nearest CPU particle (m), both ways.
    pub fluid_position_gap_m: f64,
    /// The same, in particle spacings.
    pub fluid_position_gap_dp: f64,
    pub fluid_velocity_rel_gap: f64,
    /// The scales of the relative gaps: the CPU's largest fluid speed (m/s), density and
    /// pressure magnitude, and baffle speed.
    pub fluid_speed_max_m_s: f64,
    pub fluid_density_max: f64,
    pub fluid_pressure_max_pa: f64,
    pub fluid_density_rel_gap: f64,
    pub fluid_pressure_rel_gap: f64,
    /// Baffle particles compared (0 without a coupled baffle).
    pub baffle_particles: usize,
    pub baffle_position_gap_m: Option<f64>,
    pub baffle_velocity_rel_gap: Option<f64>,
    pub baffle_speed_max_m_s: Option<f64>,
    /// Wall time of the device's steps and the CPU's (s).
    pub gpu_wall_s: f64,
    pub cpu_wall_s: f64,
}

/// For every point of `a`, the index of its nearest point in `b` (`b` must not be empty).
/// Searches a grid of cell size `cell` around each point, then everything if that finds none.
pub fn nearest_match(a: &[Vec2], b: &[Vec2], cell: f32) -> Vec<usize> {
    let key = |p: Vec2| ((p.x / cell).floor() as i32, (p.y / cell).floor() as i32);
    let mut grid: HashMap<(i32, i32), Vec<usize>> = HashMap::new();
    for (j, q) in b.iter().enumerate() {
        grid.entry(key(*q)).or_default().push(j);
    }
    let nearest = |p: Vec2, candidates: &mut dyn Iterator<Item = usize>| {
        candidates.map(|j| ((p - b[j]).norm(), j)).min_by(|x, y| x.0.total_cmp(&y.0)).map(|m| m.1)
    };
    a.iter()
        .map(|p| {
            let (i, j) = key(*p);
            let mut near = (-1..=1)
                .flat_map(|di| (-1..=1).map(move |dj| (i + di, j + dj)))
                .filter_map(|k| grid.get(&k))
                .flatten()
                .copied();
            nearest(*p, &mut near).unwrap_or_else(|| {
                nearest(*p, &mut (0..b.len())).expect("nearest_match needs a non-empty b")
            })
        })
        .collect()
}

/// The largest distance from a point of `a` to the nearest point of `b`, both ways: the gap
/// between two sets of positions whatever their order.
pub fn matched_gap(a: &[Vec2], b: &[Vec2], cell: f32) -> f32 {
    let one_way = |a: &[Vec2], b: &[Vec2]| {
        let m = nearest_match(a, b, cell);
        a.iter().zip(&m).map(|(p, &j)| (*p - b[j]).norm()).fold(0.0, f32::max)
    };
    one_way(a, b).max(one_way(b, a))
}

/// The largest `norm` over `x`.
fn largest<T: Copy>(x: &[T], norm: impl Fn(T) -> f32) -> f64 {
    x.iter().map(|&v| norm(v)).fold(0.0f32, f32::max) as f64
}

/// Largest `|a - b|` over the largest `|b|` (0 when `b` is all zero).
fn rel_gap<T: Copy>(a: &[T], b: &[T], norm: impl Fn(T) -> f32, diff: impl Fn(T, T) -> T) -> f64 {
    let scale = largest(b, &norm) as f32;
    let gap = a.iter().zip(b).map(|(&x, &y)| norm(diff(x, y))).fold(0.0f32, f32::max);
    if scale > 0.0 {
        (gap / scale) as f64
    } else {
        gap as f64
    }
}

/// Runs `advection_steps` steps of one tank of `case` (base still, no control) on the device
/// and on the CPU path from the same initial state, and compares the fields.
pub fn parity_check(
    runtime: Arc<GpuRuntime>,
    case: &Case,
    advection_steps: u64,
) -> anyhow::Result<ParityReport> {
    let mut cpu = TankSimulation::new(case);
    let layout = ProbeLayout::from_case(case);
    let steps_per_submission = advection_steps.clamp(1, 64) as usize;
    let mut gpu =
        GpuBatch::new(runtime.clone(), std::slice::from_ref(&cpu), &layout, steps_per_submission)?;
    let t0 = Instant::now();
    gpu.advance(advection_steps)?;
    let gpu_wall_s = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    for _ in 0..advection_steps {
        cpu.step(None)?;
    }
    let cpu_wall_s = t0.elapsed().as_secs_f64();

    let g = &gpu.read_fluid()[0];
    let c = &cpu.fluid;
    let dp = cpu.params.dp;
    let m = nearest_match(&g.pos, &c.pos, dp);
    let matched = |v: &[f32]| m.iter().map(|&j| v[j]).collect::<Vec<f32>>();
    let matched_vec = |v: &[Vec2]| m.iter().map(|&j| v[j]).collect::<Vec<Vec2>>();
    let scalar = |a: &[f32], b: &[f32]| rel_gap(a, &matched(b), |x: f32| x.abs(), |x, y| x - y);
    let vector = |a: &[Vec2], b: &[Vec2]| {
        rel_gap(a, &matched_vec(b), |x: Vec2| x.norm(), |x: Vec2, y: Vec2| x - y)
    };
    // Both ways: a device particle's nearest CPU particle (m), and a CPU particle's nearest.
    let back = nearest_match(&c.pos, &g.pos, dp);
    let one_way = |a: &[Vec2], b: &[Vec2], m: &[usize]| {
        a.iter().zip(m).map(|(p, &j)| (*p - b[j]).norm()).fold(0.0, f32::max)
    };
    let position_gap = one_way(&g.pos, &c.pos, &m).max(one_way(&c.pos, &g.pos, &back)) as f64;

    let (baffle_particles, baffle_position_gap_m, baffle_velocity_rel_gap, baffle_speed_max_m_s) =
        match (gpu.read_baffle().first(), cpu.baffle.as_ref()) {
            (Some(gb), Some(b)) => {
                let body = &b.solid.body;
                let gap = gb.displacement.iter().zip(&body.displacement);
                let pos = gap.map(|(x, y)| (*x - *y).norm());
                (
                    body.pos.len(),
                    Some(pos.fold(0.0f32, f32::max) as f64),
                    Some(rel_gap(&gb.vel, &body.vel, |x: Vec2| x.norm(), |x, y| x - y)),
                    Some(largest(&body.vel, |x: Vec2| x.norm())),
                )
            }
            _ => (0, None, None, None),
        };
    Ok(ParityReport {
        adapter: runtime.ctx.adapter.name.clone(),
        device_type: runtime.ctx.adapter.device_type.clone(),
        case: case.name.clone(),
        advection_steps,
        acoustic_steps: advection_steps * cpu.params.acoustic_steps as u64,
        fluid_particles: c.len(),
        fluid_position_gap_m: position_gap,
        fluid_position_gap_dp: position_gap / dp as f64,
        fluid_velocity_rel_gap: vector(&g.vel, &c.vel),
        fluid_speed_max_m_s: largest(&c.vel, |x: Vec2| x.norm()),
        fluid_density_max: largest(&c.rho, f32::abs),
        fluid_pressure_max_pa: largest(&c.p, f32::abs),
        fluid_density_rel_gap: scalar(&g.rho, &c.rho),
        fluid_pressure_rel_gap: scalar(&g.p, &c.p),
        baffle_particles,
        baffle_position_gap_m,
        baffle_velocity_rel_gap,
        baffle_speed_max_m_s,
        gpu_wall_s,
        cpu_wall_s,
    })
}
