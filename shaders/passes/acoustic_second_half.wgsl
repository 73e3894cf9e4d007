// Second half of the acoustic step (twin of src/sph/passes/acoustic_second_half.rs):
// r += ½dt v; the velocity-divergence part of Dρ, the Riemann dissipation force carried into the
// next first half, and ρ += ½dt Dρ. One entry point: the interaction reads only the neighbours'
// velocity and volume, which this pass does not change.

// Fluid particle i of the batch.
fn acoustic_second_half_at(i: u32) {
    let dt = params.acoustic_dt;
    let vi = vel[i];
    pos[i] += vi * (0.5 * dt);
    let xi = pos_frozen[i];
    var divergence = 0.0;
    var f = vec2<f32>(0.0);
    for (var s = 0u; s < inner_count(i); s++) {
        let j = inner_at(i, s);
        let d = xi - pos_frozen[j];
        let n = make_pair(d, squared(d));
        let dw_vj = n.dw * volume[j];
        let u = dot(vi - vel[j], n.e);
        divergence += u * dw_vj;
        f += n.e * (riemann_dissipation(u) * dw_vj);
    }
    // Walls and the tank's baffle particles: the contact space.
    for (var s = 0u; s < contact_count(i); s++) {
        let k = contact_at(i, s);
        let d = xi - k.x;
        let n = make_pair(d, squared(d));
        let dw_vk = n.dw * k.volume;
        let dv = (vi - k.vel) * 2.0;
        divergence += dot(dv, n.e) * dw_vk;
        f += k.normal * (riemann_dissipation(dot(dv, k.normal)) * dw_vk);
    }
    let rate = drho_dt[i] + divergence * rho[i];
    drho_dt[i] = rate;
    force[i] = f * volume[i];
    rho[i] += 0.5 * dt * rate;
}

// Item i of a second-half dispatch: fluid particle i; with `baffle` (an advection step with a
// coupled baffle), items past the fluid are the batch's baffle particles, whose
// fsi_dissipation_force reads the fluid's velocity and volume, none of which this pass changes;
// with `guards` (the last second half of an advection step), each particle's guard once its
// state is written (the guards read nothing else, and nothing here changes the baffle's state).
fn second_half_item(i: u32, baffle: bool, guards: bool) {
    if i < params.n_fluid {
        acoustic_second_half_at(i);
        if guards {
            guard_fluid(i);
        }
    } else if baffle && i - params.n_fluid < params.n_baffle * params.n_tanks {
        let b = i - params.n_fluid;
        fsi_dissipation_force_on(b);
        if guards {
            guard_baffle(b);
        }
    }
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn acoustic_second_half(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    second_half_item(flat_index(gid, groups), false, false);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn acoustic_second_half_fsi(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    second_half_item(flat_index(gid, groups), true, false);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn acoustic_second_half_guards(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    second_half_item(flat_index(gid, groups), false, true);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn acoustic_second_half_fsi_guards(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    second_half_item(flat_index(gid, groups), true, true);
}
