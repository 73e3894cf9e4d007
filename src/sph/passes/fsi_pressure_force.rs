//! Pressure force of the fluid on the baffle (docs/method.md §3.4), once per acoustic step right
//! after the fluid's first half, from the same state:
//! `f_p,s = -V_s Σ_f (p_f + p*) B_f e_sf dW V_f`, `p* = p_f + ρ_f r (f_prior,f/m_f - ā_s)·e_sf`
//! (clipped at zero where the case asks). Pair for pair it is the exact opposite of the wall
//! pressure term the fluid feels from the baffle in `acoustic_first_half`, and both sides apply
//! it in the same step. The reference scheme (docs/method.md §3.4) writes it without the fluid's
//! correction `B_f`, which slosh keeps for that reason. The dissipation part is
//! `fsi_dissipation_force`.
//!
//! `ā_s` is the baffle's acceleration only where its motion is prescribed (the base, a rigid
//! baffle); free elastic particles report zero (see `solid_sub_cycle`).

use rayon::prelude::*;

use crate::math::Vec2;
use crate::sph::baffle::TankBaffle;
use crate::sph::params::SimParams;
use crate::sph::state::{BoundaryParticles, FluidParticles};

pub fn fsi_pressure_force(
    params: &SimParams,
    fluid: &FluidParticles,
    boundary: &BoundaryParticles,
    baffle: &mut TankBaffle,
) {
    let offset = baffle.boundary_offset;
    let lists = &baffle.coupling.fluid_neighbors;
    let mass = params.mass;
    baffle.coupling.pressure_force.par_iter_mut().enumerate().for_each(|(s, force)| {
        let acc_s = boundary.acc_ave[offset + s];
        let mut sum = Vec2::ZERO;
        for n in lists.of(s) {
            let f = n.j as usize;
            // n.e = e_sf; the fluid's pair direction is e_fs = -e_sf.
            let face_acc = (fluid.force_prior[f] / mass - acc_s).dot(n.e);
            let face_acc = if params.clip_wall_pressure { face_acc.max(0.0) } else { face_acc };
            let p_wall = fluid.p[f] + fluid.rho[f] * n.r * face_acc;
            let pressure = fluid.correction[f].mul_vec(n.e) * (fluid.p[f] + p_wall);
            sum -= pressure * (n.dw * fluid.volume[f]);
        }
        *force = sum * boundary.volume[offset + s];
    });
}
