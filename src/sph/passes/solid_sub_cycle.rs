//! The solid sub-cycle of one acoustic step (docs/method.md §3.3–3.4): the fluid force held fixed
//! (this step's pressure, the last second half's dissipation, this advection step's viscous part),
//! the baffle advanced by `sub_steps` sub-steps of `dt_s` (`Σ dt_s = dt`) with its base following
//! the commanded motion, then what the fluid sees of it handed over through the boundary arrays:
//! the velocity at the end of the step and the acceleration averaged over it. On the device this
//! whole loop is one workgroup.
//!
//! The velocity is the end-of-step one, `v(t + dt)`, not the average `v̄ = Δr/dt` of the reference
//! scheme (docs/method.md §3.4, its departures): the fluid's second half takes its own velocities
//! at `t + dt` into the continuity equation and the Riemann dissipation, and the wall's must be
//! taken at the same instant. `v̄` is centred at `t + ½dt`, half a step behind: the pressure that
//! pushes the baffle in the next step then answers the baffle's motion late, and a late restoring
//! force feeds energy into the baffle's fast modes instead of taking it out. With `v̄` the medium
//! case (dp = 3 mm, E = 30 MPa, the baffle 2 particles thick) grew a bending wave of about 7 dp
//! wavelength on the baffle (the two columns moving together, the baffle's kinetic energy ×3 every
//! 20 advection steps) until a fluid particle at the junction with the rigid base passed U_ref at t
//! = 0.109 s; the wave grew faster on a stiffer baffle (E × 4: t = 0.085 s) and not on a softer one
//! (E / 4), and halving the acoustic step hid it. With `v(t + dt)` the same case, and the coarse
//! one, run at the fluid's own acoustic step, without the added-mass bound earlier versions needed
//! (`examples/stability_probe.rs`; README, "How the coupling is kept stable", has the
//! experiments). `ā` stays the average (`Δv̄/dt`): it enters the wall pressure of the prescribed
//! particles only.
//!
//! The fluid gets `ā_s` only where the motion is prescribed (the base, a rigid baffle). For a free
//! elastic particle the reference scheme (docs/method.md §3.4) feeds its own averaged acceleration
//! back into the wall pressure that loads it, `p* = p_f + ρ_f r (a_f - ā_s)·e`: an explicit
//! added-mass loop whose gain is the mass of water within `r` of the wall over the particle's mass.
//! For the polyurethane baffle that gain is above one at every resolution (ρ_s l = 7.5 kg/m²
//! against ~ρ0 · 2h of water per side), and the loop diverges within 20–80 advection steps
//! (measured on the coarse and the paper resolutions). Without it the wall pressure misses `ρ_f r
//! ā_s`, a few pascals for the accelerations a controlled base imposes (~1 m/s², against ~2 kPa
//! hydrostatic at the base).

use crate::math::Vec2;
use crate::sph::baffle::TankBaffle;
use crate::sph::state::BoundaryParticles;

/// `step_offset`: seconds from the start of the advection step to the start of this acoustic
/// step; `body_acceleration`: gravity and excitation (m/s²).
pub fn solid_sub_cycle(
    baffle: &mut TankBaffle,
    boundary: &mut BoundaryParticles,
    dt: f32,
    step_offset: f64,
    body_acceleration: Vec2,
) {
    let body = &mut baffle.solid.body;
    for (i, f) in body.force_from_fluid.iter_mut().enumerate() {
        *f = baffle.coupling.pressure_force[i]
            + baffle.coupling.dissipation_force[i]
            + baffle.coupling.viscous_force[i];
    }
    baffle.solid.begin_acoustic_step();
    let sub_dt = baffle.sub_dt as f64;
    for k in 0..baffle.sub_steps {
        let start = step_offset + k as f64 * sub_dt;
        let mid = baffle.base_motion(start + 0.5 * sub_dt);
        let end = baffle.base_motion(start + sub_dt);
        baffle.solid.sub_step(baffle.sub_dt, body_acceleration, mid, end);
    }
    baffle.solid.end_acoustic_step(dt);
    let range = baffle.boundary_offset..baffle.boundary_offset + baffle.solid.len();
    boundary.vel[range.clone()].copy_from_slice(&baffle.solid.body.vel);
    let prescribed = &baffle.solid.reference.constrained;
    for ((acc, a), &fixed) in
        boundary.acc_ave[range].iter_mut().zip(&baffle.solid.body.acc_ave).zip(prescribed)
    {
        *acc = if fixed { *a } else { Vec2::ZERO };
    }
}
