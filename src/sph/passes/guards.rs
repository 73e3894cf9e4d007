//! Guards (docs/method.md §3.6): the fixed time steps assume no particle is faster than the
//! reference speed and every value is finite. The first particle that breaks either is reported.

use rayon::prelude::*;

use crate::math::Vec2;
use crate::sph::state::FluidParticles;

/// What a guard found, on either backend. The CPU path knows the offender's state at the trip;
/// the device records only which guard tripped in which step for which particle, so its trips
/// leave the position, the speed, the field and the count out (`None`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Trip {
    /// A particle's speed exceeded the reference speed the time steps were fixed for.
    Speed { particle: usize, position: Option<Vec2>, speed: Option<f32>, limit: f32 },
    /// A field of a fluid particle turned NaN or infinite.
    NonFinite { particle: usize, position: Option<Vec2>, field: Option<&'static str> },
    /// A particle left the tank's cell grid.
    LeftDomain { particle: usize, position: Option<Vec2> },
    /// The baffle's state (position, velocity or deformation gradient) turned NaN or infinite,
    /// at the given baffle particle where known.
    BaffleNonFinite { particle: Option<usize> },
    /// A fluid particle has more neighbours than the lists hold.
    NeighborOverflow { particle: usize, count: Option<usize>, capacity: Option<usize> },
    /// A baffle particle has more fluid neighbours than the lists hold.
    BaffleNeighborOverflow { particle: usize },
}

/// ` at (x, y) m`, or nothing for an unknown position.
fn at(position: Option<Vec2>) -> String {
    position.map_or(String::new(), |p| format!(" at ({:.4}, {:.4}) m", p.x, p.y))
}

impl std::fmt::Display for Trip {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Trip::Speed { particle, position, speed, limit } => write!(
                f,
                "fluid particle {particle}{} moves {} the reference speed U_ref = {limit:.3} m/s \
                 the fixed time steps assume (raise fluid.reference_speed in the case file if \
                 this is physical)",
                at(position),
                speed.map_or("faster than".to_string(), |v| format!("at {v:.3} m/s, above")),
            ),
            Trip::NonFinite { particle, position, field } => write!(
                f,
                "fluid particle {particle}{} has a non-finite {}",
                at(position),
                field.unwrap_or("position, velocity, density or pressure")
            ),
            Trip::LeftDomain { particle, position: Some(p) } => {
                write!(f, "fluid particle {particle} left the tank at ({:.4}, {:.4}) m", p.x, p.y)
            }
            Trip::LeftDomain { particle, position: None } => {
                write!(f, "fluid particle {particle} left the tank's cell grid")
            }
            Trip::BaffleNonFinite { particle: None } => {
                write!(f, "the baffle's position, velocity or deformation is non-finite")
            }
            Trip::BaffleNonFinite { particle: Some(i) } => write!(
                f,
                "baffle particle {i} has a non-finite position, velocity or deformation gradient"
            ),
            Trip::NeighborOverflow { particle, count: Some(count), capacity: Some(capacity) } => {
                write!(
                    f,
                    "particle {particle} has {count} neighbours, more than the {capacity} the lists \
                     hold (the fluid is compressed far beyond its rest spacing)"
                )
            }
            Trip::NeighborOverflow { particle, .. } => write!(
                f,
                "fluid particle {particle} has more neighbours than the lists hold (the fluid is \
                 compressed far beyond its rest spacing)"
            ),
            Trip::BaffleNeighborOverflow { particle } => write!(
                f,
                "baffle particle {particle} has more fluid neighbours than the lists hold"
            ),
        }
    }
}

/// Checks speed and finiteness of every fluid particle; returns the lowest-index trip.
pub fn guards(fluid: &FluidParticles, speed_limit: f32) -> Option<Trip> {
    let limit_sq = speed_limit * speed_limit;
    (0..fluid.len())
        .into_par_iter()
        .with_min_len(1024)
        .find_first(|&i| {
            let v = fluid.vel[i];
            !(v.norm_squared() <= limit_sq
                && fluid.pos[i].is_finite()
                && fluid.rho[i].is_finite()
                && fluid.p[i].is_finite())
        })
        .map(|i| {
            let position = fluid.pos[i];
            let v = fluid.vel[i];
            if !v.is_finite() {
                Trip::NonFinite { particle: i, position: Some(position), field: Some("velocity") }
            } else if !position.is_finite() {
                Trip::NonFinite { particle: i, position: Some(position), field: Some("position") }
            } else if !fluid.rho[i].is_finite() {
                Trip::NonFinite { particle: i, position: Some(position), field: Some("density") }
            } else if !fluid.p[i].is_finite() {
                Trip::NonFinite { particle: i, position: Some(position), field: Some("pressure") }
            } else {
                Trip::Speed {
                    particle: i,
                    position: Some(position),
                    speed: Some(v.norm()),
                    limit: speed_limit,
                }
            }
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_speed_and_nan() {
        let mut fluid = FluidParticles::at_rest(vec![Vec2::new(0.1, 0.1); 10], 1000.0, 1e-4);
        assert_eq!(guards(&fluid, 1.0), None);
        fluid.vel[7] = Vec2::new(0.0, -1.5);
        assert!(matches!(guards(&fluid, 1.0), Some(Trip::Speed { particle: 7, .. })));
        fluid.rho[3] = f32::NAN;
        assert!(matches!(
            guards(&fluid, 1.0),
            Some(Trip::NonFinite { particle: 3, field: Some("density"), .. })
        ));
    }

    /// One message per trip, whichever backend found it: the CPU's names the state, the
    /// device's what it records.
    #[test]
    fn a_trip_says_what_its_backend_knows() {
        let cpu = Trip::Speed {
            particle: 7,
            position: Some(Vec2::new(0.5, 0.25)),
            speed: Some(3.0),
            limit: 2.801,
        };
        assert!(
            cpu.to_string().starts_with(
                "fluid particle 7 at (0.5000, 0.2500) m moves at 3.000 m/s, above the reference \
                 speed U_ref = 2.801 m/s the fixed time steps assume"
            ),
            "{cpu}"
        );
        let gpu = Trip::Speed { particle: 7, position: None, speed: None, limit: 2.801 };
        assert!(
            gpu.to_string().starts_with(
                "fluid particle 7 moves faster than the reference speed U_ref = 2.801 m/s"
            ),
            "{gpu}"
        );
        let cpu = Trip::NeighborOverflow { particle: 3, count: Some(50), capacity: Some(48) };
        assert!(cpu.to_string().starts_with("particle 3 has 50 neighbours, more than the 48"));
        let gpu = Trip::NeighborOverflow { particle: 3, count: None, capacity: None };
        assert!(gpu.to_string().starts_with("fluid particle 3 has more neighbours than"));
        let gpu = Trip::NonFinite { particle: 2, position: None, field: None };
        assert_eq!(
            gpu.to_string(),
            "fluid particle 2 has a non-finite position, velocity, density or pressure"
        );
    }
}
