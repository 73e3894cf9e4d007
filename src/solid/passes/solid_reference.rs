//! Reference configuration (t = 0): the solid's neighbours among its own particles, found with
//! its own cell list, and the gradient weights of each pair (docs/method.md §3.3), which make
//! `∇φ_i ≈ Σ_j (φ_j - φ_i) ⊗ g_ij` exact for a linear field (the kernel-gradient correction
//! `g_ij = B0_iᵀ ∇W0_ij V_j`, `B0_i = (-Σ_j r0_ij ⊗ ∇W0_ij V_j)⁻¹`, `∇W0_ij = dW0 e0_ij`,
//! `e0_ij = (r0_i - r0_j)/|r0_i - r0_j|`) or for a quadratic one (a weighted least-squares
//! fit). Both never change (total Lagrangian). Also the reference normals
//! `n0_i = -Σ_j ∇W0_ij V_j / |·|` of the particles near the surface.

use rayon::prelude::*;

use crate::kernel::WendlandC2;
use crate::math::{Mat2, Vec2};
use crate::neighbors::binning::cell_binning;
use crate::neighbors::search::{neighbor_search, CellIndexed};
use crate::neighbors::{CellGrid, CellList, Neighbor, NeighborLists};
use crate::solid::state::SolidGradient;

/// Neighbour-list capacity of a solid particle; a full lattice at h = 1.3 dp has 20 neighbours.
pub const SOLID_NEIGHBOR_CAPACITY: usize = 40;

/// The frozen reference neighbours, or the first particle with more neighbours than the lists
/// hold (with the count needed).
pub fn solid_reference(
    kernel: &WendlandC2,
    pos0: &[Vec2],
) -> Result<NeighborLists, (usize, usize)> {
    let mut lo = Vec2::new(f32::MAX, f32::MAX);
    let mut hi = Vec2::new(f32::MIN, f32::MIN);
    for p in pos0 {
        lo = Vec2::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Vec2::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    let grid = CellGrid::covering(lo, hi, kernel.cutoff());
    let mut cells = CellList::default();
    cell_binning(&grid, pos0, &mut cells);
    let mut lists = NeighborLists::new(SOLID_NEIGHBOR_CAPACITY);
    let candidates = CellIndexed { pos: pos0, cells: &cells, same_set: true };
    if let Some(overflow) = neighbor_search(&grid, kernel, pos0, &candidates, &mut lists) {
        return Err(overflow);
    }
    Ok(lists)
}

/// The gradient weights of each reference pair, `[g_ij, g_ji]` at `entries[i·capacity + m]`
/// (the force of a pair reads both), and whether each particle has the quadratic fit. With
/// [`SolidGradient::Quadratic`] a particle whose neighbours cannot carry the fit (fewer than
/// three distinct rows or columns, as in a body two particles thick) keeps the linear weights.
pub fn pair_gradients(
    kernel: &WendlandC2,
    lists: &NeighborLists,
    volume0: &[f32],
    gradient: SolidGradient,
) -> (Vec<[Vec2; 2]>, Vec<bool>) {
    let n = lists.count.len();
    let (own, fitted): (Vec<Vec<Vec2>>, Vec<bool>) = (0..n)
        .into_par_iter()
        .with_min_len(64)
        .map(|i| {
            let neighbors = lists.of(i);
            let fit = match gradient {
                SolidGradient::Linear => None,
                SolidGradient::Quadratic => quadratic_weights(kernel.h, neighbors, volume0),
            };
            let fitted = fit.is_some();
            (fit.unwrap_or_else(|| linear_weights(neighbors, volume0)), fitted)
        })
        .unzip();
    let mut out = vec![[Vec2::ZERO; 2]; lists.entries.len()];
    for i in 0..n {
        for (m, nb) in lists.of(i).iter().enumerate() {
            let j = nb.j as usize;
            let back = lists
                .of(j)
                .iter()
                .position(|b| b.j as usize == i)
                .expect("the reference lists are symmetric (one cutoff)");
            out[i * lists.capacity + m] = [own[i][m], own[j][back]];
        }
    }
    (out, fitted)
}

/// `g_ij = B0_iᵀ ∇W0_ij V_j`; a particle with too few neighbours (a degenerate moment matrix)
/// stays uncorrected (`B0 = I`).
fn linear_weights(neighbors: &[Neighbor], volume0: &[f32]) -> Vec<Vec2> {
    let mut a = Mat2::ZERO;
    for n in neighbors {
        let r0_ij = n.e * n.r;
        a += r0_ij.outer(n.e * (n.dw * volume0[n.j as usize])) * -1.0;
    }
    let b0 = if a.determinant().abs() > 1e-6 { a.inverse() } else { Mat2::IDENTITY };
    neighbors.iter().map(|n| b0.transpose().mul_vec(n.e * (n.dw * volume0[n.j as usize]))).collect()
}

/// The weights of the fit of `φ_j - φ_i` by `p(Δ) = (Δx, Δy, Δx², ΔxΔy, Δy²)`,
/// `Δ = r0_j - r0_i`, minimising `Σ_j V_j W0_ij (φ_j - φ_i - c·p(Δ))²`: the gradient is
/// `c_0..2`, so `g_ij = V_j W0_ij (M⁻¹ p(Δ_ij))_0..2`, `M = Σ_j V_j W0_ij p pᵀ`. Computed in f64
/// with `Δ` in units of h; `None` where `M` is singular.
fn quadratic_weights(h: f32, neighbors: &[Neighbor], volume0: &[f32]) -> Option<Vec<Vec2>> {
    let h = h as f64;
    let basis = |n: &Neighbor| {
        let dx = -(n.e.x as f64) * n.r as f64 / h;
        let dy = -(n.e.y as f64) * n.r as f64 / h;
        [dx, dy, dx * dx, dx * dy, dy * dy]
    };
    let weight = |n: &Neighbor| volume0[n.j as usize] as f64 * n.w as f64;
    let mut m = [[0.0f64; 5]; 5];
    for n in neighbors {
        let (p, w) = (basis(n), weight(n));
        for a in 0..5 {
            for b in 0..5 {
                m[a][b] += w * p[a] * p[b];
            }
        }
    }
    let inv = invert5(m)?;
    Some(
        neighbors
            .iter()
            .map(|n| {
                let (p, w) = (basis(n), weight(n) / h);
                let row = |r: usize| (0..5).map(|b| inv[r][b] * p[b]).sum::<f64>() * w;
                Vec2::new(row(0) as f32, row(1) as f32)
            })
            .collect(),
    )
}

/// A moment matrix is singular where a pivot falls below this fraction of its largest diagonal
/// entry. A body 2 particles across gives pivots of 2e-9 to 3e-8 (zero but for the f32
/// rounding of the offsets); the smallest of a lattice 4 across is 0.029.
const SINGULAR_PIVOT: f64 = 1e-4;

/// Gauss–Jordan inverse with partial pivoting; `None` where the matrix is singular
/// ([`SINGULAR_PIVOT`]).
fn invert5(mut a: [[f64; 5]; 5]) -> Option<[[f64; 5]; 5]> {
    let scale = (0..5).map(|k| a[k][k].abs()).fold(0.0, f64::max);
    let mut inv = [[0.0f64; 5]; 5];
    for (k, row) in inv.iter_mut().enumerate() {
        row[k] = 1.0;
    }
    for col in 0..5 {
        let pivot = (col..5).max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))?;
        if a[pivot][col].abs() <= SINGULAR_PIVOT * scale {
            return None;
        }
        a.swap(col, pivot);
        inv.swap(col, pivot);
        let d = a[col][col];
        for k in 0..5 {
            a[col][k] /= d;
            inv[col][k] /= d;
        }
        for row in 0..5 {
            let f = a[row][col];
            if row != col && f != 0.0 {
                for k in 0..5 {
                    a[row][k] -= f * a[col][k];
                    inv[row][k] -= f * inv[col][k];
                }
            }
        }
    }
    Some(inv)
}

/// Reference normals from the kernel-gradient sum: `n0_i = -Σ_j ∇W0_ij V_j` normalised where
/// its magnitude exceeds `threshold / h` (a surface particle), zero inside the body.
pub fn reference_normals(
    kernel: &WendlandC2,
    neighbors: &NeighborLists,
    volume0: &[f32],
    threshold: f32,
) -> Vec<Vec2> {
    (0..neighbors.count.len())
        .map(|i| {
            let mut g = Vec2::ZERO;
            for n in neighbors.of(i) {
                g -= n.e * (n.dw * volume0[n.j as usize]);
            }
            if g.norm() * kernel.h > threshold {
                g / g.norm()
            } else {
                Vec2::ZERO
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A body `rows × cols` particles of spacing dp on a lattice, as the baffle is built.
    fn lattice(cols: usize, rows: usize, dp: f32) -> Vec<Vec2> {
        (0..rows)
            .flat_map(|r| {
                (0..cols).map(move |c| Vec2::new((c as f32 + 0.5) * dp, (r as f32 + 0.5) * dp))
            })
            .collect()
    }

    /// The largest error of `Σ_j (φ_j - φ_i) g_ij` against the exact gradient over every
    /// particle, relative to the largest exact gradient.
    fn gradient_error(
        gradient: SolidGradient,
        phi: impl Fn(Vec2) -> f32,
        grad: impl Fn(Vec2) -> Vec2,
    ) -> f32 {
        let dp = 0.0025;
        let kernel = WendlandC2::new(1.3 * dp);
        let pos = lattice(4, 30, dp);
        let volume = vec![dp * dp; pos.len()];
        let lists = solid_reference(&kernel, &pos).unwrap();
        let (weights, _) = pair_gradients(&kernel, &lists, &volume, gradient);
        let (mut worst, mut scale) = (0.0f32, 0.0f32);
        for (i, p) in pos.iter().enumerate() {
            let mut g = Vec2::ZERO;
            for (m, n) in lists.of(i).iter().enumerate() {
                g += weights[i * lists.capacity + m][0] * (phi(pos[n.j as usize]) - phi(*p));
            }
            worst = worst.max((g - grad(*p)).norm());
            scale = scale.max(grad(*p).norm());
        }
        worst / scale
    }

    #[test]
    fn both_gradients_are_exact_for_a_linear_field() {
        for gradient in [SolidGradient::Linear, SolidGradient::Quadratic] {
            let err = gradient_error(gradient, |p| 3.0 * p.x - 2.0 * p.y, |_| Vec2::new(3.0, -2.0));
            assert!(err < 1e-4, "{gradient:?}: {err}");
        }
    }

    /// A bent beam's axial displacement `u = x y` (the beam along y, 4 particles across x):
    /// the quadratic fit is exact everywhere, the linear correction is off at the faces.
    #[test]
    fn only_the_quadratic_gradient_is_exact_for_a_bent_beam() {
        let phi = |p: Vec2| p.x * p.y;
        let grad = |p: Vec2| Vec2::new(p.y, p.x);
        let quadratic = gradient_error(SolidGradient::Quadratic, phi, grad);
        let linear = gradient_error(SolidGradient::Linear, phi, grad);
        assert!(quadratic < 1e-4, "quadratic: {quadratic}");
        assert!(linear > 1e-2, "linear: {linear}");
    }

    /// Two particles across cannot carry a quadratic in x: those particles keep the linear
    /// weights, so the two operators agree.
    #[test]
    fn a_body_two_particles_thick_keeps_the_linear_weights() {
        let dp = 0.005;
        let kernel = WendlandC2::new(1.3 * dp);
        let pos = lattice(2, 10, dp);
        let volume = vec![dp * dp; pos.len()];
        let lists = solid_reference(&kernel, &pos).unwrap();
        let linear = pair_gradients(&kernel, &lists, &volume, SolidGradient::Linear);
        let quadratic = pair_gradients(&kernel, &lists, &volume, SolidGradient::Quadratic);
        assert_eq!(linear.0, quadratic.0);
        assert!(quadratic.1.iter().all(|&fitted| !fitted));
    }
}
