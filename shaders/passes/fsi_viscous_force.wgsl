// Viscous force of the fluid on the baffle, once per advection step (twin of
// src/sph/passes/fsi_viscous_force.rs):
// f_s = V_s Σ_f 2[e·B_f·e] μ 2(v_s - v_f)/(r + 0.01h) dW V_f, the exact opposite of the fluid's
// wall term in viscous_force. One thread per baffle particle of every tank; its fluid
// neighbours are those of its tank within 2h of the frozen positions, in cell order (the CPU's
// `fluid_neighbors` lists).

@compute @workgroup_size(WORKGROUP_SIZE)
fn fsi_viscous_force(@builtin(global_invocation_id) gid: vec3<u32>) {
    let b = gid.x;
    if b >= params.n_baffle * params.n_tanks {
        return;
    }
    let t = b / params.n_baffle;
    let xs = baffle_wall_pos[b];
    let vs = baffle_vel[b];
    let mu = params.mu;
    let eps = params.viscous_eps;
    let win = cell_window(xs);
    var sum = vec2<f32>(0.0);
    for (var y = win.y0; y <= win.y1; y++) {
        let fluid_row = tanks[t].cell_offset + y * params.grid_nx;
        for (var f = cell_start[fluid_row + win.x0]; f < cell_start[fluid_row + win.x1 + 1u]; f++) {
            let d = xs - pos_frozen[f];
            let r2 = squared(d);
            if r2 < params.cutoff_sq {
                let n = make_pair(d, r2);
                let bfe = dot(n.e, correction[f] * n.e);
                sum += (vs - vel[f]) * (2.0 * bfe * mu * 2.0 * n.dw * volume[f] / (n.r + eps));
            }
        }
    }
    baffle_viscous_force[b] = sum * params.baffle_volume;
}
