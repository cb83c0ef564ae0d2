//! Choosing an adapter and opening the device on it: the limits the step asks for, how its shader
//! reaches the driver, where it reads its lookups, how it senses.

use super::faults;
use super::pack::lookup_tables;
use super::shader::{storage_buffers, uniform_buffers, ShaderPath, UNIFORM_BLOCKS, WORKGROUP};
use super::{GpuBackend, LookupMemory, SenseLayout};
use crate::layout::WgslHeader;
use anyhow::{bail, Context, Result};
use std::sync::{Arc, Mutex};
use wgpu::util::DeviceExt;

/// The adapters wgpu offers (hardware ones only unless `allow_software`), best first: a hardware GPU
/// (discrete before integrated) before a software one (lavapipe, llvmpipe, SwiftShader), and at the
/// same rank Vulkan, Metal and DirectX before OpenGL (through which wgpu offers less). `WGPU_BACKEND`
/// (vulkan, gl, …) narrows the search.
fn ranked_adapters(allow_software: bool) -> Vec<wgpu::Adapter> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let mut adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    adapters.retain(|a| allow_software || a.get_info().device_type != wgpu::DeviceType::Cpu);
    adapters.sort_by_key(|a| (rank(a.get_info().device_type), a.get_info().backend == wgpu::Backend::Gl));
    adapters
}

/// Whether a device with `limits` can run the step (in the storage lookup layout, which is also the
/// fallback for large worlds): its storage and uniform buffers per stage, and its workgroups.
fn step_fits(limits: &wgpu::Limits) -> Result<()> {
    let needs = [
        (
            "storage buffers per shader stage",
            limits.max_storage_buffers_per_shader_stage,
            storage_buffers(LookupMemory::Storage),
        ),
        (
            "uniform buffers per shader stage",
            limits.max_uniform_buffers_per_shader_stage,
            uniform_buffers(LookupMemory::Uniform),
        ),
        ("invocations per workgroup", limits.max_compute_invocations_per_workgroup, WORKGROUP),
        ("workgroup size", limits.max_compute_workgroup_size_x, WORKGROUP),
    ];
    for (what, has, needs) in needs {
        if has < needs {
            bail!("it allows {has} {what}; the step needs {needs}");
        }
    }
    Ok(())
}

fn rank(t: wgpu::DeviceType) -> u32 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

impl GpuBackend {
    /// Open the best adapter (the first of `ranked_adapters`): a hardware GPU if there is one, a software
    /// one only when `allow_software`.
    pub fn new(allow_software: bool) -> Result<GpuBackend> {
        let adapter = ranked_adapters(allow_software).into_iter().next().with_context(|| {
            if allow_software {
                "no GPU adapter found (install a Vulkan driver; on a machine without a GPU, Mesa's lavapipe: apt-get install mesa-vulkan-drivers libvulkan1)".to_string()
            } else {
                "no hardware GPU adapter found".to_string()
            }
        })?;
        GpuBackend::open(adapter)
    }

    /// Every adapter wgpu offers here, software ones included, in the order [`GpuBackend::new`] ranks
    /// them: its description, and the backend opened on it or why it could not be.
    pub fn open_each() -> Vec<(String, Result<GpuBackend>)> {
        ranked_adapters(true)
            .into_iter()
            .map(|a| {
                let i = a.get_info();
                (format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type), GpuBackend::open(a))
            })
            .collect()
    }

    fn open(adapter: wgpu::Adapter) -> Result<GpuBackend> {
        let info = adapter.get_info();
        // WebGPU's default limits and nothing more (the adapter's own where it offers less of one the
        // step does not need), so that what runs here runs on any conformant adapter; bigger batches
        // are split to fit (`split`)
        let limits = wgpu::Limits::default().or_worse_values_from(&adapter.limits());
        step_fits(&limits).with_context(|| format!("the GPU {} cannot run the step", info.name))?;
        // Vulkan drivers take the step as the SPIR-V written here (shader::ShaderPath), where wgpu lets
        // them: a feature every Vulkan adapter of wgpu's offers, asked for only there
        let spirv = wgpu::Features::PASSTHROUGH_SHADERS;
        let can_spirv = info.backend == wgpu::Backend::Vulkan && adapter.features().contains(spirv);
        let shader_path = match std::env::var("CTF_GPU_SHADER").as_deref() {
            Ok("wgsl") => ShaderPath::Wgsl,
            Ok("spirv") if can_spirv => ShaderPath::Spirv,
            Ok("spirv") => {
                bail!("CTF_GPU_SHADER=spirv: the GPU {} ({:?}) does not take SPIR-V as it is", info.name, info.backend)
            }
            Ok(other) => bail!("CTF_GPU_SHADER={other:?}: expected spirv or wgsl"),
            Err(_) if can_spirv => ShaderPath::Spirv,
            Err(_) => ShaderPath::Wgsl,
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("ctf-evo"),
            required_features: if can_spirv { spirv } else { wgpu::Features::empty() },
            required_limits: limits.clone(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .with_context(|| format!("cannot open the GPU {} ({:?})", info.name, info.backend))?;
        let lookups = match std::env::var("CTF_GPU_LOOKUP").as_deref() {
            Ok("storage") => LookupMemory::Storage,
            Ok("uniform") => LookupMemory::Uniform,
            Ok(other) => bail!("CTF_GPU_LOOKUP={other:?}: expected storage or uniform"),
            Err(_) if info.device_type == wgpu::DeviceType::Cpu => LookupMemory::Uniform,
            Err(_) => LookupMemory::Storage,
        };
        // both uniform buffers are 64 KiB at most (the tables 32 KiB)
        let lookups = if limits.max_uniform_buffer_binding_size < (UNIFORM_BLOCKS * 4) as u64 {
            LookupMemory::Storage
        } else {
            lookups
        };
        let lost = Arc::new(Mutex::new(None));
        let flag = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            *flag.lock().unwrap_or_else(|p| p.into_inner()) = Some(format!("{reason:?}: {message}"));
        });
        let all = lookup_tables();
        let tables = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("tables"),
            contents: bytemuck::cast_slice(&all),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::STORAGE,
        });
        let turns = (info.backend == wgpu::Backend::Gl).then(Default::default);
        let backend = GpuBackend {
            device,
            queue,
            pipes: Default::default(),
            shader_path,
            takes_spirv: can_spirv,
            lookups,
            uniform_blocks: UNIFORM_BLOCKS,
            layout_of_sensing: SenseLayout::Robot,
            header: WgslHeader::default(),
            lost,
            info,
            limits,
            tables,
            invalid_dispatch: false,
            turns,
        };
        let backend = match std::env::var("CTF_GPU_SENSE").as_deref() {
            Ok("sector") => backend.with_sense_layout(SenseLayout::Sector),
            Ok("robot") | Err(_) => backend,
            Ok(other) => bail!("CTF_GPU_SENSE={other:?}: expected robot or sector"),
        };
        faults::from_env(backend)
    }

    /// Adapter name and graphics backend, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu), lookups
    /// in uniform buffers", and the layouts where they are not the hardware default.
    pub fn adapter(&self) -> String {
        let lookups = if self.lookups == LookupMemory::Uniform { ", lookups in uniform buffers" } else { "" };
        let layout = if self.layout_of_sensing == SenseLayout::Sector { ", sensing per sector" } else { "" };
        let wgsl = self.shader_path == ShaderPath::Wgsl && self.info.backend == wgpu::Backend::Vulkan;
        let layout = if wgsl { format!("{layout}, WGSL compiled by wgpu") } else { layout.to_string() };
        // the driver's version too (e.g. "Mesa 22.3.6"): throughput on the same adapter depends on it
        let driver: Vec<&str> =
            [self.info.driver.as_str(), self.info.driver_info.as_str()].into_iter().filter(|s| !s.is_empty()).collect();
        let driver = if driver.is_empty() { String::new() } else { format!(", {}", driver.join(" ")) };
        format!("{} ({:?}, {:?}{driver}){lookups}{layout}", self.info.name, self.info.backend, self.info.device_type)
    }

    /// Whether the adapter is a software one (lavapipe, llvmpipe): its device memory is this process's
    /// own memory.
    pub fn is_software(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }
}
