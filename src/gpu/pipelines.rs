//! `WgPasses`: the compiled shaders and their compute pipelines (no data).
//!
//! `shaders/common.wgsl` declares every buffer of a batch (binding 0 the batch constants, the
//! others storage buffers), more than an adapter lets one stage bind (lavapipe: 32). Each entry
//! point therefore gets its own bind group layout with only the bindings it uses, found by naga's
//! analysis of the module, and a batch builds one bind group per entry point from its buffer
//! table (`GpuBatch::bind_groups`).

use std::collections::HashMap;

use crate::gpu::shaders::all_files;
use crate::gpu::GpuError;

/// Highest binding index of `shaders/common.wgsl`.
pub const LAST_BINDING: u32 = 66;

/// The binding of the per-tank parameters (`tanks` in `shaders/common.wgsl`), bound with a
/// dynamic offset into the step table.
pub const TANK_PARAMS_BINDING: u32 = 1;

/// One entry point: its pipeline, its bind group layout and the bindings in it.
#[derive(Debug)]
pub struct WgEntry {
    pub pipeline: wgpu::ComputePipeline,
    pub bind_group_layout: wgpu::BindGroupLayout,
    /// Binding indices of group 0 the entry point uses, ascending.
    pub bindings: Vec<u32>,
}

impl WgEntry {
    /// Whether the entry point reads the tank parameters (and so takes a dynamic offset).
    pub fn reads_tank_params(&self) -> bool {
        self.bindings.contains(&TANK_PARAMS_BINDING)
    }
}

/// Every pipeline of the GPU path, by entry-point name.
#[derive(Debug)]
pub struct WgPasses {
    entries: HashMap<&'static str, WgEntry>,
}

/// The group-0 bindings each entry point of `source` uses (by entry-point name), with whether
/// each is the uniform buffer.
pub fn used_bindings(source: &str) -> Result<HashMap<String, Vec<(u32, bool)>>, String> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| e.emit_to_string(source))?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| e.emit_to_string(source))?;
    let mut out = HashMap::new();
    for (index, ep) in module.entry_points.iter().enumerate() {
        let fi = info.get_entry_point(index);
        let mut used: Vec<(u32, bool)> = module
            .global_variables
            .iter()
            .filter(|(handle, _)| !fi[*handle].is_empty())
            .filter_map(|(_, var)| {
                let rb = var.binding.as_ref()?;
                (rb.group == 0)
                    .then_some((rb.binding, matches!(var.space, naga::AddressSpace::Uniform)))
            })
            .collect();
        used.sort_unstable();
        out.insert(ep.name.clone(), used);
    }
    Ok(out)
}

impl WgPasses {
    /// Compiles every WGSL file; a validation error names the file.
    pub fn new(device: &wgpu::Device) -> Result<Self, GpuError> {
        let mut entries = HashMap::new();
        for file in all_files() {
            let source = file.module_source();
            let uses = used_bindings(&source)
                .map_err(|message| GpuError::Shader { file: file.path, message })?;
            let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(file.name),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
            for &entry in file.entry_points {
                let used = uses.get(entry).cloned().unwrap_or_default();
                let layout_entries: Vec<wgpu::BindGroupLayoutEntry> = used
                    .iter()
                    .map(|&(binding, uniform)| wgpu::BindGroupLayoutEntry {
                        binding,
                        visibility: wgpu::ShaderStages::COMPUTE,
                        ty: wgpu::BindingType::Buffer {
                            ty: if uniform {
                                wgpu::BufferBindingType::Uniform
                            } else {
                                wgpu::BufferBindingType::Storage { read_only: false }
                            },
                            // The tank parameters: one step slot of the step table per
                            // advection step, chosen by offset when the bind group is set.
                            has_dynamic_offset: binding == TANK_PARAMS_BINDING,
                            min_binding_size: None,
                        },
                        count: None,
                    })
                    .collect();
                let bind_group_layout =
                    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                        label: Some(entry),
                        entries: &layout_entries,
                    });
                let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some(entry),
                    bind_group_layouts: &[Some(&bind_group_layout)],
                    immediate_size: 0,
                });
                let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: Some(&layout),
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                });
                let bindings = used.iter().map(|&(b, _)| b).collect();
                entries.insert(entry, WgEntry { pipeline, bind_group_layout, bindings });
            }
            if let Some(err) = pollster::block_on(scope.pop()) {
                return Err(GpuError::Shader { file: file.path, message: err.to_string() });
            }
        }
        Ok(Self { entries })
    }

    /// An entry point's pipeline and layout.
    pub fn entry(&self, entry: &str) -> &WgEntry {
        self.entries
            .get(entry)
            .unwrap_or_else(|| panic!("no entry point {entry} in shaders/ (see gpu::shaders)"))
    }

    /// Every entry point, by name.
    pub fn entries(&self) -> impl Iterator<Item = (&'static str, &WgEntry)> {
        self.entries.iter().map(|(k, v)| (*k, v))
    }
}
