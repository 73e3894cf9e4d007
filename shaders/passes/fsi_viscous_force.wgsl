// Viscous force of the fluid on the baffle, once per advection step (twin of
// src/sph/passes/fsi_viscous_force.rs):
// f_s = V_s Σ_f 2[e·B_f·e] μ 2(v_s - v_f)/(r + 0.01h) dW V_f, the exact opposite of the fluid's
// wall term in viscous_force. One thread per baffle particle of every tank; its fluid
// neighbours are those of its tank within 2h of the frozen positions, in cell order (the CPU's
// `fluid_neighbors` lists).

// Baffle particle b of the batch (also called from viscous_force_fsi).
fn fsi_viscous_force_on(b: u32) {
    let xs = baffle_wall_pos[b];
    let vs = baffle_vel[b];
    let mu = params.mu;
    let eps = params.viscous_eps;
    var sum = vec2<f32>(0.0);
    for (var s = 0u; s < fsi_pair_count(b); s++) {
        let f = fsi_at(b, s);
        let d = xs - pos_frozen[f];
        let n = make_pair(d, squared(d));
        let bfe = dot(n.e, correction[f] * n.e);
        sum += (vs - vel[f]) * (2.0 * bfe * mu * 2.0 * n.dw * volume[f] / (n.r + eps));
    }
    baffle_viscous_force[b] = sum * params.baffle_volume;
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn fsi_viscous_force(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let b = flat_index(gid, groups);
    if b < params.n_baffle * params.n_tanks {
        fsi_viscous_force_on(b);
    }
}
