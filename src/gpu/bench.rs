//! Seconds per pass on the device, for `slosh bench --backend gpu` (the bench itself is
//! [`crate::bench::bench`], over the tank batch of either backend).

use std::collections::BTreeMap;
use std::time::Instant;

use crate::batch::PassSeconds;
use crate::gpu::{GpuBatch, GpuError, GpuPass};

/// Mean seconds per call of every pass, over all tanks, from `reps` dispatches of each pass
/// alone: timed by timestamp queries where the adapter has them, otherwise by submit-and-wait.
pub fn pass_seconds(batch: &GpuBatch, reps: u32) -> Result<PassSeconds, GpuError> {
    Ok(if batch.runtime().ctx.timestamps {
        PassSeconds {
            passes: pass_seconds_by_timestamps(batch, reps)?,
            timing: format!(
                "timestamp queries around each of {reps} dispatches of the pass (compute pass \
                 only), all tanks"
            ),
        }
    } else {
        PassSeconds {
            passes: pass_seconds_by_waiting(batch, reps)?,
            timing: format!("submit-and-wait around {reps} dispatches of the pass, all tanks"),
        }
    })
}

/// Mean seconds per call of every pass: `reps` dispatches of one pass in one submission, waited
/// for (includes the submission's overhead).
fn pass_seconds_by_waiting(batch: &GpuBatch, reps: u32) -> Result<BTreeMap<String, f64>, GpuError> {
    let ctx = &batch.runtime().ctx;
    let mut passes = BTreeMap::new();
    for pass in GpuPass::ALL {
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        for _ in 0..reps {
            batch.encode_pass(&mut encoder, pass);
        }
        let t0 = Instant::now();
        ctx.queue.submit([encoder.finish()]);
        ctx.wait()?;
        passes.insert(pass.name().to_string(), t0.elapsed().as_secs_f64() / reps as f64);
    }
    Ok(passes)
}

/// Mean seconds per call of every pass from device timestamps written at the beginning and end of
/// each of `reps` compute passes (one submission for all).
fn pass_seconds_by_timestamps(
    batch: &GpuBatch,
    reps: u32,
) -> Result<BTreeMap<String, f64>, GpuError> {
    let ctx = &batch.runtime().ctx;
    let count = 2 * reps * GpuPass::ALL.len() as u32;
    let queries = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
        label: Some("pass_timestamps"),
        ty: wgpu::QueryType::Timestamp,
        count,
    });
    let resolved = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("pass_timestamps_resolved"),
        size: count as u64 * 8,
        usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let mut index = 0;
    for pass in GpuPass::ALL {
        for _ in 0..reps {
            let writes = wgpu::ComputePassTimestampWrites {
                query_set: &queries,
                beginning_of_pass_write_index: Some(index),
                end_of_pass_write_index: Some(index + 1),
            };
            batch.encode_pass_timed(&mut encoder, pass, Some(writes));
            index += 2;
        }
    }
    encoder.resolve_query_set(&queries, 0..count, &resolved, 0);
    ctx.queue.submit([encoder.finish()]);
    ctx.wait()?;
    let ticks: Vec<u64> = batch.try_read(&resolved)?;
    let seconds_per_tick = ctx.queue.get_timestamp_period() as f64 * 1e-9;
    let mut passes = BTreeMap::new();
    for (k, pass) in GpuPass::ALL.iter().enumerate() {
        let span = |r: usize| {
            let i = 2 * (k * reps as usize + r);
            ticks[i + 1].saturating_sub(ticks[i])
        };
        let total: u64 = (0..reps as usize).map(span).sum();
        passes.insert(pass.name().to_string(), total as f64 * seconds_per_tick / reps as f64);
    }
    Ok(passes)
}
