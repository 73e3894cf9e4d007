//! `WgPasses`: the compiled shaders and their compute pipelines (no data).
//!
//! `shaders/common.wgsl` declares every buffer of a batch (binding 0 the batch constants, the
//! others storage buffers), more than an adapter lets one stage bind (lavapipe: 32). Each entry
//! point therefore gets its own bind group layout with only the bindings it uses, found by naga's
//! analysis of the module, and a batch builds one bind group per entry point from its buffer
//! table (`GpuBatch::bind_groups`). A buffer that no entry point of a file writes is declared
//! read-only in that file's module and its layouts ([`with_read_only_bindings`]), so a driver may
//! read it through its read-only caches.

use std::collections::{BTreeSet, HashMap};

use std::sync::{Arc, Mutex};

use crate::gpu::shaders::{all_files, pass_file_named, solid_module_source};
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
    /// The solid sub-cycle by workgroup size (a batch's baffle sizes it).
    solid_sub_cycles: Mutex<HashMap<u32, Arc<WgEntry>>>,
}

/// A group-0 binding an entry point uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UsedBinding {
    pub binding: u32,
    /// The uniform block (binding 0); otherwise a storage buffer.
    pub uniform: bool,
    /// Whether the entry point writes it (atomics count as written: WGSL declares them
    /// `read_write` whatever the access).
    pub written: bool,
}

/// The group-0 bindings each entry point of `source` uses (by entry-point name), ascending.
pub fn used_bindings(source: &str) -> Result<HashMap<String, Vec<UsedBinding>>, String> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| e.emit_to_string(source))?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| e.emit_to_string(source))?;
    let is_atomic = |ty: naga::Handle<naga::Type>| match module.types[ty].inner {
        naga::TypeInner::Array { base, .. } => {
            matches!(module.types[base].inner, naga::TypeInner::Atomic(_))
        }
        naga::TypeInner::Atomic(_) => true,
        _ => false,
    };
    let mut out = HashMap::new();
    for (index, ep) in module.entry_points.iter().enumerate() {
        let fi = info.get_entry_point(index);
        let mut used: Vec<UsedBinding> = module
            .global_variables
            .iter()
            .filter(|(handle, _)| !fi[*handle].is_empty())
            .filter_map(|(handle, var)| {
                let rb = var.binding.as_ref()?;
                (rb.group == 0).then_some(UsedBinding {
                    binding: rb.binding,
                    uniform: matches!(var.space, naga::AddressSpace::Uniform),
                    written: fi[handle].contains(naga::valid::GlobalUse::WRITE)
                        || is_atomic(var.ty),
                })
            })
            .collect();
        used.sort_unstable_by_key(|u| u.binding);
        out.insert(ep.name.clone(), used);
    }
    Ok(out)
}

/// `source` with every storage binding that no entry point of it writes declared
/// `var<storage, read>` (the prelude declares them all `read_write`), and the bindings left
/// `read_write`. A module's entry points share its declarations, so a binding is read-only for
/// all of a file's entry points or for none.
pub fn with_read_only_bindings(
    source: &str,
    uses: &HashMap<String, Vec<UsedBinding>>,
) -> (String, BTreeSet<u32>) {
    let written: BTreeSet<u32> =
        uses.values().flatten().filter(|u| u.written).map(|u| u.binding).collect();
    let declared = source
        .lines()
        .map(|line| {
            let binding = line
                .strip_prefix("@group(0) @binding(")
                .and_then(|rest| rest.split(')').next())
                .and_then(|b| b.parse::<u32>().ok());
            match binding {
                Some(b) if !written.contains(&b) => {
                    line.replacen("var<storage, read_write>", "var<storage, read>", 1)
                }
                _ => line.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    (declared, written)
}

/// Compiles one module (`source`, the prelude and a file; `path` names it in errors) and the
/// pipelines of `entry_points`.
fn compile_module(
    device: &wgpu::Device,
    path: &'static str,
    label: &'static str,
    module_source: &str,
    entry_points: &[&'static str],
) -> Result<HashMap<&'static str, WgEntry>, GpuError> {
    let mut entries = HashMap::new();
    let uses =
        used_bindings(module_source).map_err(|message| GpuError::Shader { file: path, message })?;
    let (source, written) = with_read_only_bindings(module_source, &uses);
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    for &entry in entry_points {
        let used = uses.get(entry).cloned().unwrap_or_default();
        let layout_entries: Vec<wgpu::BindGroupLayoutEntry> = used
            .iter()
            .map(|&UsedBinding { binding, uniform, .. }| wgpu::BindGroupLayoutEntry {
                binding,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: if uniform {
                        wgpu::BufferBindingType::Uniform
                    } else {
                        wgpu::BufferBindingType::Storage { read_only: !written.contains(&binding) }
                    },
                    // The tank parameters: one step slot of the step table per advection
                    // step, chosen by offset when the bind group is set.
                    has_dynamic_offset: binding == TANK_PARAMS_BINDING,
                    min_binding_size: None,
                },
                count: None,
            })
            .collect();
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
        let bindings = used.iter().map(|u| u.binding).collect();
        entries.insert(entry, WgEntry { pipeline, bind_group_layout, bindings });
    }
    if let Some(err) = pollster::block_on(scope.pop()) {
        return Err(GpuError::Shader { file: path, message: err.to_string() });
    }
    Ok(entries)
}

impl WgPasses {
    /// Compiles every WGSL file; a validation error names the file.
    pub fn new(device: &wgpu::Device) -> Result<Self, GpuError> {
        let mut entries = HashMap::new();
        for file in all_files() {
            let source = file.module_source();
            entries.extend(compile_module(
                device,
                file.path,
                file.name,
                &source,
                file.entry_points,
            )?);
        }
        Ok(Self { entries, solid_sub_cycles: Mutex::new(HashMap::new()) })
    }

    /// The solid sub-cycle compiled with a workgroup of `size` threads (one per baffle particle,
    /// `gpu::shaders::solid_workgroup_size`), compiled on first use and kept.
    pub fn solid_sub_cycle(
        &self,
        device: &wgpu::Device,
        size: u32,
    ) -> Result<Arc<WgEntry>, GpuError> {
        let mut cache = self.solid_sub_cycles.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(entry) = cache.get(&size) {
            return Ok(entry.clone());
        }
        let file = pass_file_named("solid_sub_cycle");
        let source = solid_module_source(size);
        let mut compiled =
            compile_module(device, file.path, file.name, &source, &["solid_sub_cycle"])?;
        let entry =
            Arc::new(compiled.remove("solid_sub_cycle").expect("the entry point was compiled"));
        cache.insert(size, entry.clone());
        Ok(entry)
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
