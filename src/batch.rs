//! N tanks of one case advanced together, behind one interface for both backends
//! ([`TankBatch`]): the CPU's tanks in parallel with rayon ([`CpuBatch`]), or the device's
//! ([`GpuTanks`](crate::gpu::tanks::GpuTanks)). `simulate` and `validate` are written once over
//! it; what a backend does not hold (the device's particles, between read-backs) it reads into
//! CPU tanks on demand, so every measurement is the CPU path's code.

use std::collections::BTreeMap;
use std::sync::Arc;

use rayon::prelude::*;

use crate::case::Case;
use crate::drive::BaffleDrive;
use crate::gpu::batch::encode::CommandCount;
use crate::gpu::{GpuError, GpuRuntime};
use crate::probes::{BaffleSample, ProbeLayout, ProbeSample};
use crate::sph::params::SimParams;
use crate::sph::schedule::PassTimings;
use crate::sph::simulation::{GuardError, TankSimulation};

/// One tank's measurements at one time (docs/method.md §4): the probe block, the energies and,
/// with a driven or elastic baffle, the baffle's part.
#[derive(Debug, Clone, PartialEq)]
pub struct TankProbe {
    /// Gauges and velocity probes, at the batch's time.
    pub sample: ProbeSample,
    /// Fluid kinetic energy FK and potential energy FP (J per m of width).
    pub kinetic_energy: f64,
    pub potential_energy: f64,
    /// Base, deflections, fluid force, BK and BE (none without a driven or elastic baffle).
    pub baffle: Option<BaffleSample>,
    /// The largest von Mises strain of every particle row of the baffle, bottom to top (empty
    /// without a baffle).
    pub von_mises: Vec<f64>,
}

/// What runs a batch and what it holds, for reports (`slosh bench`).
#[derive(Debug, Clone, PartialEq)]
pub struct BatchInfo {
    /// `cpu` or `gpu`.
    pub backend: &'static str,
    /// The rayon pool, or the device adapter's name.
    pub adapter: String,
    /// Host threads that advance the tanks (the device's host drives it from one).
    pub threads: usize,
    /// Fluid particles of all tanks.
    pub fluid_particles: usize,
    /// Baffle particles of one tank (0 with a fixed baffle).
    pub solid_particles: usize,
    /// Solid sub-steps per acoustic step (0 with a fixed baffle).
    pub solid_sub_steps: u32,
    /// What only the device has.
    pub device: Option<DeviceInfo>,
}

/// The device's part of [`BatchInfo`] (and of `slosh bench --json`, under these names).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DeviceInfo {
    /// The adapter's kind: `discrete_gpu`, `integrated_gpu`, `cpu`, ...
    pub device_type: String,
    /// Device memory of the batch's buffers per tank (bytes).
    pub device_memory_per_tank_bytes: u64,
    /// Advection steps per submission at most.
    pub steps_per_submission: usize,
    /// Dispatches + compute passes + copies that one advection step records, over its acoustic
    /// steps.
    pub commands_per_acoustic_step: f64,
    /// The commands one advection step records, by kind (counted by the encoder).
    pub commands_per_advection_step: CommandCount,
}

/// Mean seconds per call of each pass, and how they were timed.
#[derive(Debug, Clone, PartialEq)]
pub struct PassSeconds {
    pub passes: BTreeMap<String, f64>,
    pub timing: String,
}

/// Why a batch could not go on.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// A guard tripped (the first, over all tanks): the same error on both backends.
    #[error(transparent)]
    Guard(#[from] GuardError),
    /// The device failed, or refused the batch.
    #[error(transparent)]
    Device(GpuError),
    #[error("{0}")]
    Refused(String),
}

impl From<GpuError> for BatchError {
    fn from(e: GpuError) -> Self {
        match e {
            GpuError::Guard(g) => BatchError::Guard(g),
            other => BatchError::Device(other),
        }
    }
}

/// A command source for [`TankBatch::advance`]: `command(t, s)` is tank t's actuator command
/// (base velocity u_x in m/s, or χ) for the advection step that starts at its time s, or `None`
/// to keep the one it holds.
pub type Commands<'a> = &'a mut dyn FnMut(usize, f64) -> Option<f64>;

/// What [`TankBatch::advance_each`] ends with in one tank: its measurements, or its first
/// guard trip.
pub type TankOutcome = Result<TankProbe, GuardError>;

/// Keeps every tank's command ([`Commands`] that never changes one).
pub fn hold(_tank: usize, _time: f64) -> Option<f64> {
    None
}

/// N tanks of one case. [`TankBatch::advance`] takes every tank the same advection steps;
/// [`TankBatch::advance_each`] lets each tank take its own where the backend can (the CPU),
/// for the vector environment, whose tanks keep their own clocks. A tank that trips a guard
/// has an undefined state and stays tripped until it is written again.
pub trait TankBatch: Send {
    /// Tanks in the batch.
    fn tanks(&self) -> usize;
    /// Tank 0's parameters (time steps, U_ref, particle mass, ...), which every tank of a batch
    /// built from one case shares ([`TankBatch::tank_params`] for a tank written since).
    fn params(&self) -> &SimParams;
    /// Advection steps taken.
    fn steps(&self) -> u64;
    /// Simulated time (s), counted in f64 as advection steps × Dt.
    fn time(&self) -> f64 {
        self.steps() as f64 * self.params().advection_dt as f64
    }
    /// Advances every tank by `steps` advection steps, with the actuator commands `command`
    /// gives. The first guard trip is the error; the tanks' states are then undefined until
    /// written again.
    fn advance(&mut self, steps: u64, command: Commands) -> Result<(), BatchError>;
    /// As [`TankBatch::advance`], then every tank's measurements at the end (on the device,
    /// the one read-back of the whole call).
    fn advance_and_probe(
        &mut self,
        steps: u64,
        command: Commands,
    ) -> Result<Vec<TankProbe>, BatchError>;
    /// Every tank's measurements now.
    fn probe(&mut self) -> Result<Vec<TankProbe>, BatchError> {
        self.advance_and_probe(0, &mut hold)
    }
    /// Advection steps tank t has taken: its own clock, which [`TankBatch::write_state`] sets
    /// (the batch's [`TankBatch::steps`] is tank 0's).
    fn tank_steps(&self, t: usize) -> u64;
    /// Tank t's parameters: on the CPU a tank may differ from tank 0 in more than its
    /// excitation (another depth, other time steps); on the device only in its excitation.
    fn tank_params(&self, t: usize) -> &SimParams;
    /// Tank t's actuator as it stands (the base, the control clock and the command held), `None`
    /// without a driven or elastic baffle.
    fn drive(&self, t: usize) -> Option<BaffleDrive>;
    /// The advection steps each tank takes in [`TankBatch::advance_each`] when tank t wants
    /// `wanted[t]`: on the CPU its own count; on the device, which advances every tank in one
    /// submission, the count most tanks want (the first of the most frequent), at most a
    /// submission's.
    fn step_counts(&self, wanted: &[u64]) -> Vec<u64>;
    /// Advances tank t by `steps[t]` advection steps (counts of [`TankBatch::step_counts`]) with
    /// the commands `command` gives, then measures every tank. A trip in one tank is that
    /// tank's outcome, the others' stand (no pass reads another tank's particles); a tripped
    /// tank's state is undefined, and its outcome stays the trip, until it is written again.
    fn advance_each(
        &mut self,
        steps: &[u64],
        command: Commands,
    ) -> Result<Vec<TankOutcome>, BatchError>;
    /// As [`TankBatch::write_state`], tank t measured at `layout`'s points from then on (the
    /// device measures every tank at its batch's points, and refuses others).
    fn write_tank(
        &mut self,
        t: usize,
        state: &TankSimulation,
        layout: &ProbeLayout,
    ) -> Result<(), BatchError>;
    /// Every tank's state as CPU tanks (the device's read back into host copies).
    fn read_state(&mut self) -> Result<&[TankSimulation], BatchError>;
    /// Replaces tank t's state (fluid, baffle, its clocks) by `state`'s, which must be a tank
    /// of the batch's case (its excitation may differ).
    fn write_state(&mut self, t: usize, state: &TankSimulation) -> Result<(), BatchError>;
    /// Control starts in tank t: its control clock (the active strain's onset) restarts at 0.
    fn start_control(&mut self, t: usize);
    /// What runs the batch and what it holds.
    fn describe(&self) -> BatchInfo;
    /// From now on, times each pass of the advances where the backend can time them in place
    /// (the CPU's: the wall time of every call); the device's passes are timed alone, by
    /// [`TankBatch::pass_seconds`].
    fn time_passes(&mut self);
    /// Mean seconds per call of each pass: on the CPU, of the advances since
    /// [`TankBatch::time_passes`] (every tank's calls); on the device, of a few dispatches of
    /// each pass alone, over all tanks, timed by timestamp queries where the adapter has them,
    /// otherwise by submit-and-wait.
    fn pass_seconds(&mut self) -> Result<PassSeconds, BatchError>;
}

/// Which backend runs a batch.
#[derive(Debug, Clone)]
pub enum Backend {
    /// The CPU path (tanks in parallel with rayon).
    Cpu,
    /// The GPU path on a device, submitting at most `steps_per_submission` advection steps at
    /// once.
    Gpu { runtime: Arc<GpuRuntime>, steps_per_submission: usize },
}

impl Backend {
    /// The GPU backend on `runtime` with the default submission size.
    pub fn gpu(runtime: Arc<GpuRuntime>) -> Self {
        Backend::Gpu { runtime, steps_per_submission: GPU_STEPS_PER_SUBMISSION }
    }

    /// `tanks` copies of `case` at t = 0 on this backend, measured at the case's probes (the
    /// device refuses a batch it cannot hold before building the tanks).
    pub fn batch(&self, case: &Case, tanks: usize) -> Result<Box<dyn TankBatch>, BatchError> {
        if tanks == 0 {
            return Err(BatchError::Refused("a batch needs at least 1 tank".into()));
        }
        let layout = ProbeLayout::from_case(case);
        let states = match self {
            Backend::Cpu => vec![TankSimulation::new(case); tanks],
            Backend::Gpu { runtime, steps_per_submission } => {
                let sps = *steps_per_submission;
                crate::gpu::limits::build_batch_tanks(runtime, case, tanks, &layout, sps)?
            }
        };
        self.batch_of(states, &layout)
    }

    /// A batch of `states` (tanks of one case, whose excitation may differ), measured at
    /// `layout`'s points, the tanks numbered in their order.
    pub fn batch_of(
        &self,
        states: Vec<TankSimulation>,
        layout: &ProbeLayout,
    ) -> Result<Box<dyn TankBatch>, BatchError> {
        if states.is_empty() {
            return Err(BatchError::Refused("a batch needs at least 1 tank".into()));
        }
        Ok(match self {
            Backend::Cpu => Box::new(CpuBatch::of_states(states, layout)),
            Backend::Gpu { runtime, steps_per_submission } => {
                Box::new(crate::gpu::tanks::GpuTanks::of_states(
                    runtime.clone(),
                    states,
                    layout,
                    *steps_per_submission,
                )?)
            }
        })
    }
}

/// Advection steps a GPU batch submits at once by default: a submission's overhead spread over
/// many steps, and a step table of 1024 slots.
pub const GPU_STEPS_PER_SUBMISSION: usize = 1024;

/// Tanks on the CPU path, stepped in parallel (one rayon task per tank, each step).
#[derive(Debug, Clone)]
pub struct CpuBatch {
    tanks: Vec<TankSimulation>,
    /// Where each tank is measured.
    layouts: Vec<ProbeLayout>,
    /// Each tank's guard trip, kept until the tank is written again.
    trips: Vec<Option<GuardError>>,
    /// Each tank's pass timings, once [`TankBatch::time_passes`] asked for them.
    timings: Option<Vec<PassTimings>>,
}

impl CpuBatch {
    /// `tanks` copies of `case` at t = 0, numbered in their guards' messages.
    pub fn new(case: &Case, tanks: usize) -> Self {
        let first = TankSimulation::new(case);
        Self::of_states(vec![first; tanks], &ProbeLayout::from_case(case))
    }

    /// The tanks `states`, numbered in their order, each measured at `layout`'s points.
    pub fn of_states(mut states: Vec<TankSimulation>, layout: &ProbeLayout) -> Self {
        for (k, sim) in states.iter_mut().enumerate() {
            sim.tank = k;
        }
        let n = states.len();
        Self {
            tanks: states,
            layouts: vec![layout.clone(); n],
            trips: vec![None; n],
            timings: None,
        }
    }

    /// One advection step, in parallel, of every tank `live(t)` picks that has not tripped; a
    /// trip is kept in `self.trips`.
    fn step_tanks(&mut self, live: impl Fn(usize) -> bool + Sync) {
        let tanks = self.tanks.par_iter_mut().zip(self.trips.par_iter_mut()).enumerate();
        let step = |t: usize, sim: &mut TankSimulation, trip: &mut Option<GuardError>, timings| {
            if trip.is_none() && live(t) {
                *trip = sim.step(timings).err();
            }
        };
        match self.timings.as_mut() {
            Some(timings) => tanks
                .zip(timings.par_iter_mut())
                .for_each(|((t, (sim, trip)), timings)| step(t, sim, trip, Some(timings))),
            None => tanks.for_each(|(t, (sim, trip))| step(t, sim, trip, None)),
        }
    }

    /// The first trip, in tank order, of a tank not yet written again since.
    fn first_trip(&self) -> Option<GuardError> {
        self.trips.iter().flatten().next().cloned()
    }

    /// The tanks (their states are always at hand on the CPU).
    pub fn sims(&self) -> &[TankSimulation] {
        &self.tanks
    }
}

/// One CPU tank's measurements (the CPU path's code, which the device's reductions mirror).
pub fn probe_of(layout: &ProbeLayout, sim: &TankSimulation) -> TankProbe {
    TankProbe {
        sample: layout.sample(sim),
        kinetic_energy: sim.kinetic_energy(),
        potential_energy: sim.potential_energy(),
        baffle: layout.sample_baffle(sim),
        von_mises: sim
            .baffle
            .as_ref()
            .map_or(Vec::new(), |b| b.von_mises_by_row().iter().map(|&(_, e)| e as f64).collect()),
    }
}

impl TankBatch for CpuBatch {
    fn tanks(&self) -> usize {
        self.tanks.len()
    }

    fn params(&self) -> &SimParams {
        &self.tanks[0].params
    }

    fn steps(&self) -> u64 {
        self.tanks[0].steps()
    }

    fn advance(&mut self, steps: u64, command: Commands) -> Result<(), BatchError> {
        for _ in 0..steps {
            for (t, sim) in self.tanks.iter_mut().enumerate() {
                if let Some(c) = command(t, sim.time()) {
                    sim.set_command(c);
                }
            }
            self.step_tanks(|_| true);
            if let Some(trip) = self.first_trip() {
                return Err(trip.into());
            }
        }
        Ok(())
    }

    fn advance_and_probe(
        &mut self,
        steps: u64,
        command: Commands,
    ) -> Result<Vec<TankProbe>, BatchError> {
        self.advance(steps, command)?;
        let layouts = &self.layouts;
        Ok(self.tanks.par_iter().zip(layouts).map(|(sim, layout)| probe_of(layout, sim)).collect())
    }

    fn tank_steps(&self, t: usize) -> u64 {
        self.tanks[t].steps()
    }

    fn tank_params(&self, t: usize) -> &SimParams {
        &self.tanks[t].params
    }

    fn drive(&self, t: usize) -> Option<BaffleDrive> {
        self.tanks[t].baffle.as_ref().map(|b| b.actuator.drive)
    }

    fn step_counts(&self, wanted: &[u64]) -> Vec<u64> {
        wanted.to_vec()
    }

    fn advance_each(
        &mut self,
        steps: &[u64],
        command: Commands,
    ) -> Result<Vec<TankOutcome>, BatchError> {
        let n = self.tanks.len();
        if steps.len() != n {
            return Err(BatchError::Refused(format!("{} step counts for {n} tanks", steps.len())));
        }
        for s in 0..steps.iter().copied().max().unwrap_or(0) {
            for (t, sim) in self.tanks.iter_mut().enumerate() {
                if s < steps[t] && self.trips[t].is_none() {
                    if let Some(c) = command(t, sim.time()) {
                        sim.set_command(c);
                    }
                }
            }
            self.step_tanks(|t| s < steps[t]);
        }
        let (layouts, trips) = (&self.layouts, &self.trips);
        Ok(self
            .tanks
            .par_iter()
            .zip(layouts.par_iter().zip(trips))
            .map(|(sim, (layout, trip))| {
                trip.clone().map_or_else(|| Ok(probe_of(layout, sim)), Err)
            })
            .collect())
    }

    fn write_tank(
        &mut self,
        t: usize,
        state: &TankSimulation,
        layout: &ProbeLayout,
    ) -> Result<(), BatchError> {
        self.write_state(t, state)?;
        self.layouts[t] = layout.clone();
        Ok(())
    }

    fn read_state(&mut self) -> Result<&[TankSimulation], BatchError> {
        Ok(&self.tanks)
    }

    fn write_state(&mut self, t: usize, state: &TankSimulation) -> Result<(), BatchError> {
        let n = self.tanks.len();
        let tank = self
            .tanks
            .get_mut(t)
            .ok_or_else(|| BatchError::Refused(format!("no tank {t} in a batch of {n}")))?;
        *tank = state.clone();
        tank.tank = t;
        self.trips[t] = None;
        Ok(())
    }

    fn start_control(&mut self, t: usize) {
        if let Some(b) = self.tanks[t].baffle.as_mut() {
            b.actuator.drive.control_time = 0.0;
        }
    }

    fn describe(&self) -> BatchInfo {
        let threads = rayon::current_num_threads();
        let baffle = self.tanks[0].baffle.as_ref();
        BatchInfo {
            backend: "cpu",
            adapter: format!("rayon ({threads} threads)"),
            threads,
            fluid_particles: self.tanks.iter().map(|s| s.fluid.len()).sum(),
            solid_particles: baffle.map_or(0, |b| b.solid.len()),
            solid_sub_steps: baffle.map_or(0, |b| b.sub_steps),
            device: None,
        }
    }

    fn time_passes(&mut self) {
        self.timings = Some(vec![PassTimings::new(); self.tanks.len()]);
    }

    fn pass_seconds(&mut self) -> Result<PassSeconds, BatchError> {
        let mut all = PassTimings::new();
        for timings in self.timings.iter().flatten() {
            all.absorb(timings);
        }
        Ok(PassSeconds {
            passes: all.per_call().into_iter().map(|(n, s)| (n.to_string(), s)).collect(),
            timing: "wall time of every call in the timed steps, every tank's (the tanks in \
                     parallel)"
                .into(),
        })
    }
}

/// Advection steps from `batch`'s clock to the first clock at which `reached(t)` holds (at
/// least 1).
pub fn steps_until(batch: &dyn TankBatch, reached: impl Fn(f64) -> bool) -> u64 {
    let (steps, dt) = (batch.steps(), batch.params().advection_dt as f64);
    let mut n = 1;
    while !reached((steps + n) as f64 * dt) {
        n += 1;
    }
    n
}

/// Steps `batch` (holding its commands) until the first clock t at which `end(t)` holds,
/// measuring every tank now and at the first step at or after each further `interval` (s),
/// `end`'s clock included when it is due; `sample(t, probes, batch)` receives each
/// measurement. The device reads back once per sample.
pub fn run_sampled<E: From<BatchError>>(
    batch: &mut dyn TankBatch,
    interval: f64,
    end: impl Fn(f64) -> bool,
    mut sample: impl FnMut(f64, Vec<TankProbe>, &mut dyn TankBatch) -> Result<(), E>,
) -> Result<(), E> {
    let dt = batch.params().advection_dt as f64;
    let mut next_sample = batch.time();
    let mut probes = None;
    loop {
        let t = batch.time();
        if t + 1e-9 >= next_sample {
            let p = match probes.take() {
                Some(p) => p,
                None => batch.probe()?,
            };
            sample(t, p, batch)?;
            next_sample += interval;
        }
        if end(t) {
            return Ok(());
        }
        let n = steps_until(batch, |t| t + 1e-9 >= next_sample || end(t));
        if (batch.steps() + n) as f64 * dt + 1e-9 >= next_sample {
            probes = Some(batch.advance_and_probe(n, &mut hold)?);
        } else {
            batch.advance(n, &mut hold)?;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two CPU tanks in parallel are two single tanks: the batch changes nothing but the wall
    /// time, and each tank holds its own command.
    #[test]
    fn a_cpu_batch_steps_each_tank_as_alone() {
        let case = Case::default_case().with_dp(0.02);
        let mut batch = CpuBatch::new(&case, 2);
        let mut alone = TankSimulation::new(&case);
        let mut commands = |t: usize, _: f64| Some(if t == 1 { 0.1 } else { -0.1 });
        let probes = batch.advance_and_probe(3, &mut commands).unwrap();
        alone.set_command(0.1);
        for _ in 0..3 {
            alone.step(None).unwrap();
        }
        let layout = ProbeLayout::from_case(&case);
        assert_eq!(probes[1], probe_of(&layout, &alone));
        assert_ne!(probes[0], probes[1], "tank 0 moved its base the other way");
        assert_eq!(batch.steps(), 3);
        assert_eq!(batch.time(), alone.time());
    }

    /// The environment's advance: each CPU tank takes its own count, a trip is that tank's
    /// outcome alone and stays so (the tank no longer steps) until the tank is written again.
    #[test]
    fn a_cpu_batch_advances_each_tank_by_its_own_count_and_keeps_a_trip() {
        let case = Case::default_case().with_dp(0.02);
        let layout = ProbeLayout::from_case(&case);
        let start = TankSimulation::new(&case);
        let mut batch = CpuBatch::of_states(vec![start.clone(); 3], &layout);
        assert_eq!(batch.step_counts(&[2, 3, 1]), [2, 3, 1]);
        let mut fast = start.clone();
        fast.fluid.vel[0].x = 100.0;
        batch.write_state(2, &fast).unwrap();
        let out = batch.advance_each(&[2, 3, 1], &mut hold).unwrap();
        let mut alone = start.clone();
        for n in [2, 3] {
            while alone.steps() < n {
                alone.step(None).unwrap();
            }
            let t = n as usize - 2;
            assert_eq!(out[t].as_ref().unwrap(), &probe_of(&layout, &alone), "tank {t}");
            assert_eq!(batch.tank_steps(t), n);
        }
        let trip = out[2].as_ref().expect_err("tank 2's fast particle trips the speed guard");
        assert_eq!(trip.tank, 2);
        let tripped_at = batch.tank_steps(2);
        let again = batch.advance_each(&[1, 1, 1], &mut hold).unwrap();
        assert_eq!(again[2].as_ref().unwrap_err(), trip, "the trip stays the outcome");
        assert_eq!(batch.tank_steps(2), tripped_at, "a tripped tank is not stepped");
        assert_eq!(batch.tank_steps(0), 3);
        batch.write_tank(2, &start, &layout).unwrap();
        assert!(batch.advance_each(&[0, 0, 1], &mut hold).unwrap()[2].is_ok());
        let refused = batch.advance_each(&[1, 1], &mut hold).unwrap_err().to_string();
        assert_eq!(refused, "2 step counts for 3 tanks");
    }
}
