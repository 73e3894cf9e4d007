//! Solid stress (initialization of the first half, docs/method.md §3.3): `r += ½dt_s v`,
//! `F += ½dt_s Ḟ` (integrated as `u += ½dt_s v`, `H += ½dt_s Ḟ`, see `SolidBody`), and the
//! first Piola–Kirchhoff stress `P = F S`, `S = λ tr(E) I + 2G E`, `E
//! = ½(FᵀF - I)`; with an active strain (docs/method.md §3.5) `P = F_e S(E_e) det(F_a) F_a⁻ᵀ`, `F_e
//! = F F_a⁻¹`.

use rayon::prelude::*;

use crate::math::Mat2;
use crate::solid::material::active_stress_pk1;
use crate::solid::state::{SolidBody, SolidParams, SolidReference, SolidScratch};

pub fn solid_stress(
    params: &SolidParams,
    dt: f32,
    body: &mut SolidBody,
    reference: &SolidReference,
    scratch: &mut SolidScratch,
) {
    let material = params.material;
    scratch.stress_pk1.resize(body.len(), Default::default());
    body.displacement
        .par_iter_mut()
        .zip(body.pos.par_iter_mut())
        .zip(body.vel.par_iter())
        .zip(body.displacement_gradient.par_iter_mut())
        .zip(body.deformation.par_iter_mut())
        .zip(body.deformation_rate.par_iter())
        .zip(scratch.stress_pk1.par_iter_mut())
        .zip(reference.pos0.par_iter())
        .zip(body.active_stretch.par_iter())
        .with_min_len(256)
        .for_each(|((((((((u, pos), vel), h), f), df), stress), pos0), stretch)| {
            *u += *vel * (0.5 * dt);
            *pos = *pos0 + *u;
            *h += *df * (0.5 * dt);
            *f = Mat2::IDENTITY + *h;
            *stress = active_stress_pk1(&material, *f, *stretch);
        });
}
