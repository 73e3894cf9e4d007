// Density re-initialisation for a free surface (twin of src/sph/passes/density_summation.rs):
// ρ_sum,i = ρ0/σ0 · [W(0) + Σ_j W_ij + Σ_k W_ik V_k/V0]
// over fluid, walls and the tank's baffle particles, ρ_i = max(ρ_sum,i, ρ0), V_i = m/ρ_i.

@compute @workgroup_size(WORKGROUP_SIZE)
fn density_summation(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= params.n_fluid {
        return;
    }
    let t = particle_tank[i];
    let xi = pos_frozen[i];
    let win = cell_window(xi);
    var sigma_inner = 0.0;
    var sigma_contact = 0.0;
    for (var y = win.y0; y <= win.y1; y++) {
        let row = y * params.grid_nx;
        let fluid_row = tanks[t].cell_offset + row;
        for (var j = cell_start[fluid_row + win.x0]; j < cell_start[fluid_row + win.x1 + 1u]; j++) {
            let d = xi - pos_frozen[j];
            let r2 = squared(d);
            if j != i && r2 < params.cutoff_sq {
                sigma_inner += make_pair(d, r2).w;
            }
        }
        // Walls, then the tank's own baffle particles, cell by cell: the CPU's boundary order.
        for (var x = win.x0; x <= win.x1; x++) {
            let c = row + x;
            for (var s = boundary_cell_start[c]; s < boundary_cell_start[c + 1u]; s++) {
                let k = boundary_sorted[s];
                let d = xi - boundary_pos[k];
                let r2 = squared(d);
                if r2 < params.cutoff_sq {
                    sigma_contact += make_pair(d, r2).w * boundary_volume[k];
                }
            }
            let bc = tanks[t].cell_offset + c;
            for (var s = baffle_cell_start[bc]; s < baffle_cell_start[bc + 1u]; s++) {
                let d = xi - baffle_wall_pos[baffle_sorted[s]];
                let r2 = squared(d);
                if r2 < params.cutoff_sq {
                    sigma_contact += make_pair(d, r2).w * params.baffle_volume;
                }
            }
        }
    }
    let rho_sum =
        params.density_scale * (params.kernel_factor + sigma_inner + sigma_contact * params.inv_volume0);
    let r = max(rho_sum, params.rho0);
    rho[i] = r;
    volume[i] = params.mass / r;
}
