//! [`GpuBatch`] behind the backend-neutral [`TankBatch`]: the device advances the tanks, and a
//! CPU tank per device tank holds what the host reads back (the probe blocks as the CPU path's
//! measurements, the particles on demand).

use std::sync::Arc;

use crate::batch::{
    BatchError, BatchInfo, Commands, DeviceInfo, PassSeconds, TankBatch, TankProbe,
};
use crate::case::Case;
use crate::gpu::{GpuBatch, GpuError, GpuRuntime};
use crate::probes::ProbeLayout;
use crate::sph::params::SimParams;
use crate::sph::simulation::TankSimulation;

/// N tanks on the device, with their host copies.
#[derive(Debug)]
pub struct GpuTanks {
    batch: GpuBatch,
    /// The tanks as built on the CPU, refreshed by [`TankBatch::read_state`].
    host: Vec<TankSimulation>,
}

impl GpuTanks {
    /// `tanks` copies of `case` at t = 0 on `runtime`'s device, in submissions of at most
    /// `steps_per_submission` advection steps; refuses a batch the adapter cannot hold.
    pub fn new(
        runtime: Arc<GpuRuntime>,
        case: &Case,
        tanks: usize,
        steps_per_submission: usize,
    ) -> Result<Self, GpuError> {
        let layout = ProbeLayout::from_case(case);
        let host = crate::gpu::limits::build_batch_tanks(
            &runtime,
            case,
            tanks,
            &layout,
            steps_per_submission,
        )?;
        let batch = GpuBatch::new(runtime, &host, &layout, steps_per_submission)?;
        Ok(Self { batch, host })
    }

    /// The batch on the device.
    pub fn batch(&self) -> &GpuBatch {
        &self.batch
    }
}

/// Every tank's held command (0 without a driven baffle).
fn held_commands(batch: &GpuBatch) -> Vec<f64> {
    let drives = &batch.baffle.actuator.drives;
    (0..batch.tanks()).map(|t| drives.get(t).map_or(0.0, |d| d.command)).collect()
}

/// `command` as the device's command callback: every tank keeps `held` unless it changes it.
fn with_held(mut held: Vec<f64>, command: Commands<'_>) -> impl FnMut(usize, f64) -> f64 + '_ {
    move |t, s| {
        if let Some(c) = command(t, s) {
            held[t] = c;
        }
        held[t]
    }
}

impl TankBatch for GpuTanks {
    fn tanks(&self) -> usize {
        self.batch.tanks()
    }

    fn params(&self) -> &SimParams {
        self.batch.params(0)
    }

    fn steps(&self) -> u64 {
        self.batch.steps()
    }

    fn advance(&mut self, steps: u64, command: Commands) -> Result<(), BatchError> {
        let mut device_command = with_held(held_commands(&self.batch), command);
        Ok(self.batch.advance_commanded(steps, &mut device_command)?)
    }

    fn advance_and_probe(
        &mut self,
        steps: u64,
        command: Commands,
    ) -> Result<Vec<TankProbe>, BatchError> {
        // Whole submissions first, then the last one with the probe block.
        let last = steps.min(self.batch.max_steps_per_submission as u64);
        self.advance(steps - last, &mut *command)?;
        let mut device_command = with_held(held_commands(&self.batch), command);
        Ok(self.batch.advance_and_probe_commanded(last as usize, &mut device_command)?)
    }

    fn read_state(&mut self) -> Result<&[TankSimulation], BatchError> {
        self.batch.try_store_into(&mut self.host).map_err(GpuError::from)?;
        for (t, sim) in self.host.iter_mut().enumerate() {
            sim.restore_steps(self.batch.tank_steps(t));
        }
        Ok(&self.host)
    }

    fn write_state(&mut self, t: usize, state: &TankSimulation) -> Result<(), BatchError> {
        self.batch.write_tank(t, state)?;
        self.host[t] = state.clone();
        self.host[t].tank = t;
        Ok(())
    }

    fn start_control(&mut self, t: usize) {
        if let Some(d) = self.batch.baffle.actuator.drives.get_mut(t) {
            d.control_time = 0.0;
        }
    }

    fn describe(&self) -> BatchInfo {
        let adapter = &self.batch.runtime().ctx.adapter;
        let baffle = self.host[0].baffle.as_ref();
        let commands = self.batch.commands_per_advection_step();
        BatchInfo {
            backend: "gpu",
            adapter: adapter.name.clone(),
            threads: 1,
            fluid_particles: (0..self.batch.tanks()).map(|t| self.batch.fluid_count(t)).sum(),
            solid_particles: baffle.map_or(0, |b| b.solid.len()),
            solid_sub_steps: baffle.map_or(0, |b| b.sub_steps),
            device: Some(DeviceInfo {
                device_type: adapter.device_type.clone(),
                device_memory_per_tank_bytes: self.batch.device_memory_per_tank(),
                steps_per_submission: self.batch.max_steps_per_submission,
                commands_per_acoustic_step: commands.total() as f64
                    / self.batch.params(0).acoustic_steps as f64,
                commands_per_advection_step: commands,
            }),
        }
    }

    /// The device's passes are timed alone, in [`TankBatch::pass_seconds`].
    fn time_passes(&mut self) {}

    fn pass_seconds(&mut self) -> Result<PassSeconds, BatchError> {
        Ok(crate::gpu::bench::pass_seconds(&self.batch, PASS_REPEATS)?)
    }
}

/// Dispatches of each pass that [`TankBatch::pass_seconds`] times on the device.
const PASS_REPEATS: u32 = 10;
