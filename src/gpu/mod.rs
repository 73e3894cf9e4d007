//! The GPU path (docs/method.md §7): every pass of the schedule (fluid, FSI, solid) as a WGSL
//! kernel in `shaders/`, many tanks per dispatch, on wgpu (any Vulkan, Metal or DX12 adapter, or
//! the lavapipe software adapter).
//!
//! - [`device`]: adapter selection and `slosh info`;
//! - [`shaders`]: the WGSL sources, one file per pass named like its CPU twin;
//! - [`layout`]: the parameter structs shared with WGSL;
//! - [`pipelines`]: the compiled passes (`WgPasses`);
//! - [`baffle`]: the coupled baffle's buffers and host clocks (`GpuBaffle`);
//! - [`batch`]: the buffers of N tanks and the advection step on the device (`GpuBatch`);
//! - [`bench`], [`parity`]: throughput per pass, and a device-against-CPU check for any adapter.

pub mod baffle;
pub mod batch;
pub mod bench;
pub mod device;
pub mod dry_solid;
pub mod layout;
pub mod limits;
pub mod parity;
pub mod pipelines;
pub mod shaders;
pub mod tanks;

pub use batch::{GpuBatch, GpuPass, GpuRuntime};
pub use device::{DeviceError, GpuContext, InfoReport};

use crate::sph::simulation::GuardError;

/// Errors of the GPU path.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(transparent)]
    Device(#[from] DeviceError),
    #[error("shader {file} does not compile: {message}")]
    Shader { file: &'static str, message: String },
    #[error("cannot batch these tanks: {0}")]
    Batch(String),
    #[error(
        "{tanks} tanks do not fit on this adapter: their buffer `{buffer}` needs {bytes} bytes, \
         more than the {limit} bytes one storage buffer may hold; the largest batch of these \
         tanks that fits is {largest} (at {steps_per_submission} advection steps per submission)"
    )]
    DoesNotFit {
        tanks: usize,
        buffer: &'static str,
        bytes: u64,
        limit: u64,
        largest: usize,
        steps_per_submission: usize,
    },
    #[error(
        "{tanks} tanks do not fit on this adapter: {passes} need {workgroups} workgroups, more \
         than its grid of {limit} per dimension holds; the largest batch of these tanks that fits \
         is {largest}"
    )]
    TooManyWorkgroups {
        tanks: usize,
        passes: &'static str,
        workgroups: u64,
        limit: u32,
        largest: usize,
    },
    #[error(
        "the baffle has {particles} particles per tank, more than the solid sub-cycle holds on \
         this adapter ({capacity}: one thread and 48 bytes of workgroup memory a particle, of \
         {threads} threads and {workgroup_bytes} bytes per workgroup); use a coarser baffle (a \
         larger `baffle.dp` in the case file; the count goes as 1/baffle.dp²) or the CPU path"
    )]
    BaffleTooLarge { particles: usize, capacity: u32, threads: u32, workgroup_bytes: u32 },
    /// A device guard tripped (the same error as the CPU path's, with what the device records).
    #[error(transparent)]
    Guard(#[from] GuardError),
}
