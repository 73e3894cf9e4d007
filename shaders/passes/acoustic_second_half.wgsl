// Second half of the acoustic step (twin of src/sph/passes/acoustic_second_half.rs):
// r += ½dt v; the velocity-divergence part of Dρ, the Riemann dissipation force carried into the
// next first half, and ρ += ½dt Dρ. One entry point: the interaction reads only the neighbours'
// velocity and volume, which this pass does not change.

// Riemann dissipation D(u) = ρ0 c0 u min(3 max(u, 0)/c0, 1) (Pa).
fn dissipation_of(u: f32) -> f32 {
    return params.rho0 * params.c0 * u * min(3.0 * max(u, 0.0) / params.c0, 1.0);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn acoustic_second_half(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= params.n_fluid {
        return;
    }
    let t = particle_tank[i];
    let dt = params.acoustic_dt;
    let vi = vel[i];
    pos[i] += vi * (0.5 * dt);
    let xi = pos_frozen[i];
    let win = cell_window(xi);
    var divergence = 0.0;
    var f = vec2<f32>(0.0);
    for (var y = win.y0; y <= win.y1; y++) {
        let fluid_row = tanks[t].cell_offset + y * params.grid_nx;
        for (var j = cell_start[fluid_row + win.x0]; j < cell_start[fluid_row + win.x1 + 1u]; j++) {
            let d = xi - pos_frozen[j];
            let r2 = squared(d);
            if j != i && r2 < params.cutoff_sq {
                let n = make_pair(d, r2);
                let dw_vj = n.dw * volume[j];
                let u = dot(vi - vel[j], n.e);
                divergence += u * dw_vj;
                f += n.e * (dissipation_of(u) * dw_vj);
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
                    let dw_vk = n.dw * boundary_volume[k];
                    let dv = (vi - boundary_vel[k]) * 2.0;
                    let normal = boundary_normal[k];
                    divergence += dot(dv, n.e) * dw_vk;
                    f += normal * (dissipation_of(dot(dv, normal)) * dw_vk);
                }
            }
            let bc = tanks[t].cell_offset + c;
            for (var s = baffle_cell_start[bc]; s < baffle_cell_start[bc + 1u]; s++) {
                let k = baffle_sorted[s];
                let d = xi - baffle_wall_pos[k];
                let r2 = squared(d);
                if r2 < params.cutoff_sq {
                    let n = make_pair(d, r2);
                    let dw_vk = n.dw * params.baffle_volume;
                    let dv = (vi - baffle_vel[k]) * 2.0;
                    let normal = baffle_normal[k];
                    divergence += dot(dv, n.e) * dw_vk;
                    f += normal * (dissipation_of(dot(dv, normal)) * dw_vk);
                }
            }
        }
    }
    let rate = drho_dt[i] + divergence * rho[i];
    drho_dt[i] = rate;
    force[i] = f * volume[i];
    rho[i] += 0.5 * dt * rate;
}
