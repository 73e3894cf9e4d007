//! `slosh simulate`: run one case and write its probe series, summary and optional snapshots.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use crate::analysis::{
    coefficient_of_variation, dominant_frequency, eta_mean, period_amplitudes,
    period_first_harmonics, settling, Settling,
};
use crate::batch::{BatchError, TankBatch, TankProbe};
use crate::case::Case;
use crate::output::csv::CsvWriter;
use crate::output::vtk::{write_vtp, PvdWriter, VtpField};
use crate::probes::{ProbeLayout, ProbeSample};
use crate::sph::simulation::{GuardError, TankSimulation};

/// Periods averaged in `eta_mean` (docs/method.md §4).
pub const ETA_MEAN_PERIODS: usize = 10;

/// What `simulate` runs and writes.
#[derive(Debug, Clone)]
pub struct SimulateOptions {
    /// Simulated duration (s).
    pub duration: f64,
    /// Output folder.
    pub out: PathBuf,
    /// Interval between VTK snapshots (s); none without it.
    pub vtp_every: Option<f64>,
    /// Controller of the baffle (`none` or `expert`, see [`crate::control::by_name`]).
    pub policy: String,
    /// Time at which control starts (s); the baffle holds its neutral command before.
    pub control_start: f64,
}

impl SimulateOptions {
    /// Defaults: no snapshots, no control.
    pub fn new(duration: f64, out: PathBuf) -> Self {
        Self { duration, out, vtp_every: None, policy: "none".into(), control_start: 0.0 }
    }
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub case: String,
    pub dp: f64,
    pub fluid_particles: usize,
    pub boundary_particles: usize,
    pub duration_s: f64,
    pub advection_steps: u64,
    pub acoustic_steps: u64,
    pub advection_dt_s: f64,
    pub acoustic_dt_s: f64,
    pub wall_time_s: f64,
    /// Mean left-gauge amplitude over the last 10 excitation periods (m); null if the run covers
    /// fewer than 10 periods or the tank is not shaken.
    pub eta_mean: Option<f64>,
    /// Left-gauge amplitude of every complete excitation period (m).
    pub period_amplitudes: Vec<f64>,
    /// First-harmonic amplitude of `η - d` at the left and the right gauge in every complete
    /// excitation period (m): a droplet over a gauge moves it by its share of the period only
    /// (`analysis::period_first_harmonics`).
    pub period_first_harmonic_left: Vec<f64>,
    pub period_first_harmonic_right: Vec<f64>,
    /// Mean of the last 10 first-harmonic amplitudes at the left gauge (m), beside `eta_mean`,
    /// and at the right gauge; null where `eta_mean` is.
    pub eta_mean_first_harmonic: Option<f64>,
    pub eta_mean_first_harmonic_right: Option<f64>,
    /// Coefficient of variation of the last 10 left-gauge first-harmonic amplitudes.
    pub first_harmonic_coefficient_of_variation: Option<f64>,
    /// Whether the left gauge has settled: that coefficient of variation ≤ 10 % and `η_mean` of
    /// the last two consecutive 10-period windows within 5 % of each other.
    pub settling: Settling,
    /// Largest |η - d| at either gauge over the run (m).
    pub max_elevation: f64,
    /// Frequency of the largest spectral peak of the left gauge's η over the last
    /// [`RESPONSE_RECORD_S`] of the run (all of it when shorter), as `validate baffle-tank`'s
    /// `response_frequency_hz` (Hz); null for a record too short or constant.
    pub response_frequency_hz: Option<f64>,
}

/// The record (s) at the end of a run over which `summary.json` takes the response frequency.
pub const RESPONSE_RECORD_S: f64 = 20.0;

/// Errors of a simulate run.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    #[error(transparent)]
    Batch(#[from] BatchError),
    #[error("cannot write {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{0}")]
    Policy(String),
}

impl From<GuardError> for SimulateError {
    fn from(e: GuardError) -> Self {
        SimulateError::Batch(e.into())
    }
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SimulateError + '_ {
    move |source| SimulateError::Io { path: path.to_path_buf(), source }
}

/// Output folder of tank k of a batch of `tanks`: `out` itself for one tank, `out/env_KK` for
/// several.
pub fn env_dir(out: &Path, tanks: usize, k: usize) -> PathBuf {
    if tanks == 1 {
        out.to_path_buf()
    } else {
        out.join(format!("env_{k:02}"))
    }
}

/// What one tank of a run writes as it goes.
struct TankWriter {
    dir: PathBuf,
    probes: (CsvWriter, PathBuf),
    energies: (CsvWriter, PathBuf),
    strain: Option<(CsvWriter, PathBuf)>,
    pvd: Option<PvdWriter>,
    samples: Vec<ProbeSample>,
}

impl TankWriter {
    /// Creates `dir` and the series of a tank like `sim`, with snapshots if `snapshots`.
    fn create(
        dir: PathBuf,
        layout: &ProbeLayout,
        sim: &TankSimulation,
        snapshots: bool,
    ) -> Result<Self, SimulateError> {
        std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
        let csv = |name: &str, header: &[String]| -> Result<(CsvWriter, PathBuf), SimulateError> {
            let path = dir.join(name);
            Ok((CsvWriter::create(&path, header).map_err(io_err(&path))?, path))
        };
        let mut header = layout.header();
        let mut energy_header = vec!["t_s".to_string(), "FK_J".into(), "FP_J".into()];
        if sim.baffle.is_some() {
            header.extend(layout.baffle_header());
            energy_header.extend(["BK_J".to_string(), "BE_J".into()]);
        }
        let strain = match sim.baffle.as_ref() {
            Some(b) => {
                let mut h = vec!["t_s".to_string()];
                h.extend(b.von_mises_by_row().iter().map(|(y, _)| format!("y{y:.4}_m")));
                Some(csv("von_mises.csv", &h)?)
            }
            None => None,
        };
        Ok(Self {
            probes: csv("probes.csv", &header)?,
            energies: csv("energies.csv", &energy_header)?,
            strain,
            pvd: snapshots.then(|| PvdWriter::new(&dir.join("particles.pvd"))),
            samples: Vec::new(),
            dir,
        })
    }

    /// Appends one sample's rows.
    fn write(&mut self, layout: &ProbeLayout, t: f64, p: TankProbe) -> Result<(), SimulateError> {
        let mut row = layout.row(&p.sample);
        let mut e = vec![t, p.kinetic_energy, p.potential_energy];
        if let Some(b) = &p.baffle {
            row.extend(layout.baffle_row(b));
            e.extend([b.kinetic_energy, b.elastic_energy]);
        }
        let (csv, path) = &mut self.probes;
        csv.row(&row).map_err(io_err(path))?;
        let (csv, path) = &mut self.energies;
        csv.row(&e).map_err(io_err(path))?;
        if let Some((csv, path)) = self.strain.as_mut() {
            let mut r = vec![t];
            r.extend(p.von_mises);
            csv.row(&r).map_err(io_err(path))?;
        }
        self.samples.push(p.sample);
        Ok(())
    }

    /// Closes the series.
    fn finish(self) -> Result<(PathBuf, Vec<ProbeSample>), SimulateError> {
        for (csv, path) in
            [Some(self.probes), Some(self.energies), self.strain].into_iter().flatten()
        {
            csv.finish().map_err(io_err(&path))?;
        }
        Ok((self.dir, self.samples))
    }
}

/// Runs every tank of `batch` (fresh tanks of `case`) for `opts.duration`, sampling the probes
/// every `case.output.interval`; each tank's baffle is driven by its own `opts.policy`
/// controller from `opts.control_start` on. Tank k writes into [`env_dir`]. Calls
/// `progress(t)` after every sample. Returns each tank's summary, also written as its
/// `summary.json`.
pub fn simulate(
    batch: &mut dyn TankBatch,
    case: &Case,
    opts: &SimulateOptions,
    mut progress: impl FnMut(f64),
) -> Result<Vec<Summary>, SimulateError> {
    let tanks = batch.tanks();
    let mut controllers = (0..tanks)
        .map(|_| crate::control::by_name(&opts.policy, case))
        .collect::<Result<Vec<_>, _>>()
        .map_err(SimulateError::Policy)?;
    let start = Instant::now();
    let layout = ProbeLayout::from_case(case);
    let sims = batch.read_state()?.to_vec();
    let mut writers = (0..tanks)
        .map(|k| {
            let dir = env_dir(&opts.out, tanks, k);
            TankWriter::create(dir, &layout, &sims[k], opts.vtp_every.is_some())
        })
        .collect::<Result<Vec<_>, _>>()?;
    let control_start = opts.control_start;
    let mut command = |k: usize, t: f64| {
        (t + 1e-9 >= control_start).then(|| controllers[k].command(t - control_start))
    };
    let dt = batch.params().advection_dt as f64;
    let interval = case.output.interval;
    let (mut next_sample, mut next_snapshot) = (0.0, 0.0);
    let mut controlling = false;
    // Steps taken by the run and those not yet handed to the batch: the batch advances in one
    // call up to the next sample (one submission on the device).
    let (mut steps, mut pending) = (0u64, 0u64);
    loop {
        let t = steps as f64 * dt;
        if t + 1e-9 >= next_sample {
            let probes = batch.advance_and_probe(pending, &mut command)?;
            pending = 0;
            for (w, p) in writers.iter_mut().zip(probes) {
                w.write(&layout, t, p)?;
            }
            next_sample += interval;
            progress(t);
        }
        if let Some(every) = opts.vtp_every {
            if t + 1e-9 >= next_snapshot {
                batch.advance(std::mem::take(&mut pending), &mut command)?;
                for (w, sim) in writers.iter_mut().zip(batch.read_state()?) {
                    let pvd = w.pvd.as_mut().expect("snapshots were asked for");
                    write_snapshot(&w.dir, pvd, sim).map_err(io_err(&w.dir))?;
                }
                next_snapshot += every;
            }
        }
        if t + 0.5 * dt > opts.duration {
            break;
        }
        if !controlling && t + 1e-9 >= control_start {
            batch.advance(std::mem::take(&mut pending), &mut command)?;
            for k in 0..tanks {
                batch.start_control(k);
            }
            controlling = true;
        }
        steps += 1;
        pending += 1;
    }
    batch.advance(pending, &mut command)?;
    let wall = start.elapsed().as_secs_f64();
    let mut summaries = Vec::with_capacity(tanks);
    for (k, w) in writers.into_iter().enumerate() {
        let (dir, samples) = w.finish()?;
        let summary = summarize(case, &sims[k], steps, &samples, wall);
        let path = dir.join("summary.json");
        let json = serde_json::to_string_pretty(&summary).expect("summary serializes");
        std::fs::write(&path, json + "\n").map_err(io_err(&path))?;
        summaries.push(summary);
    }
    Ok(summaries)
}

/// `summary.json` of a run of `case` that took `steps` advection steps of `sim`'s size and
/// sampled `samples`, in `wall` seconds (the CPU path and the GPU path both write it).
pub fn summarize(
    case: &Case,
    sim: &TankSimulation,
    steps: u64,
    samples: &[ProbeSample],
    wall: f64,
) -> Summary {
    let t: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let eta_l: Vec<f64> = samples.iter().map(|s| s.eta_left() as f64).collect();
    let eta_r: Vec<f64> = samples.iter().map(|s| s.eta_right() as f64).collect();
    let d = case.fluid.depth;
    let shaken = case.excitation.amplitude > 0.0;
    let period = 1.0 / case.excitation.frequency;
    let amplitudes = if shaken { period_amplitudes(&t, &eta_l, period, 0.0) } else { Vec::new() };
    let first = |eta: &[f64]| {
        if shaken {
            period_first_harmonics(&t, eta, period, 0.0, d)
        } else {
            Vec::new()
        }
    };
    let (first_l, first_r) = (first(&eta_l), first(&eta_r));
    let last = first_l.len().checked_sub(ETA_MEAN_PERIODS).map(|k| &first_l[k..]);
    let max_elevation = samples
        .iter()
        .map(|s| (s.eta_left() as f64 - d).abs().max((s.eta_right() as f64 - d).abs()))
        .fold(0.0, f64::max);
    Summary {
        case: case.name.clone(),
        dp: case.resolution.dp,
        fluid_particles: sim.fluid.len(),
        boundary_particles: sim.boundary.len(),
        duration_s: steps as f64 * sim.params.advection_dt as f64,
        advection_steps: steps,
        acoustic_steps: steps * sim.params.acoustic_steps as u64,
        advection_dt_s: sim.params.advection_dt as f64,
        acoustic_dt_s: sim.params.acoustic_dt as f64,
        wall_time_s: wall,
        eta_mean: eta_mean(&amplitudes, ETA_MEAN_PERIODS),
        eta_mean_first_harmonic: eta_mean(&first_l, ETA_MEAN_PERIODS),
        eta_mean_first_harmonic_right: eta_mean(&first_r, ETA_MEAN_PERIODS),
        first_harmonic_coefficient_of_variation: last.and_then(coefficient_of_variation),
        settling: settling(&amplitudes, &first_l, ETA_MEAN_PERIODS),
        period_amplitudes: amplitudes,
        period_first_harmonic_left: first_l,
        period_first_harmonic_right: first_r,
        max_elevation,
        response_frequency_hz: {
            let end = t.last().copied().unwrap_or(0.0);
            let tail = t.iter().position(|&ti| ti >= end - RESPONSE_RECORD_S).unwrap_or(0);
            dominant_frequency(&t[tail..], &eta_l[tail..])
        },
    }
}

/// Writes the fluid and boundary particles of `sim` as `particles_NNNNN.vtp` and indexes it.
fn write_snapshot(dir: &Path, pvd: &mut PvdWriter, sim: &TankSimulation) -> std::io::Result<()> {
    let name = format!("particles_{:05}.vtp", pvd.len());
    let f = &sim.fluid;
    let b = &sim.boundary;
    let mut pos: Vec<[f32; 2]> = f.pos.iter().map(|p| [p.x, p.y]).collect();
    pos.extend(b.pos.iter().map(|p| [p.x, p.y]));
    let mut vel: Vec<[f32; 2]> = f.vel.iter().map(|v| [v.x, v.y]).collect();
    vel.extend(b.vel.iter().map(|v| [v.x, v.y]));
    let mut pressure = f.p.clone();
    pressure.resize(pos.len(), 0.0);
    let mut density = f.rho.clone();
    density.resize(pos.len(), sim.params.rho0);
    let mut kind = vec![0u32; f.len()];
    kind.resize(pos.len(), 1);
    let fields = [
        VtpField::vector2("velocity_m_s", &vel),
        VtpField::scalar("pressure_Pa", &pressure),
        VtpField::scalar("density_kg_m3", &density),
        VtpField::int("kind_fluid0_wall1", &kind),
    ];
    write_vtp(&dir.join(&name), &pos, &fields)?;
    pvd.add(sim.time(), &name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec2;

    /// The summary's response frequency is the left gauge's over the last 20 s only: a larger
    /// start-up at another frequency before them does not enter.
    #[test]
    fn the_response_frequency_is_taken_over_the_last_20_s() {
        let case = Case::default_case().with_dp(0.02);
        let sim = TankSimulation::new(&case);
        let d = case.fluid.depth;
        let samples: Vec<ProbeSample> = (0..=600)
            .map(|k| {
                let t = k as f64 * 0.05;
                let w = |f: f64| (2.0 * std::f64::consts::PI * f * t).sin();
                let x = if t < 10.0 { 0.05 * w(0.7) } else { 0.01 * w(1.1) };
                ProbeSample { t, eta: vec![(d + x) as f32; 2], velocity: vec![Vec2::ZERO] }
            })
            .collect();
        let whole: Vec<f64> = samples.iter().map(|s| s.eta_left() as f64).collect();
        let t: Vec<f64> = samples.iter().map(|s| s.t).collect();
        let whole = dominant_frequency(&t, &whole).unwrap();
        assert!((whole - 0.7).abs() < 0.03, "the whole record peaks at the start-up's {whole}");
        let summary = summarize(&case, &sim, 0, &samples, 0.0);
        let f = summary.response_frequency_hz.unwrap();
        assert!((f - 1.1).abs() < 0.02, "{f}");
    }
}
