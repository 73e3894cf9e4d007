//! The probe block of one tank: gauges and velocity probes named and sampled in a fixed order.

use crate::case::Case;
use crate::math::Vec2;
use crate::sph::measure::{free_surface_height, velocity_probe};
use crate::sph::simulation::TankSimulation;

/// Which points a case measures, in output order.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeLayout {
    /// Gauge positions x (m): left gauge, the extra heights, right gauge.
    pub gauges: Vec<f32>,
    /// Velocity probe points (m).
    pub velocity: Vec<Vec2>,
    /// Heights of the baffle deformation probes (m).
    pub deformation: Vec<f32>,
}

/// The baffle's part of a sample (docs/method.md §4–5), for a moving or deforming baffle.
#[derive(Debug, Clone, PartialEq)]
pub struct BaffleSample {
    /// Base displacement X_b (m) and velocity u_x (m/s).
    pub base_displacement: f64,
    pub base_velocity: f64,
    /// Horizontal displacement relative to the base at each deformation probe (m).
    pub deflection: Vec<f32>,
    /// Total fluid force on the baffle (N per metre of depth).
    pub force: Vec2,
    /// Baffle kinetic energy BK and elastic energy BE (J per metre of depth).
    pub kinetic_energy: f64,
    pub elastic_energy: f64,
}

/// One sample of the probe block.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeSample {
    /// Time (s).
    pub t: f64,
    /// Free-surface height at each gauge (m).
    pub eta: Vec<f32>,
    /// Velocity at each probe (m/s).
    pub velocity: Vec<Vec2>,
}

impl ProbeSample {
    /// η at the left gauge (m).
    pub fn eta_left(&self) -> f32 {
        self.eta[0]
    }
    /// η at the right gauge (m).
    pub fn eta_right(&self) -> f32 {
        self.eta[self.eta.len() - 1]
    }
}

impl ProbeLayout {
    pub fn from_case(case: &Case) -> Self {
        let p = &case.probes;
        let mut gauges = vec![p.left_gauge as f32];
        gauges.extend(p.heights.iter().map(|&x| x as f32));
        gauges.push(p.right_gauge as f32);
        let velocity = p.velocity.iter().map(|v| Vec2::new(v[0] as f32, v[1] as f32)).collect();
        let deformation = p.deformation.iter().map(|&y| y as f32).collect();
        Self { gauges, velocity, deformation }
    }

    /// CSV column names matching [`ProbeLayout::row`].
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["t_s".to_string(), "eta_l_m".into()];
        for x in &self.gauges[1..self.gauges.len() - 1] {
            h.push(format!("eta_x{x:.3}_m"));
        }
        h.push("eta_r_m".into());
        for (k, p) in self.velocity.iter().enumerate() {
            h.push(format!("u{k}_x{:.3}_y{:.3}_mps", p.x, p.y));
            h.push(format!("v{k}_x{:.3}_y{:.3}_mps", p.x, p.y));
        }
        h
    }

    pub fn sample(&self, sim: &TankSimulation) -> ProbeSample {
        let (h, dp) = (sim.params.h, sim.params.dp);
        let kernel = sim.params.kernel();
        ProbeSample {
            t: sim.time(),
            eta: self.gauges.iter().map(|&x| free_surface_height(&sim.fluid, x, h, dp)).collect(),
            velocity: self
                .velocity
                .iter()
                .map(|&p| velocity_probe(&sim.fluid, &kernel, p))
                .collect(),
        }
    }

    /// A CSV row for [`ProbeLayout::header`].
    pub fn row(&self, s: &ProbeSample) -> Vec<f64> {
        let mut row = vec![s.t];
        row.extend(s.eta.iter().map(|&e| e as f64));
        for v in &s.velocity {
            row.push(v.x as f64);
            row.push(v.y as f64);
        }
        row
    }

    /// The baffle block, `None` without a moving or deforming baffle.
    pub fn sample_baffle(&self, sim: &TankSimulation) -> Option<BaffleSample> {
        let b = sim.baffle.as_ref()?;
        Some(BaffleSample {
            base_displacement: b.actuator.drive.base_displacement,
            base_velocity: b.base_velocity(),
            deflection: self.deformation.iter().map(|&y| b.deflection_at(y)).collect(),
            force: b.fluid_force(),
            kinetic_energy: b.solid.kinetic_energy(),
            elastic_energy: b.solid.strain_energy(),
        })
    }

    /// CSV column names of [`ProbeLayout::baffle_row`].
    pub fn baffle_header(&self) -> Vec<String> {
        let mut h = vec!["X_b_m".to_string(), "u_x_mps".into()];
        h.extend(self.deformation.iter().map(|y| format!("deflection_y{y:.3}_m")));
        h.push("force_x_N_per_m".into());
        h.push("force_y_N_per_m".into());
        h
    }

    /// The baffle columns appended to a probe row.
    pub fn baffle_row(&self, b: &BaffleSample) -> Vec<f64> {
        let mut row = vec![b.base_displacement, b.base_velocity];
        row.extend(b.deflection.iter().map(|&d| d as f64));
        row.push(b.force.x as f64);
        row.push(b.force.y as f64);
        row
    }
}
