// The solid sub-cycle of one acoustic step (twin of src/sph/passes/solid_sub_cycle.rs with the
// solid's passes of src/solid/passes/): the fluid force held fixed, the baffle advanced by
// params.solid_sub_steps sub-steps of dt_s (Σ dt_s = dt) with its base following the commanded
// motion (or, in the active-strain mode, its particles stretched by the step's active strain),
// then the velocity and acceleration averaged over the step handed to the fluid. One
// workgroup per tank, one thread per baffle particle, loops over the sub-steps with barriers
// between the phases.
//   solid_normal     once per advection step, first: n = R(F) n0, the positions the fluid
//                    sees this step, the acoustic clock reset
//   solid_sub_cycle  once per acoustic step, after fsi_pressure_force

// Threads of the sub-cycle's workgroup: the host rewrites this line for each batch (below).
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

// The tank's baffle in workgroup memory for the sub-cycle of one acoustic step, one thread per
// particle: what a particle reads of its neighbours (displacement u, velocity v, H = F - I and
// the stress P) is loaded once per acoustic step and stored back at its end; what
// only the particle itself reads (Ḟ, the displacement at the step's start, the fluid force,
// the elastic force) stays in its thread's registers. The host compiles the pass for each
// batch with SOLID_WORKGROUP_SIZE the baffle's particles per tank rounded up to a multiple of
// 32 (`gpu::shaders::solid_workgroup_size`, within the device's threads per workgroup and its
// workgroup memory at 48 bytes a particle) and refuses a larger baffle (`gpu::limits`).
var<workgroup> solid_u: array<vec2<f32>, SOLID_WORKGROUP_SIZE>;
var<workgroup> solid_v: array<vec2<f32>, SOLID_WORKGROUP_SIZE>;
var<workgroup> solid_h: array<mat2x2<f32>, SOLID_WORKGROUP_SIZE>;
var<workgroup> solid_stress: array<mat2x2<f32>, SOLID_WORKGROUP_SIZE>;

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
    // begin_acoustic_step: the state into workgroup memory and registers (thread s owns
    // particle s; threads past the baffle only meet the barriers).
    let s = lid;
    let i = first + s;
    let owner = s < n;
    var rate = mat2x2<f32>(0.0, 0.0, 0.0, 0.0);
    var step_start = vec2<f32>(0.0);
    var fluid = vec2<f32>(0.0);
    var elastic = vec2<f32>(0.0);
    if owner {
        solid_u[s] = baffle_displacement[i];
        solid_v[s] = baffle_vel[i];
        solid_h[s] = baffle_displacement_gradient[i];
        rate = baffle_deformation_rate[i];
        step_start = baffle_displacement[i];
        fluid = baffle_pressure_force[i] + baffle_dissipation_force[i]
            + baffle_viscous_force[i];
    }
    workgroupBarrier();
    let strains = active_table[tanks[t].step * params.n_tanks + t];
    for (var sub = 0u; sub < params.solid_sub_steps; sub++) {
        let base = base_table[table + sub];
        // solid_stress: r += ½dt_s v, F += ½dt_s Ḟ (as u and H), P = F S.
        if owner {
            solid_u[s] += solid_v[s] * half;
            let h = solid_h[s] + rate * half;
            solid_h[s] = h;
            let f = identity2() + h;
            let stretch = active_stretch(s, strains);
            solid_stress[s] = active_stress_pk1(f, stretch);
        }
        workgroupBarrier();
        // solid_first_half: the elastic and damping force from the old velocities ...
        if owner {
            let pi = baffle_pos0[s] + solid_u[s];
            let vi = solid_v[s];
            let fi = identity2() + solid_h[s];
            let si = solid_stress[s];
            var force = vec2<f32>(0.0);
            let count = baffle_neighbor_count[s];
            for (var m = 0u; m < count; m++) {
                let nb = baffle_neighbors[s * params.solid_capacity + m];
                let g = baffle_gradient0[s * params.solid_capacity + m];
                let j = nb.j;
                let dr = pi - (baffle_pos0[j] + solid_u[j]);
                let dv = vi - solid_v[j];
                let inv_r0 = 2.0 / nb.r;
                let strain_rate = inv_r0 * inv_r0 * dot(dr, dv);
                let damping_stress = (fi + (identity2() + solid_h[j]))
                    * (0.5 * params.solid_damping * nb.w * 0.5 * params.solid_rho_c_h * strain_rate);
                force += mat_vec(si, g.xy) - mat_vec(solid_stress[j], g.zw)
                    + mat_vec(damping_stress, nb.e) * (nb.dw * params.baffle_volume);
            }
            elastic = force * params.baffle_volume;
        }
        workgroupBarrier();
        // ... then v += (f + f_fluid)/m dt_s + a_body dt_s, the base at t + ½dt_s.
        if owner {
            if baffle_constrained[s] != 0u {
                solid_v[s] = vec2<f32>(u, 0.0);
                solid_u[s] = vec2<f32>(base.x, 0.0);
            } else {
                solid_v[s] += (elastic + fluid) * (dt_s / params.baffle_mass)
                    + body_acc * dt_s;
            }
        }
        workgroupBarrier();
        // solid_second_half: r += ½dt_s v (the base at t + dt_s), Ḟ, F += ½dt_s Ḟ (as u and H).
        if owner {
            if baffle_constrained[s] != 0u {
                solid_u[s] = vec2<f32>(base.y, 0.0);
            } else {
                solid_u[s] += solid_v[s] * half;
            }
            let vi = solid_v[s];
            var grad = mat2x2<f32>(0.0, 0.0, 0.0, 0.0);
            let count = baffle_neighbor_count[s];
            for (var m = 0u; m < count; m++) {
                let nb = baffle_neighbors[s * params.solid_capacity + m];
                let g = baffle_gradient0[s * params.solid_capacity + m].xy;
                let dv = solid_v[nb.j] - vi;
                // (v_j - v_i) ⊗ g_ij, columns (dv g.x, dv g.y).
                grad += mat2x2<f32>(dv.x * g.x, dv.y * g.x, dv.x * g.y, dv.y * g.y);
            }
            rate = grad;
            solid_h[s] += rate * half;
        }
        workgroupBarrier();
    }
    // end_acoustic_step: the state back to storage; v̄ = Δu/dt, ā = Δv̄/dt; the fluid sees ā
    // only where the motion is prescribed.
    let dt = params.acoustic_dt;
    if owner {
        baffle_displacement[i] = solid_u[s];
        baffle_vel[i] = solid_v[s];
        baffle_displacement_gradient[i] = solid_h[s];
        baffle_deformation_rate[i] = rate;
        let v = (solid_u[s] - step_start) / dt;
        let a = (v - baffle_vel_ave[i]) / dt;
        baffle_vel_ave[i] = v;
        baffle_wall_acc[i] = select(vec2<f32>(0.0), a, baffle_constrained[s] != 0u);
    }
    // Every thread has read the clock (before the first barrier).
    if lid == 0u {
        baffle_clock[t] = acoustic_step + 1u;
    }
}
