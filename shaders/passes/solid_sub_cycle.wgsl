// The solid sub-cycle of one acoustic step (twin of src/sph/passes/solid_sub_cycle.rs with the
// solid's passes of src/solid/passes/): the fluid force held fixed, the baffle advanced by
// params.solid_sub_steps sub-steps of dt_s (Σ dt_s = dt) with its base following the commanded
// motion (or, in the active-strain mode, its particles stretched by the step's active strain),
// then the velocity and acceleration averaged over the step handed to the fluid. One
// workgroup per tank loops over the sub-steps with barriers between the phases; its threads own
// the tank's particles s = lid, lid + SOLID_WORKGROUP_SIZE, ...
//   solid_normal     once per advection step, first: n = R(F) n0, the positions the fluid
//                    sees this step, the acoustic clock reset
//   solid_sub_cycle  once per acoustic step, after fsi_pressure_force

const SOLID_WORKGROUP_SIZE: u32 = 256u;

// Rotation of the polar decomposition F = R U, as `material::polar_rotation`:
// R = [[c, -s], [s, c]], (c, s) = (F_xx + F_yy, F_yx - F_xy)/|·| (identity where both vanish).
fn polar_rotation(f: mat2x2<f32>) -> mat2x2<f32> {
    // f[column][row]: xx = f[0].x, yx = f[0].y, xy = f[1].x, yy = f[1].y.
    let a = f[0].x + f[1].y;
    let b = f[0].y - f[1].x;
    let norm = sqrt(a * a + b * b);
    if norm == 0.0 {
        return mat2x2<f32>(1.0, 0.0, 0.0, 1.0);
    }
    let c = a / norm;
    let s = b / norm;
    return mat2x2<f32>(c, s, -s, c);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn solid_normal(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let b = flat_index(gid, groups);
    if b >= params.n_baffle * params.n_tanks {
        return;
    }
    let s = b % params.n_baffle;
    baffle_normal[b] = mat_vec(polar_rotation(baffle_deformation(b)), baffle_normal0[s]);
    baffle_wall_pos[b] = baffle_position(b, s);
    if s == 0u {
        baffle_clock[b / params.n_baffle] = 0u;
    }
}

// First Piola–Kirchhoff stress with an active stretch (`material::active_stress_pk1`):
// P = F_e S(E_e) det(F_a) F_a⁻ᵀ, F_e = F F_a⁻¹, F_a = diag(1, stretch), S = λ tr(E) I + 2G E.
fn active_stress_pk1(f: mat2x2<f32>, stretch: f32) -> mat2x2<f32> {
    let inv = mat2x2<f32>(1.0, 0.0, 0.0, 1.0 / stretch);
    let fe = mat_mul(f, inv);
    let green = green_strain(fe);
    let s = identity2() * (params.solid_lambda * (green[0].x + green[1].y))
        + green * params.solid_two_shear;
    return mat_mul(mat_mul(fe, s), inv) * stretch;
}

fn solid_barrier() {
    storageBarrier();
    workgroupBarrier();
}

@compute @workgroup_size(SOLID_WORKGROUP_SIZE)
fn solid_sub_cycle(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let t = wid.x;
    let n = params.n_baffle;
    let first = t * n;
    let dt_s = params.solid_dt;
    let half = 0.5 * dt_s;
    let u = tanks[t].base_velocity;
    let body_acc = tanks[t].body_acceleration;
    let acoustic_step = baffle_clock[t];
    let table = ((tanks[t].step * params.n_tanks + t) * params.acoustic_steps + acoustic_step)
        * params.solid_sub_steps;
    // begin_acoustic_step.
    for (var s = lid; s < n; s += SOLID_WORKGROUP_SIZE) {
        baffle_displacement_step_start[first + s] = baffle_displacement[first + s];
    }
    let strains = active_table[tanks[t].step * params.n_tanks + t];
    for (var k = 0u; k < params.solid_sub_steps; k++) {
        let base = base_table[table + k];
        // solid_stress: r += ½dt_s v, F += ½dt_s Ḟ (as u and H), P̃ = P B0ᵀ.
        for (var s = lid; s < n; s += SOLID_WORKGROUP_SIZE) {
            let i = first + s;
            baffle_displacement[i] += baffle_vel[i] * half;
            let h = baffle_displacement_gradient[i] + baffle_deformation_rate[i] * half;
            baffle_displacement_gradient[i] = h;
            let f = identity2() + h;
            let stretch = active_stretch(s, strains);
            baffle_stress[i] = mat_mul(active_stress_pk1(f, stretch), transpose(baffle_correction0[s]));
        }
        solid_barrier();
        // solid_first_half: the elastic and damping force from the old velocities ...
        for (var s = lid; s < n; s += SOLID_WORKGROUP_SIZE) {
            let i = first + s;
            let pi = baffle_position(i, s);
            let vi = baffle_vel[i];
            let fi = baffle_deformation(i);
            let si = baffle_stress[i];
            var force = vec2<f32>(0.0);
            let count = baffle_neighbor_count[s];
            for (var m = 0u; m < count; m++) {
                let nb = baffle_neighbors[s * params.solid_capacity + m];
                let j = first + nb.j;
                let dr = pi - baffle_position(j, nb.j);
                let dv = vi - baffle_vel[j];
                let inv_r0 = 2.0 / nb.r;
                let strain_rate = inv_r0 * inv_r0 * dot(dr, dv);
                let damping_stress = (fi + baffle_deformation(j))
                    * (0.5 * params.solid_damping * nb.w * 0.5 * params.solid_rho_c_h * strain_rate);
                let pair = si + baffle_stress[j] + damping_stress;
                force += mat_vec(pair, nb.e) * (nb.dw * params.baffle_volume);
            }
            baffle_elastic_force[i] = force * params.baffle_volume;
        }
        solid_barrier();
        // ... then v += (f + f_fluid)/m dt_s + a_body dt_s, the base at t + ½dt_s.
        for (var s = lid; s < n; s += SOLID_WORKGROUP_SIZE) {
            let i = first + s;
            if baffle_constrained[s] != 0u {
                baffle_vel[i] = vec2<f32>(u, 0.0);
                baffle_displacement[i] = vec2<f32>(base.x, 0.0);
            } else {
                let fluid = baffle_pressure_force[i] + baffle_dissipation_force[i]
                    + baffle_viscous_force[i];
                baffle_vel[i] += (baffle_elastic_force[i] + fluid) * (dt_s / params.baffle_mass)
                    + body_acc * dt_s;
            }
        }
        solid_barrier();
        // solid_second_half: r += ½dt_s v (the base at t + dt_s), Ḟ, F += ½dt_s Ḟ (as u and H).
        for (var s = lid; s < n; s += SOLID_WORKGROUP_SIZE) {
            let i = first + s;
            if baffle_constrained[s] != 0u {
                baffle_displacement[i] = vec2<f32>(base.y, 0.0);
            } else {
                baffle_displacement[i] += baffle_vel[i] * half;
            }
            let vi = baffle_vel[i];
            var grad = mat2x2<f32>(0.0, 0.0, 0.0, 0.0);
            let count = baffle_neighbor_count[s];
            for (var m = 0u; m < count; m++) {
                let nb = baffle_neighbors[s * params.solid_capacity + m];
                let g = nb.e * (nb.dw * params.baffle_volume);
                let dv = vi - baffle_vel[first + nb.j];
                // (v_i - v_j) ⊗ g, columns (dv g.x, dv g.y).
                grad += mat2x2<f32>(dv.x * g.x, dv.y * g.x, dv.x * g.y, dv.y * g.y);
            }
            let rate = mat_mul(grad, baffle_correction0[s]) * -1.0;
            baffle_deformation_rate[i] = rate;
            baffle_displacement_gradient[i] += rate * half;
        }
        solid_barrier();
    }
    // end_acoustic_step: v̄ = Δu/dt, ā = Δv̄/dt; the fluid sees ā only where the motion is
    // prescribed.
    let dt = params.acoustic_dt;
    for (var s = lid; s < n; s += SOLID_WORKGROUP_SIZE) {
        let i = first + s;
        let v = (baffle_displacement[i] - baffle_displacement_step_start[i]) / dt;
        let a = (v - baffle_vel_ave[i]) / dt;
        baffle_vel_ave[i] = v;
        baffle_wall_acc[i] = select(vec2<f32>(0.0), a, baffle_constrained[s] != 0u);
    }
    solid_barrier();
    if lid == 0u {
        baffle_clock[t] = acoustic_step + 1u;
    }
}
