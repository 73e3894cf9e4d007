// Riemann dissipation force of the fluid on the baffle, once per acoustic step right after the
// fluid's second half (twin of src/sph/passes/fsi_dissipation_force.rs):
// f_d,s = -V_s Σ_f D(u) n_s dW V_f, u = 2(v_f - v_s)·n_s, pair for pair the opposite of the
// fluid's wall dissipation in acoustic_second_half; the baffle carries it into the next solid
// sub-cycle.

// Baffle particle b of the batch (also called from acoustic_second_half_fsi).
fn fsi_dissipation_force_on(b: u32) {
    let xs = baffle_wall_pos[b];
    let vs = baffle_vel[b];
    let normal = baffle_normal[b];
    var sum = vec2<f32>(0.0);
    for (var s = 0u; s < fsi_pair_count(b); s++) {
        let f = fsi_at(b, s);
        let d = xs - pos_frozen[f];
        let n = make_pair(d, squared(d));
        let u = dot(vel[f] - vs, normal) * 2.0;
        sum -= normal * (riemann_dissipation(u) * n.dw * volume[f]);
    }
    baffle_dissipation_force[b] = sum * params.baffle_volume;
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn fsi_dissipation_force(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let b = flat_index(gid, groups);
    if b < params.n_baffle * params.n_tanks {
        fsi_dissipation_force_on(b);
    }
}
