//! The coupling's stability diagnostic: runs a case with its baffle on the CPU path and prints,
//! every `EVERY` advection steps, the fastest fluid particle and the fastest free baffle particle
//! (relative to the base) with where they are, the pressure range and the baffle's kinetic
//! energy, and the baffle's row spacings (the distance between neighbouring particles of a
//! material row, in dp: how many free rows leave 0.7–1.3 dp, the extremes and their heights),
//! until `T_END` (s) or a guard trip.
//!
//!     cargo run --release --example stability_probe -- CASE [T_END] [EVERY]
//!
//! Variants, each set in the environment, for the experiments behind `solid_sub_cycle`'s choice
//! of the velocity the fluid sees:
//! - `ACOUSTIC_STEPS=n`: n acoustic steps per advection step instead of the case's;
//! - `SUB_STEPS_FACTOR=k`: k times the solid sub-steps per acoustic step;
//! - `DAMPING=κ`: the solid's artificial damping factor (default 0.25);
//! - `CLIP=1`: the wall-pressure extrapolation clipped at zero (SPHinXsys);
//! - `ROWS_ABOVE=y`: with each line, the velocity of both baffle columns in every particle row
//!   above y (m), to see the shape of a growing mode;
//! - `DRY=f`: the baffle alone (no fluid) under gravity at f times its sub-step, to find the
//!   solid's own stability limit;
//! - `SHOW_ROW=1`: with the row spacings, the row of the largest spacing and two rows on each
//!   side: every particle's displacement (dp), velocity and `F` (README, "The paper case's
//!   baffle and f32 positions", has what it showed).

use slosh::case::Case;
use slosh::math::Vec2;
use slosh::solid::BaseMotion;
use slosh::sph::simulation::TankSimulation;

fn env<T: std::str::FromStr>(key: &str) -> Option<T> {
    std::env::var(key).ok().and_then(|v| v.parse().ok())
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        anyhow::bail!("usage: stability_probe CASE [T_END] [EVERY]");
    };
    let case = Case::load(std::path::Path::new(path))?;
    let t_end: f64 = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(0.2);
    let every: u64 = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(20);
    let mut sim = TankSimulation::new(&case);
    anyhow::ensure!(sim.baffle.is_some(), "{path}: no coupled baffle (fixed or none)");
    if env::<u32>("CLIP") == Some(1) {
        sim.params.clip_wall_pressure = true;
    }
    let b = sim.baffle.as_mut().expect("checked above");
    if let Some(kappa) = env("DAMPING") {
        b.solid.params.damping_factor = kappa;
    }
    if let Some(n) = env::<u32>("ACOUSTIC_STEPS") {
        sim.params.acoustic_steps = n.max(1);
        sim.params.acoustic_dt = sim.params.advection_dt / sim.params.acoustic_steps as f32;
        // Keep the solid sub-step at or below the case's.
        b.sub_steps = (sim.params.acoustic_dt / b.sub_dt).ceil().max(1.0) as u32;
    }
    if let Some(k) = env::<u32>("SUB_STEPS_FACTOR") {
        b.sub_steps *= k.max(1);
    }
    b.sub_dt = sim.params.acoustic_dt / b.sub_steps as f32;
    if let Some(factor) = env("DRY") {
        dry(&mut sim, factor, t_end);
        return Ok(());
    }
    let rows_above: Option<f32> = env("ROWS_ABOVE");
    let p = sim.params;
    let b = sim.baffle.as_ref().expect("checked above");
    println!(
        "{}: {} fluid particles, Dt = {:.3e} s, {} acoustic steps of {:.3e} s, {} solid sub-steps \
         of {:.3e} s",
        case.name,
        sim.fluid.len(),
        p.advection_dt,
        p.acoustic_steps,
        p.acoustic_dt,
        b.sub_steps,
        b.sub_dt
    );
    while sim.time() < t_end {
        let result = sim.step(None);
        if sim.steps().is_multiple_of(every.max(1)) || result.is_err() {
            print_line(&sim, rows_above);
        }
        if let Err(trip) = result {
            println!("trip: {trip}");
            break;
        }
    }
    Ok(())
}

/// The index and value of the largest `f(i)` over `items`.
fn argmax(items: impl Iterator<Item = (usize, f32)>) -> (usize, f32) {
    items.fold((0, f32::MIN), |a, b| if b.1 > a.1 { b } else { a })
}

fn print_line(sim: &TankSimulation, rows_above: Option<f32>) {
    let b = sim.baffle.as_ref().expect("a coupled baffle");
    let (body, reference) = (&b.solid.body, &b.solid.reference);
    let base_vel = b.base_motion(0.0).velocity;
    let (fi, fv) = argmax(sim.fluid.vel.iter().map(|v| v.norm()).enumerate());
    let free = (0..body.len()).filter(|&i| !reference.constrained[i]);
    let (si, sv) = argmax(free.map(|i| (i, (body.vel[i] - base_vel).norm())));
    let (fp, sp) = (sim.fluid.pos[fi], reference.pos0[si]);
    let p_max = sim.fluid.p.iter().copied().fold(f32::MIN, f32::max);
    let p_min = sim.fluid.p.iter().copied().fold(f32::MAX, f32::min);
    println!(
        "step {:6} t {:.4} s | fluid {:.3} m/s at ({:.4}, {:.4}) | baffle {:.4} m/s at \
         ({:.4}, {:.4}) | p [{:.0}, {:.0}] Pa | BK {:.3e} J/m",
        sim.steps(),
        sim.time(),
        fv,
        fp.x,
        fp.y,
        sv,
        sp.x,
        sp.y,
        p_min,
        p_max,
        b.solid.kinetic_energy()
    );
    println!("    {}", row_spacings(sim));
    let Some(y_min) = rows_above else { return };
    let (heights, row_of) = b.rows();
    for (row, y) in heights.iter().enumerate().filter(|(_, y)| **y > y_min) {
        let v: Vec<String> = (0..body.len())
            .filter(|&i| row_of[i] as usize == row)
            .map(|i| format!("({:+.4}, {:+.4})", body.vel[i].x, body.vel[i].y))
            .collect();
        println!("    row y = {y:.4} m: v = {}", v.join(" "));
    }
}

/// The spacing of neighbouring particles along each free material row of the baffle (in dp):
/// the rows outside 0.7–1.3 dp, the smallest and the largest spacing with their row heights.
fn row_spacings(sim: &TankSimulation) -> String {
    let b = sim.baffle.as_ref().expect("a coupled baffle");
    let (body, reference) = (&b.solid.body, &b.solid.reference);
    let dp = sim.params.dp;
    let (heights, row_of) = b.rows();
    let (mut outside, mut rows) = (0, 0);
    let (mut lo, mut hi) = ((f32::MAX, 0.0), (f32::MIN, 0.0));
    for (row, &y) in heights.iter().enumerate() {
        let mut members: Vec<usize> = (0..body.len())
            .filter(|&i| row_of[i] as usize == row && !reference.constrained[i])
            .collect();
        if members.len() < 2 {
            continue;
        }
        members.sort_by(|&a, &c| reference.pos0[a].x.total_cmp(&reference.pos0[c].x));
        rows += 1;
        let spacings: Vec<f32> =
            members.windows(2).map(|w| (body.pos[w[1]] - body.pos[w[0]]).norm() / dp).collect();
        if spacings.iter().any(|&d| !(0.7..=1.3).contains(&d)) {
            outside += 1;
        }
        for d in spacings {
            if d < lo.0 {
                lo = (d, y);
            }
            if d > hi.0 {
                hi = (d, y);
            }
        }
    }
    let mut line = format!(
        "rows outside 0.7–1.3 dp: {outside} of {rows} | smallest {:.2} dp at y = {:.4} m | \
         largest {:.2} dp at y = {:.4} m",
        lo.0, lo.1, hi.0, hi.1
    );
    if env::<u32>("SHOW_ROW") == Some(1) {
        // The row of the largest spacing: each particle's displacement (dp) and its F.
        // The row of the largest spacing and the two rows on each side of it.
        let mut members: Vec<usize> =
            (0..body.len()).filter(|&i| (reference.pos0[i].y - hi.1).abs() < 2.5 * dp).collect();
        members.sort_by(|&a, &c| reference.pos0[a].y.total_cmp(&reference.pos0[c].y));
        for i in members {
            let u = (body.pos[i] - reference.pos0[i]) / dp;
            let f = body.deformation[i];
            line += &format!(
                "\n      particle {i} (y0 {:.4}): u = ({:+.3}, {:+.3}) dp, v = ({:+.4}, {:+.4}) m/s, \
                 F = [{:.4} {:+.4}; {:+.4} {:.4}]",
                reference.pos0[i].y,
                u.x,
                u.y,
                body.vel[i].x,
                body.vel[i].y,
                f.xx,
                f.xy,
                f.yx,
                f.yy
            );
        }
    }
    line
}

/// The baffle alone, no fluid, under gravity, at `factor` × its sub-step, base still.
fn dry(sim: &mut TankSimulation, factor: f32, t_end: f64) {
    let b = sim.baffle.as_mut().expect("a coupled baffle");
    let dt = b.sub_dt * factor;
    let steps = (t_end / dt as f64).ceil() as u64;
    let still = BaseMotion::default();
    let gravity = Vec2::new(0.0, -sim.params.gravity);
    println!("dry baffle: sub-step {:.3e} s × {factor} = {dt:.3e} s, {steps} sub-steps", b.sub_dt);
    for k in 1..=steps {
        b.solid.sub_step(dt, gravity, still, still);
        let finite = b.solid.is_finite();
        if k.is_multiple_of((steps / 20).max(1)) || !finite {
            let (bk, be) = (b.solid.kinetic_energy(), b.solid.strain_energy());
            println!("t {:.5} s | BK {bk:.3e} J/m | BE {be:.3e} J/m", k as f64 * dt as f64);
        }
        if !finite {
            println!("the dry baffle diverged");
            break;
        }
    }
}
