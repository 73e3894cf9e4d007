// Weighted kernel-gradient correction (twin of src/sph/passes/kernel_correction.rs, α = 0.5):
// Â_i = -Σ_j r_ij ⊗ ∇_i W_ij V_j over fluid and boundary neighbours, δ = det Â_i,
// w = δ / (δ + max(α - δ, 0)), B_i = w Â_i⁻¹ + (1 - w) I.

const CORRECTION_ALPHA: f32 = 0.5;

fn outer(a: vec2<f32>, b: vec2<f32>) -> mat2x2<f32> {
    // Columns: (a.x b.x, a.y b.x), (a.x b.y, a.y b.y).
    return mat2x2<f32>(a.x * b.x, a.y * b.x, a.x * b.y, a.y * b.y);
}

fn weighted_inverse(a: mat2x2<f32>) -> mat2x2<f32> {
    let identity = mat2x2<f32>(1.0, 0.0, 0.0, 1.0);
    // a[column][row]: xx = a[0].x, yx = a[0].y, xy = a[1].x, yy = a[1].y.
    let det = a[0].x * a[1].y - a[1].x * a[0].y;
    let det_sqr = max(CORRECTION_ALPHA - det, 0.0);
    let w = det / (det + det_sqr);
    if w == 0.0 || !is_finite_f32(w) {
        return identity;
    }
    let inv = 1.0 / det;
    let a_inv = mat2x2<f32>(a[1].y * inv, -a[0].y * inv, -a[1].x * inv, a[0].x * inv);
    return a_inv * w + identity * (1.0 - w);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn kernel_correction(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= params.n_fluid {
        return;
    }
    let t = particle_tank[i];
    let xi = pos_frozen[i];
    let win = cell_window(xi);
    var a = mat2x2<f32>(0.0, 0.0, 0.0, 0.0);
    // Fluid neighbours first, then boundary ones, as the CPU sums them.
    for (var y = win.y0; y <= win.y1; y++) {
        let fluid_row = tanks[t].cell_offset + y * params.grid_nx;
        for (var j = cell_start[fluid_row + win.x0]; j < cell_start[fluid_row + win.x1 + 1u]; j++) {
            let d = xi - pos_frozen[j];
            let r2 = squared(d);
            if j != i && r2 < params.cutoff_sq {
                let n = make_pair(d, r2);
                a += outer(n.e, n.e) * (-n.r * n.dw * volume[j]);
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
                    a += outer(n.e, n.e) * (-n.r * n.dw * boundary_volume[k]);
                }
            }
            let bc = tanks[t].cell_offset + c;
            for (var s = baffle_cell_start[bc]; s < baffle_cell_start[bc + 1u]; s++) {
                let k = baffle_sorted[s];
                let d = xi - baffle_wall_pos[k];
                let r2 = squared(d);
                if r2 < params.cutoff_sq {
                    let n = make_pair(d, r2);
                    a += outer(n.e, n.e) * (-n.r * n.dw * params.baffle_volume);
                }
            }
        }
    }
    correction[i] = weighted_inverse(a);
}
