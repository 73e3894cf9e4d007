//! `WgPasses`: the compiled shaders and their compute pipelines (no data). One bind group layout
//! serves every pipeline: binding 0 the batch constants, bindings 1..=32 the storage buffers
//! declared in `shaders/common.wgsl`.

use std::collections::HashMap;

use crate::gpu::shaders::all_files;
use crate::gpu::GpuError;

/// Highest binding index of `shaders/common.wgsl`.
pub const LAST_BINDING: u32 = 32;

/// Every pipeline of the GPU path, by entry-point name.
#[derive(Debug)]
pub struct WgPasses {
    pub bind_group_layout: wgpu::BindGroupLayout,
    pipelines: HashMap<&'static str, wgpu::ComputePipeline>,
}

impl WgPasses {
    /// Compiles every WGSL file; a validation error names the file.
    pub fn new(device: &wgpu::Device) -> Result<Self, GpuError> {
        let mut entries = vec![wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }];
        entries.extend((1..=LAST_BINDING).map(|binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: false },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }));
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("slosh batch"),
            entries: &entries,
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("slosh batch"),
            bind_group_layouts: &[Some(&bind_group_layout)],
            immediate_size: 0,
        });
        let mut pipelines = HashMap::new();
        for file in all_files() {
            let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
            let source = file.module_source();
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(file.name),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
            for &entry in file.entry_points {
                let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: Some(&layout),
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                });
                pipelines.insert(entry, pipeline);
            }
            if let Some(err) = pollster::block_on(scope.pop()) {
                return Err(GpuError::Shader { file: file.path, message: err.to_string() });
            }
        }
        Ok(Self { bind_group_layout, pipelines })
    }

    /// The pipeline of an entry point.
    pub fn pipeline(&self, entry: &str) -> &wgpu::ComputePipeline {
        self.pipelines
            .get(entry)
            .unwrap_or_else(|| panic!("no entry point {entry} in shaders/ (see gpu::shaders)"))
    }
}
