// First half of the acoustic step (twin of src/sph/passes/acoustic_first_half.rs), two entry
// points because the interaction reads the neighbours' new pressure:
//   acoustic_first_half_initialization  ρ += ½dt Dρ, p = EOS(ρ), V = m/ρ, r += ½dt v
//   acoustic_first_half                 corrected pressure force with the extrapolated wall
//                                       pressure, the pressure part of Dρ, v += (F_prior + F)/m dt

@compute @workgroup_size(WORKGROUP_SIZE)
fn acoustic_first_half_initialization(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = flat_index(gid, groups);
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

// Fluid particle i of the batch.
fn acoustic_first_half_at(i: u32) {
    let xi = pos_frozen[i];
    let pi = p[i];
    let bi = correction[i];
    let rhoi = rho[i];
    var f = vec2<f32>(0.0);
    var dissipation = 0.0;
    for (var s = 0u; s < inner_count(i); s++) {
        let j = inner_at(i, s);
        let d = xi - pos_frozen[j];
        let n = make_pair(d, squared(d));
        let dw_vj = n.dw * volume[j];
        let pb = (correction[j] * pi + bi * p[j]) * n.e;
        f -= pb * dw_vj;
        dissipation += (pi - p[j]) * params.inv_rho0_c0 * dw_vj;
    }
    let acc_prior = force_prior[i] / params.mass;
    // Walls and the tank's baffle particles: the contact space, with the extrapolated wall
    // pressure.
    for (var s = 0u; s < contact_count(i); s++) {
        let k = contact_at(i, s);
        let d = xi - k.x;
        let n = make_pair(d, squared(d));
        let dw_vk = n.dw * k.volume;
        var face_acc = dot(acc_prior - k.acc, -n.e);
        if params.clip_wall_pressure != 0u {
            face_acc = max(face_acc, 0.0);
        }
        let p_wall = pi + rhoi * n.r * face_acc;
        f -= (bi * n.e) * ((pi + p_wall) * dw_vk);
        dissipation += (pi - p_wall) * params.inv_rho0_c0 * dw_vk;
    }
    let total = force[i] + f * volume[i];
    force[i] = total;
    drho_dt[i] = dissipation * rhoi;
    vel[i] += (force_prior[i] + total) * (params.acoustic_dt / params.mass);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn acoustic_first_half(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = flat_index(gid, groups);
    if i < params.n_fluid {
        acoustic_first_half_at(i);
    }
}

// With a coupled baffle, the advection step runs fsi_pressure_force in the same dispatch: items
// past the fluid are the batch's baffle particles, whose pressure force reads only what the
// initialization wrote (p, ρ, V) and the step's frozen state, none of which this pass changes.
@compute @workgroup_size(WORKGROUP_SIZE)
fn acoustic_first_half_fsi(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = flat_index(gid, groups);
    if i < params.n_fluid {
        acoustic_first_half_at(i);
    } else if i - params.n_fluid < params.n_baffle * params.n_tanks {
        fsi_pressure_force_on(i - params.n_fluid);
    }
}
