//! [`GpuBatch`] behind the backend-neutral [`TankBatch`]: the device advances the tanks, and a
//! CPU tank per device tank holds what the host reads back (the probe blocks as the CPU path's
//! measurements, the particles on demand).

use std::sync::Arc;

use crate::batch::{
    BatchError, BatchInfo, Commands, DeviceInfo, PassSeconds, TankBatch, TankOutcome, TankProbe,
};
use crate::drive::BaffleDrive;
use crate::gpu::{GpuBatch, GpuError, GpuRuntime};
use crate::probes::ProbeLayout;
use crate::sph::params::SimParams;
use crate::sph::simulation::{GuardError, TankSimulation};

/// N tanks on the device, with their host copies.
#[derive(Debug)]
pub struct GpuTanks {
    batch: GpuBatch,
    /// The tanks as built on the CPU, refreshed by [`TankBatch::read_state`].
    host: Vec<TankSimulation>,
    /// Each tank's first guard trip in [`TankBatch::advance_each`], kept until the tank is
    /// written again (the device clears its guards every submission and steps it on).
    trips: Vec<Option<GuardError>>,
}

impl GpuTanks {
    /// The tanks `states` (of one case, their excitation may differ) on `runtime`'s device,
    /// each measured at `layout`'s points, in submissions of at most `steps_per_submission`
    /// advection steps.
    pub fn of_states(
        runtime: Arc<GpuRuntime>,
        mut states: Vec<TankSimulation>,
        layout: &ProbeLayout,
        steps_per_submission: usize,
    ) -> Result<Self, GpuError> {
        for (k, sim) in states.iter_mut().enumerate() {
            sim.tank = k;
        }
        let batch = GpuBatch::new(runtime, &states, layout, steps_per_submission)?;
        let trips = vec![None; states.len()];
        Ok(Self { batch, host: states, trips })
    }

    /// The batch on the device.
    pub fn batch(&self) -> &GpuBatch {
        &self.batch
    }
}

/// The value most of `values` hold (the first of the most frequent, in order).
fn most_common(values: &[u64]) -> u64 {
    let mut best = (0usize, values.first().copied().unwrap_or(0));
    for &v in values {
        let count = values.iter().filter(|&&w| w == v).count();
        if count > best.0 {
            best = (count, v);
        }
    }
    best.1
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

    fn tank_steps(&self, t: usize) -> u64 {
        self.batch.tank_steps(t)
    }

    fn tank_params(&self, t: usize) -> &SimParams {
        self.batch.params(t)
    }

    fn drive(&self, t: usize) -> Option<BaffleDrive> {
        let drives = &self.batch.baffle.actuator.drives;
        if self.batch.baffle.is_coupled() {
            drives.get(t).copied()
        } else {
            None
        }
    }

    fn step_counts(&self, wanted: &[u64]) -> Vec<u64> {
        let n = most_common(wanted).min(self.batch.max_steps_per_submission as u64);
        vec![n; wanted.len()]
    }

    fn advance_each(
        &mut self,
        steps: &[u64],
        command: Commands,
    ) -> Result<Vec<TankOutcome>, BatchError> {
        let n = steps.first().copied().unwrap_or(0);
        if steps.len() != self.batch.tanks() || steps.iter().any(|&s| s != n) {
            return Err(BatchError::Refused(format!(
                "the device advances its {} tanks by one count, not by {steps:?}",
                self.batch.tanks()
            )));
        }
        let mut device_command = with_held(held_commands(&self.batch), command);
        let read = self.batch.advance_interval(n as usize, &mut device_command)?;
        let tanks = self.trips.iter_mut().zip(read.trips).zip(read.probes);
        Ok(tanks
            .map(|((kept, trip), probe)| {
                if kept.is_none() {
                    *kept = trip;
                }
                kept.clone().map_or(Ok(probe), Err)
            })
            .collect())
    }

    fn write_tank(
        &mut self,
        t: usize,
        state: &TankSimulation,
        layout: &ProbeLayout,
    ) -> Result<(), BatchError> {
        if layout != self.batch.probe_layout() {
            return Err(BatchError::Refused(format!(
                "tank {t} would be measured at other points than its batch's (another depth?): \
                 the device measures every tank of a batch at one layout"
            )));
        }
        self.write_state(t, state)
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
        self.host[t].clone_from(state);
        self.host[t].tank = t;
        self.trips[t] = None;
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

#[cfg(test)]
mod tests {
    use super::most_common;

    #[test]
    fn the_device_takes_the_step_count_most_tanks_want() {
        assert_eq!(most_common(&[36, 35, 36]), 36);
        assert_eq!(most_common(&[35, 36]), 35);
        assert_eq!(most_common(&[7]), 7);
    }
}
