//! Device limits (issue 7, item 5) on the adapter CI has (lavapipe: 128 MiB per storage buffer):
//! the buffer plan of `slosh::gpu::limits` is what a real batch allocates, a batch that does not
//! fit is refused before anything is allocated with the largest number of tanks that does, and
//! that number does fit.
//!
//! Without an adapter the tests fail, unless `SLOSH_ALLOW_NO_ADAPTER=1`: then they print that
//! they skipped.

use std::sync::Arc;

use slosh::case::Case;
use slosh::gpu::limits::{build_batch_tanks, BatchShape};
use slosh::gpu::{GpuBatch, GpuError, GpuRuntime};
use slosh::probes::ProbeLayout;
use slosh::sph::simulation::TankSimulation;

mod common;

fn runtime() -> Option<Arc<GpuRuntime>> {
    match GpuRuntime::new(None) {
        Ok(r) => Some(r),
        Err(e) => {
            common::skip_without_adapter("the GPU limits tests", &e);
            None
        }
    }
}

/// The built-in default case (coarse tank, elastic baffle) at a coarse spacing, so that a real
/// batch is quick to build.
fn case() -> Case {
    Case::default_case().with_dp(0.012)
}

#[test]
fn the_buffer_plan_is_what_a_batch_allocates() {
    let Some(rt) = runtime() else { return };
    let case = case();
    let layout = ProbeLayout::from_case(&case);
    for (tanks, steps) in [(1, 16), (3, 64)] {
        let sims: Vec<TankSimulation> = (0..tanks).map(|_| TankSimulation::new(&case)).collect();
        let batch = GpuBatch::new(rt.clone(), &sims, &layout, steps).unwrap();
        let shape = BatchShape::of(&sims, &layout, steps);
        assert_eq!(shape.total_bytes(), batch.device_bytes(), "{tanks} tanks, {steps} steps");
        assert_eq!(shape.with_tanks(tanks), shape, "copies of one tank scale like the batch");
    }
}

#[test]
fn a_batch_too_large_for_one_storage_buffer_is_refused_with_the_largest_that_fits() {
    let Some(rt) = runtime() else { return };
    let limits = rt.ctx.device.limits();
    let limit = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
    let case = case();
    let layout = ProbeLayout::from_case(&case);
    let one = BatchShape::of(&[TankSimulation::new(&case)], &layout, 1024);
    let largest = one.largest_batch(&limits);
    assert!(largest >= 1, "one tank fits");
    let (buffer, bytes) = one.with_tanks(largest).largest_storage_buffer();
    assert!(bytes <= limit, "{largest} tanks: {buffer} of {bytes} bytes fits {limit}");
    let (_, over) = one.with_tanks(largest + 1).largest_storage_buffer();
    assert!(over > limit, "{} tanks would fit too", largest + 1);

    // Asked for more, the batch is refused before the tanks are built or anything allocated.
    let started = std::time::Instant::now();
    let err = build_batch_tanks(&rt, &case, largest + 1, &layout, 1024).unwrap_err();
    let message = err.to_string();
    eprintln!("{message} (after {:?})", started.elapsed());
    match err {
        GpuError::DoesNotFit { tanks, largest: l, limit: lim, bytes, .. } => {
            assert_eq!((tanks, l, lim), (largest + 1, largest, limit));
            assert!(bytes > limit);
        }
        other => panic!("expected DoesNotFit, got {other}"),
    }
    assert!(message.contains(&format!("largest batch of these tanks that fits is {largest}")));
    // A far larger request is refused as quickly (one tank built, nothing else).
    let err = build_batch_tanks(&rt, &case, 1_000_000, &layout, 1024).unwrap_err();
    assert!(err.to_string().contains(&format!("fits is {largest}")), "{err}");
}

#[test]
fn a_batch_within_the_limits_is_planned_and_built() {
    let Some(rt) = runtime() else { return };
    let limits = rt.ctx.device.limits();
    let case = case();
    let layout = ProbeLayout::from_case(&case);
    let sims = build_batch_tanks(&rt, &case, 2, &layout, 8).unwrap();
    let planned = BatchShape::of(&sims, &layout, 8).check(&limits).unwrap();
    let batch = GpuBatch::new(rt, &sims, &layout, 8).unwrap();
    assert_eq!(planned, batch.device_bytes());
}

#[test]
fn a_batch_past_the_adapters_workgroup_grid_is_refused_with_the_largest_that_fits() {
    // No adapter needed: the check is arithmetic on the plan and the limits.
    let case = case();
    let layout = ProbeLayout::from_case(&case);
    let one = BatchShape::of(&[TankSimulation::new(&case)], &layout, 1);
    let limits = wgpu::Limits { max_compute_workgroups_per_dimension: 16, ..Default::default() };
    // One workgroup per tank in the per-tank passes: 16 tanks fit, 17 do not.
    assert_eq!(one.with_tanks(16).dispatch_too_large(&limits), None);
    assert_eq!(one.with_tanks(17).dispatch_too_large(&limits), Some(("the per-tank passes", 17)));
    match one.with_tanks(17).check(&limits) {
        Err(GpuError::TooManyWorkgroups {
            tanks: 17, workgroups: 17, limit: 16, largest, ..
        }) => {
            assert_eq!(largest, 16)
        }
        other => panic!("17 tanks on a grid of 16: {other:?}"),
    }
    // Per-particle passes spread over rows: at most 2 × 2 workgroups of 128 threads.
    let tiny = wgpu::Limits { max_compute_workgroups_per_dimension: 2, ..Default::default() };
    let groups = (one.fluid as u64).div_ceil(128);
    assert!(groups > 4, "the case has more than 2 × 2 workgroups of fluid");
    assert_eq!(one.dispatch_too_large(&tiny), Some(("the per-particle passes", groups)));
}

#[test]
fn a_baffle_past_the_solid_sub_cycles_workgroup_is_refused_whatever_the_batch() {
    // No adapter needed. The solid sub-cycle runs a tank's baffle in one workgroup, one thread
    // and 48 bytes of workgroup memory a particle: 256 particles with the limits every device
    // has.
    let case = case();
    let layout = ProbeLayout::from_case(&case);
    let one = BatchShape::of(&[TankSimulation::new(&case)], &layout, 1);
    assert!(one.baffle_per_tank > 0, "the default case's baffle is coupled");
    let limits = wgpu::Limits::default();
    assert!(one.check(&limits).is_ok(), "the coarse baffle fits");
    let large = BatchShape { baffle_per_tank: 257, ..one.clone() };
    match large.check(&limits) {
        Err(e @ GpuError::BaffleTooLarge { particles: 257, capacity: 256, .. }) => {
            assert!(e.to_string().contains("workgroup memory"), "{e}");
            assert!(e.to_string().contains("`baffle.dp`"), "the error names the key to change: {e}")
        }
        other => panic!("a baffle of 257 particles: {other:?}"),
    }
    let more = wgpu::Limits {
        max_compute_invocations_per_workgroup: 1024,
        max_compute_workgroup_size_x: 1024,
        max_compute_workgroup_storage_size: 32768,
        ..limits
    };
    assert!(large.check(&more).is_ok(), "672 fit 1024 threads and 32 KiB");
}
