//! Viscous force of the fluid on the baffle, once per advection step (docs/method.md §3.4):
//! `f_s = V_s Σ_f 2[e·B_f·e] μ 2(v_s - v_f)/(r + 0.01h) dW V_f`, the exact opposite of the
//! fluid's wall term in `viscous_force` (the reference scheme of docs/method.md §3.4 writes it
//! without the fluid's `B_f`; slosh keeps it so the exchange is equal and opposite).

use crate::sph::scheme::VISCOUS_REGULARISER;
use rayon::prelude::*;

use crate::math::Vec2;
use crate::sph::baffle::TankBaffle;
use crate::sph::params::SimParams;
use crate::sph::state::{BoundaryParticles, FluidParticles};

pub fn fsi_viscous_force(
    params: &SimParams,
    fluid: &FluidParticles,
    boundary: &BoundaryParticles,
    baffle: &mut TankBaffle,
) {
    let (mu, eps) = (params.mu, VISCOUS_REGULARISER * params.h);
    let offset = baffle.boundary_offset;
    let lists = &baffle.coupling.fluid_neighbors;
    baffle.coupling.viscous_force.par_iter_mut().enumerate().for_each(|(s, force)| {
        let k = offset + s;
        let vs = boundary.vel[k];
        let mut sum = Vec2::ZERO;
        for n in lists.of(s) {
            let f = n.j as usize;
            let bfe = n.e.dot(fluid.correction[f].mul_vec(n.e));
            sum +=
                (vs - fluid.vel[f]) * (2.0 * bfe * mu * 2.0 * n.dw * fluid.volume[f] / (n.r + eps));
        }
        *force = sum * boundary.volume[k];
    });
}
