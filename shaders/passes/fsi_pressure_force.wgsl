// Pressure force of the fluid on the baffle, once per acoustic step right after the fluid's
// first half (twin of src/sph/passes/fsi_pressure_force.rs):
// f_p,s = -V_s Σ_f (p_f + p*) B_f e_sf dW V_f, p* = p_f + ρ_f r (f_prior,f/m_f - ā_s)·e_sf
// (clipped at zero where the case asks), pair for pair the opposite of the fluid's wall
// pressure term in acoustic_first_half.

// Baffle particle b of the batch (also called from acoustic_first_half_fsi).
fn fsi_pressure_force_on(b: u32) {
    let xs = baffle_wall_pos[b];
    let acc_s = baffle_wall_acc[b];
    var sum = vec2<f32>(0.0);
    for (var s = 0u; s < fsi_pair_count(b); s++) {
        let f = fsi_at(b, s);
        let d = xs - pos_frozen[f];
        let n = make_pair(d, squared(d));
        // n.e = e_sf; the fluid's pair direction is e_fs = -e_sf.
        var face_acc = dot(force_prior[f] / params.mass - acc_s, n.e);
        if params.clip_wall_pressure != 0u {
            face_acc = max(face_acc, 0.0);
        }
        let p_wall = p[f] + rho[f] * n.r * face_acc;
        let pressure = (correction[f] * n.e) * (p[f] + p_wall);
        sum -= pressure * (n.dw * volume[f]);
    }
    baffle_pressure_force[b] = sum * params.baffle_volume;
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn fsi_pressure_force(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let b = flat_index(gid, groups);
    if b < params.n_baffle * params.n_tanks {
        fsi_pressure_force_on(b);
    }
}
