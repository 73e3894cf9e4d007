//! Second half of the solid sub-step (docs/method.md §3.3): `r += ½dt_s v` (constrained particles:
//! the prescribed position at `t + dt_s`), the rate of the deformation gradient
//! `Ḟ_i = Σ_j (v_j - v_i) ⊗ g_ij` (the pair weights of `solid_reference`), and `F += ½dt_s Ḟ`;
//! integrated as `u` and `H = F - I` (see `SolidBody`).

use rayon::prelude::*;

use crate::math::Mat2;
use crate::solid::state::{BaseMotion, SolidBody, SolidReference};

/// `base_end`: the base at `t + dt_s` (only its displacement is used).
pub fn solid_second_half(
    dt: f32,
    base_end: BaseMotion,
    body: &mut SolidBody,
    reference: &SolidReference,
) {
    let vel = &body.vel;
    body.displacement
        .par_iter_mut()
        .zip(body.pos.par_iter_mut())
        .zip(body.displacement_gradient.par_iter_mut())
        .zip(body.deformation.par_iter_mut())
        .zip(body.deformation_rate.par_iter_mut())
        .enumerate()
        .with_min_len(256)
        .for_each(|(i, ((((u, pos), h), f), df))| {
            if reference.constrained[i] {
                *u = base_end.displacement;
            } else {
                *u += vel[i] * (0.5 * dt);
            }
            *pos = reference.pos0[i] + *u;
            let mut grad = Mat2::ZERO;
            let base = i * reference.neighbors.capacity;
            for (m, n) in reference.neighbors.of(i).iter().enumerate() {
                let j = n.j as usize;
                grad += (vel[j] - vel[i]).outer(reference.gradient0[base + m][0]);
            }
            *df = grad;
            *h += *df * (0.5 * dt);
            *f = Mat2::IDENTITY + *h;
        });
}
