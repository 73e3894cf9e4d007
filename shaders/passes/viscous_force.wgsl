// Viscous force with the kernel correction, plus the body forces, as the prior force of the
// advection step (twin of src/sph/passes/viscous_force.rs):
// f_i = V_i Σ_j [e·(B_i+B_j)·e] μ (v_i - v_j)/(r_ij + 0.01h) dW_ij V_j
//     + V_i Σ_w 2[e·B_i·e] μ 2(v_i - v_w)/(r + 0.01h) dW V_w, then f_prior = f + m (g + a_e).

// Fluid particle i of the batch.
fn viscous_force_at(i: u32) {
    let t = particle_tank[i];
    let xi = pos_frozen[i];
    let vi = vel[i];
    let bi = correction[i];
    let mu = params.mu;
    let eps = params.viscous_eps;
    var sum = vec2<f32>(0.0);
    for (var s = 0u; s < inner_count(i); s++) {
        let j = inner_at(i, s);
        let d = xi - pos_frozen[j];
        let n = make_pair(d, squared(d));
        let bij = dot(n.e, (bi + correction[j]) * n.e);
        sum += (vi - vel[j]) * (bij * mu * n.dw * volume[j] / (n.r + eps));
    }
    // Walls and the tank's baffle particles: the contact space.
    for (var s = 0u; s < contact_count(i); s++) {
        let k = contact_at(i, s);
        let d = xi - k.x;
        let n = make_pair(d, squared(d));
        let bie = dot(n.e, bi * n.e);
        let dv = (vi - k.vel) * 2.0;
        sum += dv * (2.0 * bie * mu * n.dw * k.volume / (n.r + eps));
    }
    force_prior[i] = sum * volume[i] + tanks[t].body_acceleration * params.mass;
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn viscous_force(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = flat_index(gid, groups);
    if i < params.n_fluid {
        viscous_force_at(i);
    }
}

// With a coupled baffle, the advection step runs fsi_viscous_force in the same dispatch: items
// past the fluid are the batch's baffle particles, which read the fluid's velocity, B and V,
// none of which this pass changes.
@compute @workgroup_size(WORKGROUP_SIZE)
fn viscous_force_fsi(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = flat_index(gid, groups);
    if i < params.n_fluid {
        viscous_force_at(i);
    } else if i - params.n_fluid < params.n_baffle * params.n_tanks {
        fsi_viscous_force_on(i - params.n_fluid);
    }
}
