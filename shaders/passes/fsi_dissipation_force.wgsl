// Riemann dissipation force of the fluid on the baffle, once per acoustic step right after the
// fluid's second half (twin of src/sph/passes/fsi_dissipation_force.rs):
// f_d,s = -V_s Σ_f D(u) n_s dW V_f, u = 2(v_f - v_s)·n_s, pair for pair the opposite of the
// fluid's wall dissipation in acoustic_second_half; the baffle carries it into the next solid
// sub-cycle.

// Riemann dissipation D(u) = ρ0 c0 u min(3 max(u, 0)/c0, 1) (Pa), as acoustic_second_half.
fn riemann_dissipation(u: f32) -> f32 {
    return params.rho0 * params.c0 * u * min(3.0 * max(u, 0.0) / params.c0, 1.0);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn fsi_dissipation_force(@builtin(global_invocation_id) gid: vec3<u32>) {
    let b = gid.x;
    if b >= params.n_baffle * params.n_tanks {
        return;
    }
    let t = b / params.n_baffle;
    let xs = baffle_wall_pos[b];
    let vs = baffle_vel[b];
    let normal = baffle_normal[b];
    let win = cell_window(xs);
    var sum = vec2<f32>(0.0);
    for (var y = win.y0; y <= win.y1; y++) {
        let fluid_row = tanks[t].cell_offset + y * params.grid_nx;
        for (var f = cell_start[fluid_row + win.x0]; f < cell_start[fluid_row + win.x1 + 1u]; f++) {
            let d = xs - pos_frozen[f];
            let r2 = squared(d);
            if r2 < params.cutoff_sq {
                let n = make_pair(d, r2);
                let u = dot(vel[f] - vs, normal) * 2.0;
                sum -= normal * (riemann_dissipation(u) * n.dw * volume[f]);
            }
        }
    }
    baffle_dissipation_force[b] = sum * params.baffle_volume;
}
