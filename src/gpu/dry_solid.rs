//! `GpuDrySolid`: one elastic body alone on the device, with no fluid and no tank: the coupled
//! baffle's solid sub-cycle (`shaders/passes/solid_sub_cycle.wgsl`, the CPU's
//! [`Solid::sub_step`]) run one sub-step per dispatch, each with its own body acceleration, the
//! fluid forces zero and the constrained particles held where they are. What
//! `slosh validate baffle-bending` and `oscillating-plate` run with `--backend gpu`.
//!
//! The body is one workgroup, as a tank's baffle is (the same limit, [`GpuError::BaffleTooLarge`]),
//! and its particles must share one volume and mass, as a baffle's do. Each dispatch is one
//! "acoustic step" of one sub-step to the shader: its own slot of the step table carries the
//! body acceleration, and the base table is zero.

use std::sync::Arc;

use crate::gpu::baffle::GpuBaffle;
use crate::gpu::batch::{
    entry_bind_group, read_buffer, storage_buffer, tank_slot_stride, GpuRuntime,
};
use crate::gpu::layout::{GpuParams, GpuTankParams};
use crate::gpu::limits::baffle_too_large;
use crate::gpu::pipelines::{WgEntry, TANK_PARAMS_BINDING};
use crate::gpu::shaders::solid_workgroup_size;
use crate::gpu::GpuError;
use crate::math::Vec2;
use crate::solid::passes::solid_reference::SOLID_NEIGHBOR_CAPACITY;
use crate::solid::Solid;

/// Sub-steps (dispatches) per submission at most.
pub const SUB_STEPS_PER_SUBMISSION: usize = 512;

/// After how many of `n` sub-steps a solid alone is sampled: every `every`-th and the last
/// (ascending, counted from 1). Both backends' loops and their callers use this one rule.
pub fn sample_points(n: usize, every: usize) -> impl Iterator<Item = usize> {
    let every = every.max(1);
    (1..=n).filter(move |&k| k % every == 0 || k == n)
}

/// A solid alone on the device.
#[derive(Debug)]
pub struct GpuDrySolid {
    runtime: Arc<GpuRuntime>,
    baffle: GpuBaffle,
    /// The constants (`solid_sub_steps`: the sub-steps of one dispatch) and their buffer.
    params: GpuParams,
    uniform: wgpu::Buffer,
    tank_table: wgpu::Buffer,
    /// Watched displacements of one submission, copied after their sub-steps.
    trace: wgpu::Buffer,
    entry: Arc<WgEntry>,
    bind_group: wgpu::BindGroup,
    stride: usize,
}

impl GpuDrySolid {
    /// `solid` (its reference configuration and its state now) on the device, to be advanced by
    /// sub-steps of `dt` (s).
    pub fn new(runtime: Arc<GpuRuntime>, solid: &Solid, dt: f32) -> Result<Self, GpuError> {
        let r = &solid.reference;
        let uniform =
            r.volume0.iter().all(|&v| v == r.volume0[0]) && r.mass.iter().all(|&m| m == r.mass[0]);
        if solid.is_empty() || !uniform {
            return Err(GpuError::Batch(
                "the device runs a solid of particles that share one volume and mass".into(),
            ));
        }
        let device = &runtime.ctx.device;
        let limits = device.limits();
        let size = solid_workgroup_size(solid.len(), &limits)
            .ok_or_else(|| baffle_too_large(solid.len(), &limits))?;
        let entry = runtime.passes.solid_sub_cycle(device, size)?;
        let baffle = GpuBaffle::dry(device, solid, SUB_STEPS_PER_SUBMISSION, dt);
        let params = GpuParams {
            n_tanks: 1,
            acoustic_steps: SUB_STEPS_PER_SUBMISSION as u32,
            acoustic_dt: dt,
            solid_capacity: SOLID_NEIGHBOR_CAPACITY as u32,
            ..bytemuck::Zeroable::zeroed()
        }
        .with_solid(solid, 1, dt);
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("dry_params"),
            size: std::mem::size_of::<GpuParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let stride = tank_slot_stride(1);
        let tank_table =
            storage_buffer(device, "dry_tank_table", (SUB_STEPS_PER_SUBMISSION * stride) as u64);
        let trace = storage_buffer(device, "dry_trace", 8);
        let slot = wgpu::BufferBinding {
            buffer: &tank_table,
            offset: 0,
            size: wgpu::BufferSize::new(std::mem::size_of::<GpuTankParams>() as u64),
        };
        let buffers = baffle.bindings();
        let bind_group = entry_bind_group(device, "dry_solid_sub_cycle", &entry, |k| match k {
            0 => Some(uniform.as_entire_binding()),
            TANK_PARAMS_BINDING => Some(wgpu::BindingResource::Buffer(slot.clone())),
            _ => buffers.iter().find(|(b, _)| *b == k).map(|(_, b)| b.as_entire_binding()),
        });
        let queue = &runtime.ctx.queue;
        queue.write_buffer(&uniform, 0, bytemuck::bytes_of(&params));
        baffle.write_solid_reference(queue, &solid.reference);
        baffle.write_body(queue, &solid.body);
        Ok(Self { runtime, baffle, params, uniform, tank_table, trace, entry, bind_group, stride })
    }

    /// One sub-step per element of `acc`, each with the free particles accelerated by it
    /// (m/s²) besides the elastic and damping force. Returns the displacements u of the
    /// particles `watch` after every `every`-th sub-step and after the last, sample by sample
    /// (`watch.len()` per sample).
    ///
    /// The sub-steps between two samples are one dispatch where they share one acceleration
    /// (and are at most [`SUB_STEPS_PER_SUBMISSION`]): the shader's loop over an acoustic
    /// step's sub-steps, as in a coupled tank. Otherwise each is its own dispatch.
    pub fn advance(
        &mut self,
        acc: &[Vec2],
        watch: &[usize],
        every: usize,
    ) -> Result<Vec<Vec2>, GpuError> {
        // Submissions of dispatches of `group` sub-steps each: (group, [(acc, sample after)]).
        let mut plan: Vec<(usize, Vec<(Vec2, bool)>)> = Vec::new();
        let mut push = |group: usize, dispatch: (Vec2, bool)| match plan.last_mut() {
            Some((g, list))
                if *g == group && (list.len() + 1) * group <= SUB_STEPS_PER_SUBMISSION =>
            {
                list.push(dispatch)
            }
            _ => plan.push((group, vec![dispatch])),
        };
        let mut start = 0;
        for end in sample_points(acc.len(), every) {
            let segment = &acc[start..end];
            if segment.len() <= SUB_STEPS_PER_SUBMISSION && segment.iter().all(|a| *a == segment[0])
            {
                push(segment.len(), (segment[0], true));
            } else {
                for (k, &a) in segment.iter().enumerate() {
                    push(1, (a, k + 1 == segment.len()));
                }
            }
            start = end;
        }
        let mut out = Vec::new();
        for (group, dispatches) in &plan {
            out.extend(self.submit(*group, dispatches, watch)?);
        }
        Ok(out)
    }

    /// One submission of `dispatches.len()` dispatches of `group` sub-steps each, with their
    /// accelerations, the watched displacements copied after those marked and read back.
    fn submit(
        &mut self,
        group: usize,
        dispatches: &[(Vec2, bool)],
        watch: &[usize],
    ) -> Result<Vec<Vec2>, GpuError> {
        let ctx = &self.runtime.ctx;
        let samples = dispatches.iter().filter(|d| d.1).count();
        let trace_bytes = (samples * watch.len() * 8) as u64;
        if trace_bytes > self.trace.size() {
            self.trace = storage_buffer(&ctx.device, "dry_trace", trace_bytes);
        }
        let mut table = vec![0u8; dispatches.len() * self.stride];
        for (k, (a, _)) in dispatches.iter().enumerate() {
            let row = GpuTankParams { body_acceleration: [a.x, a.y], ..Default::default() };
            table[k * self.stride..][..32].copy_from_slice(bytemuck::bytes_of(&row));
        }
        if self.params.solid_sub_steps != group as u32 {
            self.params.solid_sub_steps = group as u32;
            ctx.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&self.params));
        }
        ctx.queue.write_buffer(&self.tank_table, 0, &table);
        ctx.queue.write_buffer(&self.baffle.actuator.clock, 0, bytemuck::bytes_of(&0u32));
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        let mut traced = 0u64;
        for (k, (_, sample)) in dispatches.iter().enumerate() {
            {
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("dry_solid_sub_cycle"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.entry.pipeline);
                pass.set_bind_group(0, &self.bind_group, &[(k * self.stride) as u32]);
                pass.dispatch_workgroups(1, 1, 1);
            }
            if *sample {
                for &i in watch {
                    let u = &self.baffle.state.displacement;
                    encoder.copy_buffer_to_buffer(u, (i * 8) as u64, &self.trace, traced, 8);
                    traced += 8;
                }
            }
        }
        ctx.queue.submit([encoder.finish()]);
        if traced == 0 {
            return Ok(Vec::new());
        }
        let words: Vec<f32> = read_buffer(ctx, &self.trace, traced)?;
        Ok(words.chunks(2).map(|c| Vec2::new(c[0], c[1])).collect())
    }

    /// Copies the device's state of the body into `solid` (the body this one was made from):
    /// u, v, H, Ḟ and v̄, with the positions and F that follow from them.
    pub fn store_into(&self, solid: &mut Solid) -> Result<(), GpuError> {
        let ctx = &self.runtime.ctx;
        let read = |b: &wgpu::Buffer| read_buffer::<f32>(ctx, b, b.size());
        let state = self.baffle.read_state(&read)?.remove(0);
        let body = &mut solid.body;
        body.displacement = state.displacement;
        body.displacement_gradient = state.displacement_gradient;
        body.refresh(&solid.reference.pos0);
        body.vel = state.vel;
        body.deformation_rate = state.deformation_rate;
        body.vel_ave = state.vel_ave;
        Ok(())
    }
}
