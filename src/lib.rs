//! slosh: a sloshing tank with an elastic baffle, simulated by weakly compressible SPH.
//!
//! The physics lives in [`sph`] (one file per pass, run by one schedule), the inputs in [`case`]
//! and [`scene`], the outputs in [`output`] and [`analysis`]. The learner, `rl`, is the `learner`
//! feature (on by default); without it nothing links libtorch.

pub mod analysis;
pub mod batch;
pub mod bench;
pub mod case;
pub mod control;
pub mod drive;
pub mod env;
pub mod gpu;
pub mod kernel;
pub mod math;
pub mod neighbors;
pub mod output;
pub mod probes;
#[cfg(feature = "learner")]
pub mod rl;
pub mod scene;
pub mod schedule;
pub mod simulate;
pub mod solid;
pub mod sph;
pub mod validate;
