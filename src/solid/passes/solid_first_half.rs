//! First half of the solid sub-step (docs/method.md §3.3), after `solid_stress`: the elastic force
//! `f_i = Σ_j (V_i P_i g_ij - V_j P_j g_ji) + V_i Σ_j D_ij ∇W0_ij V_j`, the derivative of the
//! strain energy `-∂/∂r_i Σ_k V_k ψ(F_k)` for the pair weights `g` of `solid_reference` (with the
//! linear weights it is SPHinXsys's `V_i Σ_j (P_i B0_iᵀ + P_j B0_jᵀ) ∇W0_ij V_j`),
//! `∇W0_ij = dW0(r0_ij) e0_ij`, then
//! `v += (f + f_fluid)/m dt_s + a_body dt_s`, then the base: constrained particles get the
//! prescribed position and velocity of the middle of the sub-step.
//!
//! Artificial damping (as SPHinXsys' Kirchhoff-stress relaxation): a pairwise viscous stress
//! `D_ij = κ (W0_ij/W(0)) ½(F_i + F_j) (½ ρ_s c_s ė_ij h_s)` with the pair's normal strain rate
//! `ė_ij = (2/r0_ij)² (Δr·Δv)`, `Δr = r_i - r_j`, `Δv = v_i - v_j` and `κ = damping_factor`
//! (0.25). Particles moving apart (`ė > 0`) feel an extra tension that pulls them together, so
//! the term only removes relative normal motion, and the weight `W0_ij/W(0)` keeps it to the
//! nearest neighbours: it acts on particle-scale noise, not on the smooth bending mode. Measured
//! on the oscillating plate at H/dp = 10: it removes 0.8 % of the energy over 2.3 periods and
//! changes the period by less than 1e-5 (relative) against no damping.

use rayon::prelude::*;

use crate::math::Vec2;
use crate::solid::state::{BaseMotion, SolidBody, SolidParams, SolidReference, SolidScratch};

/// `body_acc`: acceleration of all free particles besides the forces (m/s²), the frame
/// acceleration `a_e` plus gravity. `base_mid`: the base at `t + ½dt_s`.
pub fn solid_first_half(
    params: &SolidParams,
    dt: f32,
    body_acc: Vec2,
    base_mid: BaseMotion,
    body: &mut SolidBody,
    reference: &SolidReference,
    scratch: &mut SolidScratch,
) {
    let rho_c_h = params.material.rho0 * params.sound_speed() * params.kernel.h;
    let damping = params.damping_factor / params.kernel.w0();
    scratch.force.resize(body.len(), Vec2::ZERO);
    let (pos, deformation, stress) = (&body.pos, &body.deformation, &scratch.stress_pk1);
    let vel_old = &body.vel;
    // The force reads every velocity, so it is computed apart from the velocity update.
    scratch.force.par_iter_mut().enumerate().with_min_len(256).for_each(|(i, force)| {
        let mut f = Vec2::ZERO;
        let base = i * reference.neighbors.capacity;
        let vol_i = reference.volume0[i];
        for (m, n) in reference.neighbors.of(i).iter().enumerate() {
            let j = n.j as usize;
            let [g_ij, g_ji] = reference.gradient0[base + m];
            let dr = pos[i] - pos[j];
            let dv = vel_old[i] - vel_old[j];
            let inv_r0 = 2.0 / n.r;
            let strain_rate = inv_r0 * inv_r0 * dr.dot(dv);
            let damping_stress = (deformation[i] + deformation[j])
                * (0.5 * damping * n.w * 0.5 * rho_c_h * strain_rate);
            let vol_j = reference.volume0[j];
            f += stress[i].mul_vec(g_ij) * vol_i - stress[j].mul_vec(g_ji) * vol_j
                + damping_stress.mul_vec(n.e) * (n.dw * vol_j * vol_i);
        }
        *force = f;
    });
    let force = &scratch.force;
    body.vel
        .par_iter_mut()
        .zip(body.pos.par_iter_mut().zip(body.displacement.par_iter_mut()))
        .enumerate()
        .with_min_len(256)
        .for_each(|(i, (vel, (pos, u)))| {
            if reference.constrained[i] {
                *vel = base_mid.velocity;
                *u = base_mid.displacement;
                *pos = reference.pos0[i] + *u;
            } else {
                let m = reference.mass[i];
                *vel += (force[i] + body.force_from_fluid[i]) * (dt / m) + body_acc * dt;
            }
        });
}
