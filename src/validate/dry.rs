//! A solid alone on either backend: the one loop of the dry validations (oscillating-plate,
//! baffle-bending). On the CPU it is [`Solid::sub_step`]; on the GPU the coupled baffle's
//! sub-cycle run alone ([`GpuDrySolid`]). Both take the same sub-steps with the same body
//! accelerations and sample the same particles, so everything measured from the samples is the
//! same code on both.

use super::ValidateError;
use crate::batch::{Backend, BatchError};
use crate::gpu::dry_solid::{sample_points, GpuDrySolid};
use crate::gpu::GpuError;
use crate::math::Vec2;
use crate::solid::{BaseMotion, Solid};

/// A solid stepped by sub-steps of a fixed `dt`, its base held fixed, no fluid.
pub struct DrySolid {
    /// The body: on the CPU its state; on the GPU its reference, and its state as last read
    /// back ([`DrySolid::is_finite`], [`DrySolid::solid`]).
    solid: Solid,
    dt: f32,
    device: Option<GpuDrySolid>,
}

fn device_error(e: GpuError) -> ValidateError {
    match e {
        GpuError::BaffleTooLarge { particles, capacity, .. } => {
            ValidateError::SolidTooLarge { particles, capacity }
        }
        other => ValidateError::Batch(BatchError::from(other)),
    }
}

impl DrySolid {
    /// `solid`, in its state now, on `backend`, to be advanced by sub-steps of `dt` (s).
    pub fn new(solid: Solid, dt: f32, backend: &Backend) -> Result<Self, ValidateError> {
        let device = match backend {
            Backend::Cpu => None,
            Backend::Gpu { runtime, .. } => {
                Some(GpuDrySolid::new(runtime.clone(), &solid, dt).map_err(device_error)?)
            }
        };
        Ok(Self { solid, dt, device })
    }

    /// One sub-step per element of `acc` (the free particles' body acceleration, m/s²). Returns
    /// the displacements of the particles `watch` after every `every`-th sub-step and after the
    /// last, `watch.len()` per sample.
    pub fn advance(
        &mut self,
        acc: &[Vec2],
        watch: &[usize],
        every: usize,
    ) -> Result<Vec<Vec2>, ValidateError> {
        if let Some(device) = self.device.as_mut() {
            return device.advance(acc, watch, every).map_err(device_error);
        }
        let clamp = BaseMotion::default();
        let mut out = Vec::new();
        let mut done = 0;
        for end in sample_points(acc.len(), every) {
            for &a in &acc[done..end] {
                self.solid.sub_step(self.dt, a, clamp, clamp);
            }
            out.extend(watch.iter().map(|&i| self.solid.body.displacement[i]));
            done = end;
        }
        Ok(out)
    }

    /// The body now (on the GPU, read back).
    pub fn solid(&mut self) -> Result<&Solid, ValidateError> {
        if let Some(device) = &self.device {
            device.store_into(&mut self.solid).map_err(device_error)?;
        }
        Ok(&self.solid)
    }

    /// Whether every position, velocity and deformation gradient is finite now.
    pub fn is_finite(&mut self) -> Result<bool, ValidateError> {
        Ok(self.solid()?.is_finite())
    }
}
