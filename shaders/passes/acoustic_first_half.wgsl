// First half of the acoustic step (twin of src/sph/passes/acoustic_first_half.rs), two entry
// points because the interaction reads the neighbours' new pressure:
//   acoustic_first_half_initialization  ρ += ½dt Dρ, p = EOS(ρ), V = m/ρ, r += ½dt v
//   acoustic_first_half                 corrected pressure force with the extrapolated wall
//                                       pressure, the pressure part of Dρ, v += (F_prior + F)/m dt

fn pressure_of(density: f32) -> f32 {
    return params.rho0 * params.c0 * params.c0 * (density / params.rho0 - 1.0);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn acoustic_first_half_initialization(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= params.n_fluid {
        return;
    }
    let dt = params.acoustic_dt;
    let r = rho[i] + 0.5 * dt * drho_dt[i];
    rho[i] = r;
    p[i] = pressure_of(r);
    volume[i] = params.mass / r;
    pos[i] += vel[i] * (0.5 * dt);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn acoustic_first_half(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= params.n_fluid {
        return;
    }
    let t = particle_tank[i];
    let xi = pos_frozen[i];
    let pi = p[i];
    let bi = correction[i];
    let rhoi = rho[i];
    let win = cell_window(xi);
    var f = vec2<f32>(0.0);
    var dissipation = 0.0;
    for (var y = win.y0; y <= win.y1; y++) {
        let fluid_row = tanks[t].cell_offset + y * params.grid_nx;
        for (var j = cell_start[fluid_row + win.x0]; j < cell_start[fluid_row + win.x1 + 1u]; j++) {
            let d = xi - pos_frozen[j];
            let r2 = squared(d);
            if j != i && r2 < params.cutoff_sq {
                let n = make_pair(d, r2);
                let dw_vj = n.dw * volume[j];
                let pb = (correction[j] * pi + bi * p[j]) * n.e;
                f -= pb * dw_vj;
                dissipation += (pi - p[j]) * params.inv_rho0_c0 * dw_vj;
            }
        }
    }
    let acc_prior = force_prior[i] / params.mass;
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
                    var face_acc = dot(acc_prior - boundary_acc_ave[k], -n.e);
                    if params.clip_wall_pressure != 0u {
                        face_acc = max(face_acc, 0.0);
                    }
                    let p_wall = pi + rhoi * n.r * face_acc;
                    f -= (bi * n.e) * ((pi + p_wall) * dw_vk);
                    dissipation += (pi - p_wall) * params.inv_rho0_c0 * dw_vk;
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
                    var face_acc = dot(acc_prior - baffle_wall_acc[k], -n.e);
                    if params.clip_wall_pressure != 0u {
                        face_acc = max(face_acc, 0.0);
                    }
                    let p_wall = pi + rhoi * n.r * face_acc;
                    f -= (bi * n.e) * ((pi + p_wall) * dw_vk);
                    dissipation += (pi - p_wall) * params.inv_rho0_c0 * dw_vk;
                }
            }
        }
    }
    let total = force[i] + f * volume[i];
    force[i] = total;
    drho_dt[i] = dissipation * rhoi;
    vel[i] += (force_prior[i] + total) * (params.acoustic_dt / params.mass);
}
