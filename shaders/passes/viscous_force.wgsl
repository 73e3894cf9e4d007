// Viscous force with the kernel correction, plus the body forces, as the prior force of the
// advection step (twin of src/sph/passes/viscous_force.rs):
// f_i = V_i Σ_j [e·(B_i+B_j)·e] μ (v_i - v_j)/(r_ij + 0.01h) dW_ij V_j
//     + V_i Σ_w 2[e·B_i·e] μ 2(v_i - v_w)/(r + 0.01h) dW V_w, then f_prior = f + m (g + a_e).

@compute @workgroup_size(WORKGROUP_SIZE)
fn viscous_force(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= params.n_fluid {
        return;
    }
    let t = particle_tank[i];
    let xi = pos_frozen[i];
    let vi = vel[i];
    let bi = correction[i];
    let mu = params.mu;
    let eps = params.viscous_eps;
    let win = cell_window(xi);
    var sum = vec2<f32>(0.0);
    for (var y = win.y0; y <= win.y1; y++) {
        let fluid_row = tanks[t].cell_offset + y * params.grid_nx;
        for (var j = cell_start[fluid_row + win.x0]; j < cell_start[fluid_row + win.x1 + 1u]; j++) {
            let d = xi - pos_frozen[j];
            let r2 = squared(d);
            if j != i && r2 < params.cutoff_sq {
                let n = make_pair(d, r2);
                let bij = dot(n.e, (bi + correction[j]) * n.e);
                sum += (vi - vel[j]) * (bij * mu * n.dw * volume[j] / (n.r + eps));
            }
        }
    }
    // Walls, then the tank's own baffle particles (the same terms with the baffle's volume,
    // velocity, acceleration and normal), cell by cell: the order of the CPU's boundary list.
    for (var y = win.y0; y <= win.y1; y++) {
        let row = y * params.grid_nx;
        for (var x = win.x0; x <= win.x1; x++) {
            let c = row + x;
            for (var s = boundary_cell_start[c]; s < boundary_cell_start[c + 1u]; s++) {
                let k = boundary_sorted[s];
                let d = xi - boundary_pos[k];
                let r2 = squared(d);
                if r2 < params.cutoff_sq {
                    let n = make_pair(d, r2);
                    let bie = dot(n.e, bi * n.e);
                    let dv = (vi - boundary_vel[k]) * 2.0;
                    sum += dv * (2.0 * bie * mu * n.dw * boundary_volume[k] / (n.r + eps));
                }
            }
            let bc = tanks[t].cell_offset + c;
            for (var s = baffle_cell_start[bc]; s < baffle_cell_start[bc + 1u]; s++) {
                let k = baffle_sorted[s];
                let d = xi - baffle_wall_pos[k];
                let r2 = squared(d);
                if r2 < params.cutoff_sq {
                    let n = make_pair(d, r2);
                    let bie = dot(n.e, bi * n.e);
                    let dv = (vi - baffle_vel[k]) * 2.0;
                    sum += dv * (2.0 * bie * mu * n.dw * params.baffle_volume / (n.r + eps));
                }
            }
        }
    }
    force_prior[i] = sum * volume[i] + tanks[t].body_acceleration * params.mass;
}
