//! Riemann dissipation force of the fluid on the baffle (docs/method.md §3.4), once per acoustic
//! step right after the fluid's second half, from the same state: `f_d,s = -V_s Σ_f D(u) n_s dW
//! V_f`, `u = 2(v_f - v_s)·n_s`, `v_s` the baffle's velocity at the end of the acoustic step. Pair
//! for pair it is the exact opposite of the wall dissipation the fluid feels in
//! `acoustic_second_half`; the fluid carries its part into the next step's first half and the
//! baffle into the next solid sub-cycle, so the exchange balances step by step.

use rayon::prelude::*;

use crate::math::Vec2;
use crate::sph::baffle::TankBaffle;
use crate::sph::params::SimParams;
use crate::sph::state::{BoundaryParticles, FluidParticles};

pub fn fsi_dissipation_force(
    params: &SimParams,
    fluid: &FluidParticles,
    boundary: &BoundaryParticles,
    baffle: &mut TankBaffle,
) {
    let offset = baffle.boundary_offset;
    let lists = &baffle.coupling.fluid_neighbors;
    baffle.coupling.dissipation_force.par_iter_mut().enumerate().for_each(|(s, force)| {
        let k = offset + s;
        let (vs, normal) = (boundary.vel[k], boundary.normal[k]);
        let mut sum = Vec2::ZERO;
        for n in lists.of(s) {
            let f = n.j as usize;
            let u = (fluid.vel[f] - vs).dot(normal) * 2.0;
            sum -= normal * (params.dissipation(u) * n.dw * fluid.volume[f]);
        }
        *force = sum * boundary.volume[k];
    });
}
