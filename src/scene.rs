//! Scene generation: particle positions (and wall normals) from a case file.
//!
//! Every body is built from rectangles filled with a square lattice whose spacing is fitted to
//! the rectangle (the nearest whole number of particles per side), so walls, water blocks and the
//! baffle meet without gaps or overlaps whatever the tank size.

use crate::case::{Case, WaterBlock};
use crate::math::Vec2;

/// An axis-aligned rectangle `[x0, x1] × [y0, y1]` (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

impl Rect {
    pub fn new(x0: f64, x1: f64, y0: f64, y1: f64) -> Self {
        Self { x0, x1, y0, y1 }
    }

    /// Lattice points filling the rectangle, spacing fitted to about `dp` along each side.
    pub fn lattice(&self, dp: f64) -> Vec<(f64, f64)> {
        let nx = ((self.x1 - self.x0) / dp).round().max(1.0) as usize;
        let ny = ((self.y1 - self.y0) / dp).round().max(1.0) as usize;
        let (sx, sy) = ((self.x1 - self.x0) / nx as f64, (self.y1 - self.y0) / ny as f64);
        let mut points = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                points.push((self.x0 + (i as f64 + 0.5) * sx, self.y0 + (j as f64 + 0.5) * sy));
            }
        }
        points
    }

    /// Distance from `(x, y)` to the rectangle (0 inside).
    pub fn distance(&self, x: f64, y: f64) -> f64 {
        let dx = (self.x0 - x).max(x - self.x1).max(0.0);
        let dy = (self.y0 - y).max(y - self.y1).max(0.0);
        dx.hypot(dy)
    }

    /// The nearest point of the rectangle to `(x, y)`.
    pub fn clamp(&self, x: f64, y: f64) -> (f64, f64) {
        (x.clamp(self.x0, self.x1), y.clamp(self.y0, self.y1))
    }
}

/// A set of boundary particles: position and unit normal pointing into the fluid.
#[derive(Debug, Clone, Default)]
pub struct BoundaryPoints {
    pub pos: Vec<Vec2>,
    pub normal: Vec<Vec2>,
}

/// All particles of one tank at t = 0.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Particle spacing dp (m).
    pub dp: f64,
    /// Tank interior.
    pub tank: Rect,
    /// Fluid particle positions.
    pub fluid: Vec<Vec2>,
    /// Dummy wall particles (`wall_layers` outside the interior) with inward normals.
    pub walls: BoundaryPoints,
    /// Baffle particles (empty without a baffle) with outward normals, on the baffle's own
    /// lattice of spacing `baffle_dp`.
    pub baffle: BoundaryPoints,
    /// The baffle's particle spacing dp_s (m; `dp` without a baffle), see
    /// [`crate::case::Baffle::solid_spacing`].
    pub baffle_dp: f64,
    /// Baffle rectangle in the model (equivalent thickness), if any.
    pub baffle_rect: Option<Rect>,
}

impl Scene {
    pub fn from_case(case: &Case) -> Scene {
        let dp = case.resolution.dp;
        let tank = Rect::new(0.0, case.tank.length, 0.0, case.tank.height);
        let baffle_rect = case.baffle.as_ref().map(|b| {
            let half = 0.5 * b.effective().thickness;
            Rect::new(b.x_center - half, b.x_center + half, 0.0, b.height)
        });
        let walls = wall_particles(&tank, case.tank.wall_layers, dp);
        let baffle_dp = case.baffle.as_ref().map_or(dp, |b| b.solid_spacing(dp));
        let baffle = baffle_rect.map(|r| baffle_particles(&r, baffle_dp)).unwrap_or_default();
        let default_block = [WaterBlock {
            x: [0.0, case.tank.length],
            y: [0.0, case.fluid.depth],
            surface_amplitude: 0.0,
        }];
        let blocks =
            if case.fluid.blocks.is_empty() { &default_block[..] } else { &case.fluid.blocks };
        let mut fluid = Vec::new();
        for block in blocks {
            for (x, y) in block_particles(block, dp) {
                // Keep water at least dp/2 from the baffle so the two lattices never overlap.
                if baffle_rect.is_some_and(|r| r.distance(x, y) < 0.5 * dp - 1e-9) {
                    continue;
                }
                fluid.push(Vec2::new(x as f32, y as f32));
            }
        }
        Scene { dp, tank, fluid, walls, baffle, baffle_dp, baffle_rect }
    }

    /// Volume `dp_s²` of every baffle particle (m²), the solid's and what the fluid sees.
    pub fn baffle_volume(&self) -> f32 {
        (self.baffle_dp * self.baffle_dp) as f32
    }
}

/// `layers` of dummy particles around the tank interior, as four rectangles (bottom and top span
/// the corners). Normals point to the nearest interior point: inward, diagonal in the corners.
fn wall_particles(tank: &Rect, layers: u32, dp: f64) -> BoundaryPoints {
    let t = layers as f64 * dp;
    let rects = [
        Rect::new(tank.x0 - t, tank.x1 + t, tank.y0 - t, tank.y0),
        Rect::new(tank.x0 - t, tank.x1 + t, tank.y1, tank.y1 + t),
        Rect::new(tank.x0 - t, tank.x0, tank.y0, tank.y1),
        Rect::new(tank.x1, tank.x1 + t, tank.y0, tank.y1),
    ];
    let mut out = BoundaryPoints::default();
    for rect in rects {
        for (x, y) in rect.lattice(dp) {
            let (cx, cy) = tank.clamp(x, y);
            let (nx, ny) = (cx - x, cy - y);
            let len = nx.hypot(ny);
            out.pos.push(Vec2::new(x as f32, y as f32));
            out.normal.push(Vec2::new((nx / len) as f32, (ny / len) as f32));
        }
    }
    out
}

/// The baffle rectangle filled with particles; each normal points out of the nearest face (left,
/// right or top; the bottom stands on the tank floor), diagonal where two faces are equally near.
fn baffle_particles(rect: &Rect, dp: f64) -> BoundaryPoints {
    let mut out = BoundaryPoints::default();
    for (x, y) in rect.lattice(dp) {
        let faces =
            [(x - rect.x0, (-1.0, 0.0)), (rect.x1 - x, (1.0, 0.0)), (rect.y1 - y, (0.0, 1.0))];
        let nearest = faces.iter().map(|f| f.0).fold(f64::INFINITY, f64::min);
        let (mut nx, mut ny) = (0.0, 0.0);
        for (d, n) in faces {
            if d <= nearest + 1e-6 * dp {
                nx += n.0;
                ny += n.1;
            }
        }
        let mut len = f64::hypot(nx, ny);
        if len < 1e-6 {
            // Equally near two opposite faces (the centre column of an odd number of columns):
            // such a particle sees no fluid; give it the first nearest face's normal.
            let first =
                faces.iter().find(|f| f.0 <= nearest + 1e-6 * dp).map_or((0.0, 1.0), |f| f.1);
            (nx, ny, len) = (first.0, first.1, 1.0);
        }
        out.pos.push(Vec2::new(x as f32, y as f32));
        out.normal.push(Vec2::new((nx / len) as f32, (ny / len) as f32));
    }
    out
}

/// Lattice points of a water block; with a cosine surface, the points below it.
fn block_particles(block: &WaterBlock, dp: f64) -> Vec<(f64, f64)> {
    let a = block.surface_amplitude;
    if a == 0.0 {
        return Rect::new(block.x[0], block.x[1], block.y[0], block.y[1]).lattice(dp);
    }
    let width = block.x[1] - block.x[0];
    let surface = |x: f64| block.y[1] + a * (std::f64::consts::PI * (x - block.x[0]) / width).cos();
    let top = block.y[1] + a.abs();
    // Same vertical spacing as the flat block would have, extended up to the highest crest.
    let n_flat = ((block.y[1] - block.y[0]) / dp).round().max(1.0);
    let sy = (block.y[1] - block.y[0]) / n_flat;
    let ny = ((top - block.y[0]) / sy).ceil();
    Rect::new(block.x[0], block.x[1], block.y[0], block.y[0] + ny * sy)
        .lattice(dp)
        .into_iter()
        .filter(|&(x, y)| y < surface(x))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_fits_rectangle_without_gaps() {
        let r = Rect::new(0.0, 1.0, 0.0, 0.2);
        let pts = r.lattice(0.0015);
        // 1.0 / 0.0015 = 666.7 -> 667 columns; 0.2 / 0.0015 = 133.3 -> 133 rows.
        assert_eq!(pts.len(), 667 * 133);
        let xmax = pts.iter().map(|p| p.0).fold(0.0, f64::max);
        assert!((xmax + 0.5 / 667.0 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn wall_normals_point_inward() {
        let tank = Rect::new(0.0, 1.0, 0.0, 0.5);
        let w = wall_particles(&tank, 4, 0.01);
        for (p, n) in w.pos.iter().zip(&w.normal) {
            assert!((n.norm() - 1.0).abs() < 1e-5);
            // A small step along the normal gets closer to the interior.
            let q = *p + *n * 0.001;
            let before = tank.distance(p.x as f64, p.y as f64);
            let after = tank.distance(q.x as f64, q.y as f64);
            assert!(after < before, "normal at {p:?} = {n:?}");
        }
        // Four layers around a 100 × 50 interior.
        assert_eq!(w.pos.len(), 108 * 58 - 100 * 50);
    }

    #[test]
    fn baffle_normals_are_unit_and_point_out_of_the_nearest_face() {
        // Three columns: the centre one is equally near both side faces.
        let rect = Rect::new(0.497, 0.503, 0.0, 0.2);
        let b = baffle_particles(&rect, 0.002);
        assert_eq!(b.pos.len(), 3 * 100);
        for (p, n) in b.pos.iter().zip(&b.normal) {
            assert!((n.norm() - 1.0).abs() < 1e-5, "normal at {p:?} = {n:?}");
        }
        let top_left = b.pos.iter().position(|p| p.x < 0.4985 && p.y > 0.1985).unwrap();
        let n = b.normal[top_left];
        assert!(n.x < -0.7 && n.y > 0.7, "tip corner normal {n:?}");
    }

    #[test]
    fn the_baffle_lattice_has_its_own_spacing_and_the_water_keeps_the_fluids() {
        let case = Case::default_case();
        let scene = Scene::from_case(&case);
        assert!((scene.baffle_dp - 0.0025).abs() < 1e-12);
        // 10 mm × 200 mm at 2.5 mm: 4 columns, 80 rows, centred on x = 0.5.
        assert_eq!(scene.baffle.pos.len(), 4 * 80);
        let mut xs: Vec<f32> = scene.baffle.pos.iter().map(|p| p.x).collect();
        xs.sort_by(f32::total_cmp);
        xs.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
        let expect = [0.49625, 0.49875, 0.50125, 0.50375];
        assert_eq!(xs.len(), 4, "{xs:?}");
        for (x, e) in xs.iter().zip(expect) {
            assert!((x - e).abs() < 1e-6, "{xs:?}");
        }
        // The fluid lattice stays dp/2 (the fluid's) from the baffle's faces.
        let rect = scene.baffle_rect.unwrap();
        let nearest = scene
            .fluid
            .iter()
            .map(|p| rect.distance(p.x as f64, p.y as f64))
            .fold(f64::INFINITY, f64::min);
        assert!((nearest - 0.5 * case.resolution.dp).abs() < 1e-6, "nearest water {nearest}");
    }
}
