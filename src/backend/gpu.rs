//! The GPU backend: the WGSL shaders in `shaders/` step the very arrays of a [`Batch`] on any wgpu
//! adapter with the integer formats and tables of the CPU reference, so the results are identical bit
//! for bit (tests/gpu.rs holds it to the CPU, step by step and game by game). Each step is two
//! dispatches, `think` (one invocation per robot: sense, controller, proposed move) and `resolve` (one per
//! game: the rules), with a `sense_sectors` pass before them in the per-sector layout; the state stays on
//! the device for all the steps of a call, and at the end only the 32-byte outcome records are read back
//! (`play_outcomes`) or, where the caller needs it, the whole state (`play_steps`). The step is compiled
//! for each batch shape (team size and rays, `specialise`) when a batch of that shape first comes.

use super::Backend;
use crate::fixed::tables;
use crate::game::{Batch, Outcome, RUNNING};
use crate::layout::Dispatch;
use anyhow::{bail, Context, Result};
use std::sync::{Arc, Mutex};
use wgpu::util::DeviceExt;

/// The shader: the files of `shaders/` in dependency order (WGSL has no includes).
pub const SHADER_FILES: [(&str, &str); 7] = [
    ("layout.wgsl", include_str!("../../shaders/layout.wgsl")),
    ("fixed.wgsl", include_str!("../../shaders/fixed.wgsl")),
    ("sense.wgsl", include_str!("../../shaders/sense.wgsl")),
    ("net.wgsl", include_str!("../../shaders/net.wgsl")),
    ("control.wgsl", include_str!("../../shaders/control.wgsl")),
    ("game.wgsl", include_str!("../../shaders/game.wgsl")),
    ("step.wgsl", include_str!("../../shaders/step.wgsl")),
];

/// The two ways of binding the read-only lookups (cells, binding 2; tables, binding 10), see [`LookupMemory`].
pub const LOOKUP_STORAGE: (&str, &str) = ("lookup_storage.wgsl", include_str!("../../shaders/lookup_storage.wgsl"));
pub const LOOKUP_UNIFORM: (&str, &str) = ("lookup_uniform.wgsl", include_str!("../../shaders/lookup_uniform.wgsl"));
/// Cell blocks ([`cell_blocks`]) the uniform buffer of lookup_uniform.wgsl holds: 4096 elements of 16
/// bytes, four words each (the eight worlds of a run, 24 × 18 cells, take 15,200).
pub const UNIFORM_BLOCKS: usize = 4096 * 4;

/// Steps per queue submission.
const STEPS_PER_SUBMIT: u32 = 50;
const WORKGROUP: u32 = 64;

/// What the step is compiled for besides the lookups: sensing is unrolled over the batch's circle
/// slots (2k + 1 for teams of k) and its rays (shaders/sense.wgsl, [`specialise`]), and `think`
/// holds only the sensing of its layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Shape {
    team_size: u32,
    n_rays: u32,
    rays_per_sector: u32,
    sensing: SenseLayout,
}

impl Shape {
    fn of(p: &crate::game::StepParams, sensing: SenseLayout) -> Shape {
        Shape { team_size: p.team_size, n_rays: p.n_rays, rays_per_sector: p.rays_per_sector, sensing }
    }
}

/// The shader source for `shape`: its constants first (with SLOT_CLASS, each circle slot's reading
/// class, for the per-sector layout's loop over the slots), then `source` with each line
/// `//@each slot LINE` repeated for every circle slot (`$q` the slot, `$class` its reading class) and
/// each `//@each group LINE` for every group of four rays (`$i` its first ray). Unrolled, every index
/// into the private arrays of `sense` is a constant: on llvmpipe an array indexed at run time is memory
/// read and written one SIMD lane at a time, on a GPU local memory (docs/PERFORMANCE.md).
fn specialise(source: &str, shape: Shape) -> String {
    let k = shape.team_size;
    // the slots of shaders/sense.wgsl `seen_slot`: k - 1 teammates, k opponents, own goal, opponent goal
    let class = |q: u32| match q {
        q if q + 1 < k => crate::sense::TEAMMATE,
        q if q + 1 < 2 * k => crate::sense::OPPONENT,
        q if q + 1 == 2 * k => crate::sense::OWN_GOAL,
        _ => crate::sense::OPPONENT_GOAL,
    };
    let classes: Vec<String> = (0..2 * k + 1).map(|q| format!("{}u", class(q))).collect();
    let mut out = format!(
        "const TEAM_SIZE: u32 = {k}u;\nconst N_RAYS: u32 = {}u;\nconst RAYS_PER_SECTOR: u32 = {}u;\nconst SECTOR_LAYOUT: bool = {};\nconst SLOT_CLASS = array<u32, {}>({});\n",
        shape.n_rays,
        shape.rays_per_sector,
        shape.sensing == SenseLayout::Sector,
        classes.len(),
        classes.join(", ")
    ) + &crate::layout::wgsl_constants();
    for line in source.lines() {
        let body = line.trim_start();
        if let Some(rest) = body.strip_prefix("//@each slot ") {
            let indent = &line[..line.len() - body.len()];
            for q in 0..2 * k + 1 {
                out += &format!(
                    "{indent}{}\n",
                    rest.replace("$q", &q.to_string()).replace("$class", &class(q).to_string())
                );
            }
        } else if let Some(rest) = body.strip_prefix("//@each group ") {
            let indent = &line[..line.len() - body.len()];
            for i in (0..shape.n_rays).step_by(4) {
                out += &format!("{indent}{}\n", rest.replace("$i", &i.to_string()));
            }
        } else {
            out += line;
            out.push('\n');
        }
    }
    out
}

/// One entry of the compiled steps: empty until the first batch of its key compiles it.
type StepSlot = Arc<Mutex<Option<Arc<Pipelines>>>>;

/// The compiled step for one way of binding the lookups (cells and tables) and one shape.
struct Pipelines {
    layout: wgpu::BindGroupLayout,
    think: wgpu::ComputePipeline,
    resolve: wgpu::ComputePipeline,
    summarize: wgpu::ComputePipeline,
    /// The per-sector layout's sensing pass (only that layout's step has one: a hardware driver
    /// compiles each pipeline when it is created).
    sense_sectors: Option<wgpu::ComputePipeline>,
}

/// A clone shares the device and the compiled steps (and loses the device with the original).
#[derive(Clone)]
pub struct GpuBackend {
    device: wgpu::Device,
    queue: wgpu::Queue,
    /// The step compiled for each binding of the lookups and shape met so far (compiled when first
    /// needed: an unrolled step takes a second or two on llvmpipe). Batches whose cells do not fit the
    /// uniform buffer use the storage variant.
    pipes: Arc<Mutex<std::collections::HashMap<(LookupMemory, Shape), StepSlot>>>,
    lookups: LookupMemory,
    /// Cell blocks at most in the uniform buffer (UNIFORM_BLOCKS; less in tests of the fallback).
    uniform_blocks: usize,
    layout_of_sensing: SenseLayout,
    /// Set by the device-lost callback: why the device was lost.
    lost: Arc<Mutex<Option<String>>>,
    info: wgpu::AdapterInfo,
    limits: wgpu::Limits,
    tables: wgpu::Buffer,
    /// Record one dispatch beyond the device's workgroup limit in every call (tests of fault handling).
    invalid_dispatch: bool,
}

/// How the step senses: in `think`, one invocation per robot (the default), or in a pass of its own
/// with one invocation per (robot, sector) (`CTF_GPU_SENSE=sector`). Both give the same readings (the
/// conformance suite runs both); which is faster depends on the device.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SenseLayout {
    Robot,
    Sector,
}

/// Where the shaders read the read-only lookups, the worlds' cell blocks (binding 2, [`cell_blocks`]) and
/// the trig and squash tables (binding 10). `Storage`: storage buffers, for hardware GPUs (lanes reading
/// different addresses of a uniform buffer wait for each other on many of them). `Uniform`: uniform
/// buffers of 64 KiB, for software adapters: on llvmpipe a storage load is a loop over the SIMD lanes and
/// a uniform load one gather (docs/PERFORMANCE.md). A batch with more than
/// [`UNIFORM_BLOCKS`] cell blocks falls back to `Storage`. The default follows the adapter;
/// `CTF_GPU_LOOKUP=storage|uniform` chooses. Both give the same results (tests/gpu.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LookupMemory {
    Storage,
    Uniform,
}

/// The bindings of shaders/layout.wgsl: 0–9 the batch arrays (0 the parameters, a uniform buffer, 2 the
/// cells, 3 games, 4 robots, 8 activations written, 9 the ray offsets, a uniform buffer), 10 the tables,
/// 11 the dispatch sizes (a uniform buffer), 12 the proposed moves, 13 the outcome records, 14 the
/// readings of the per-sector layout; 2 and 10 are uniform buffers in the uniform lookup layout,
/// storage buffers otherwise.
fn layout_entries(lookups: LookupMemory) -> Vec<wgpu::BindGroupLayoutEntry> {
    (0..15u32)
        .map(|b| wgpu::BindGroupLayoutEntry {
            binding: b,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: if matches!(b, 0 | 9 | 11) || (matches!(b, 2 | 10) && lookups == LookupMemory::Uniform) {
                wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                }
            } else {
                wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only: !matches!(b, 3 | 4 | 8 | 12 | 13 | 14) },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                }
            },
            count: None,
        })
        .collect()
}

/// Compile the step with the lookups bound as `lookups` says, for batches of `shape`.
fn build(device: &wgpu::Device, info: &wgpu::AdapterInfo, lookups: LookupMemory, shape: Shape) -> Result<Pipelines> {
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let lookup_file = if lookups == LookupMemory::Uniform { LOOKUP_UNIFORM } else { LOOKUP_STORAGE };
    let mut files: Vec<&str> = SHADER_FILES.iter().map(|(_, s)| *s).collect();
    files.insert(1, lookup_file.1);
    let source = specialise(&files.join("\n"), shape);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("step"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("batch"),
        entries: &layout_entries(lookups),
    });
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("step"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let make = |entry: &str| {
        device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: Some(&pl),
            module: &module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        })
    };
    let (think, resolve, summarize) = (make("think"), make("resolve"), make("summarize"));
    let sense_sectors = (shape.sensing == SenseLayout::Sector).then(|| make("sense_sectors"));
    if let Some(e) = pollster::block_on(scope.pop()) {
        bail!("the step shader does not build on {}: {e}", info.name);
    }
    Ok(Pipelines { layout, think, resolve, summarize, sense_sectors })
}

/// src/fixed.rs's tables as the shaders read them (layout.wgsl `dir`, `squash`): each direction's cosine
/// and sine in one word (low and high 16 bits; both are within ±2^14), so that a ray direction is one
/// gather, then the squash table; padded to whole 16-byte elements for the uniform binding (bound as
/// storage by the other layout).
fn lookup_tables() -> Vec<i32> {
    let t = tables();
    let mut all: Vec<i32> = t.cos.iter().zip(&t.sin).map(|(&c, &s)| (c & 0xffff) | (s << 16)).collect();
    all.extend(&t.squash);
    all.resize(all.len().next_multiple_of(4), 0);
    all
}

/// The networks' connections as the shaders read them (shaders/net.wgsl): four to a 16-byte element,
/// each as one word `weight << 9 | source` (a source is below 2^9, 409 values at most; a weight within
/// ±2^15, MAX_WEIGHT 8 in Q12), and each neuron's run padded to whole elements with zero words (a zero
/// weight adds nothing to the sum: `(0 · v) >> 12 = 0`, and the sum of integers does not depend on the
/// order). Why: on llvmpipe every storage load is a loop over the SIMD lanes whatever its width, so four
/// connections a load cost about a quarter of one a load. [`genome_bytes`] is what a genome adds to the
/// bindings, for [`GpuBackend::split`]. `ranges` are each neuron's elements; the elements are
/// written straight into the upload (no copy of them in host memory: on a software
/// adapter that would be device memory twice).
struct PackedConns<'a> {
    nets: &'a crate::net::PackedNets,
    ranges: Vec<[u32; 2]>,
    elements: usize,
}

impl PackedConns<'_> {
    fn of(nets: &crate::net::PackedNets) -> PackedConns<'_> {
        let mut ranges = Vec::with_capacity(nets.neurons.len());
        let mut at = 0u32;
        for &[a, b] in &nets.neurons {
            let first = at;
            at += (b - a).div_ceil(4);
            ranges.push([first, at]);
        }
        PackedConns { nets, ranges, elements: at as usize }
    }

    /// The elements' words, in order.
    fn words(&self) -> impl Iterator<Item = i32> + '_ {
        self.nets.neurons.iter().flat_map(move |&[a, b]| {
            let conns = &self.nets.conns[a as usize..b as usize];
            (0..conns.len().next_multiple_of(4)).map(move |k| {
                conns.get(k).map_or(0, |c| {
                    debug_assert!(c.src < 512 && c.weight.abs() <= 1 << 15);
                    (c.weight << 9) | c.src as i32
                })
            })
        })
    }
}

/// Bytes genome `idx` adds to the step's bindings: its header (16), its neurons' ranges (8 each) and its
/// packed connections (16 for each started four, per neuron, as [`PackedConns`] lays them out). The split
/// keeps the sum within one binding, which keeps each of the three arrays within it.
fn genome_bytes(nets: &crate::net::PackedNets, idx: u32) -> u64 {
    let h = nets.headers[idx as usize];
    let neurons = &nets.neurons[h.neuron_offset as usize..][..h.hidden as usize + crate::net::N_OUTPUTS];
    16 + 8 * neurons.len() as u64 + neurons.iter().map(|&[a, b]| 16 * (b - a).div_ceil(4) as u64).sum::<u64>()
}

/// What a binding of the batch is filled with: bytes as they are, or the packed connections.
enum Contents<'a> {
    Bytes(&'a [u8]),
    Conns(&'a PackedConns<'a>),
}

impl Contents<'_> {
    fn len(&self) -> usize {
        match self {
            Contents::Bytes(b) => b.len(),
            Contents::Conns(c) => 16 * c.elements,
        }
    }
}

/// The worlds' cells as the shaders read them (shaders/sense.wgsl `march4`, `wall_at`): four tables a
/// world, one for each quadrant a ray can walk into, (sx, sy) = (±1, ±1). The word of cell (x, y) in
/// table (sx, sy) holds the 5 × 5 block of cells (x + sx·i, y + sy·j), 0 <= i, j < 5, as bit i + 5j (1 =
/// wall; cells beyond the border count as walls). Each table lays its cells out mirrored, so that one
/// step along sx is the next word and one along sy the next row, and holds the cells a walk into its
/// quadrant can be in: 0 <= x <= width for sx = 1 (col x), -1 <= x < width for sx = -1 (col width - 1 -
/// x), likewise y. A ray then reads, with one load, the next four cells of its walk wherever it turns,
/// and moves through its table by 1 and stride whatever its direction. Table o = `[sx < 0] + 2·[sy < 0]`
/// of a world starts at `cell_offset + o·stride·(height + 1)` of the returned header, stride width + 1.
/// The words of a batch: [`block_words`].
pub fn cell_blocks(batch: &Batch) -> (Vec<crate::game::WorldHeader>, Vec<u32>) {
    let mut headers = Vec::with_capacity(batch.worlds.len());
    let mut words = Vec::with_capacity(block_words(batch));
    for w in &batch.worlds {
        let (width, height) = (w.width as i32, w.height as i32);
        let wall = |x: i32, y: i32| x < -1 || y < -1 || x > width || y > height || batch.cells[w.index(x, y)] != 0;
        let first = words.len() as u32;
        for (sx, sy) in QUADRANTS {
            for row in 0..=height {
                let y = if sy > 0 { row } else { height - 1 - row };
                for col in 0..=width {
                    let x = if sx > 0 { col } else { width - 1 - col };
                    let mut b = 0u32;
                    for j in 0..5 {
                        for i in 0..5 {
                            b |= (wall(x + sx * i, y + sy * j) as u32) << (i + 5 * j);
                        }
                    }
                    words.push(b);
                }
            }
        }
        headers.push(crate::game::WorldHeader {
            width: w.width,
            height: w.height,
            cell_offset: first,
            stride: w.width + 1,
        });
    }
    (headers, words)
}

/// The quadrants of [`cell_blocks`]' tables, in order.
const QUADRANTS: [(i32, i32); 4] = [(1, 1), (-1, 1), (1, -1), (-1, -1)];

/// The words of a batch's [`cell_blocks`]: 4 · (width + 1) · (height + 1) per world.
pub fn block_words(batch: &Batch) -> usize {
    batch.worlds.iter().map(|w| 4 * (w.width as usize + 1) * (w.height as usize + 1)).sum()
}

/// A 2-D grid of workgroups covering `n` invocations: (x, y) and invocations per row.
fn grid(n: u32, max_per_dim: u32) -> (u32, u32, u32) {
    let groups = n.div_ceil(WORKGROUP).max(1);
    let x = groups.min(max_per_dim);
    (x, groups.div_ceil(x), x * WORKGROUP)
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
    /// Open the best adapter: a hardware GPU if there is one; a software one (lavapipe, llvmpipe)
    /// only when `allow_software`. `WGPU_BACKEND` (vulkan, gl, …) narrows the search.
    pub fn new(allow_software: bool) -> Result<GpuBackend> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let mut adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
        adapters.retain(|a| allow_software || a.get_info().device_type != wgpu::DeviceType::Cpu);
        adapters.sort_by_key(|a| rank(a.get_info().device_type));
        let adapter = adapters.into_iter().next().with_context(|| {
            if allow_software {
                "no GPU adapter found (install a Vulkan driver; on a machine without a GPU, Mesa's lavapipe: apt-get install mesa-vulkan-drivers libvulkan1)".to_string()
            } else {
                "no hardware GPU adapter found".to_string()
            }
        })?;
        let info = adapter.get_info();
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("ctf-evo"),
            required_features: wgpu::Features::empty(),
            required_limits: limits.clone(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .with_context(|| format!("cannot open the GPU {} ({:?})", info.name, info.backend))?;
        // 12 with the lookups in storage buffers (10 with them in uniform buffers; the storage layout is
        // also the fallback for large worlds)
        if limits.max_storage_buffers_per_shader_stage < 12 {
            bail!(
                "the GPU {} allows {} storage buffers per shader stage; the step needs 12",
                info.name,
                limits.max_storage_buffers_per_shader_stage
            );
        }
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
        let backend = GpuBackend {
            device,
            queue,
            pipes: Default::default(),
            lookups,
            uniform_blocks: UNIFORM_BLOCKS,
            layout_of_sensing: SenseLayout::Robot,
            lost,
            info,
            limits,
            tables,
            invalid_dispatch: false,
        };
        let backend = match std::env::var("CTF_GPU_SENSE").as_deref() {
            Ok("sector") => backend.with_sense_layout(SenseLayout::Sector),
            Ok("robot") | Err(_) => backend,
            Ok(other) => bail!("CTF_GPU_SENSE={other:?}: expected robot or sector"),
        };
        // a smaller binding limit than the device's, to test splitting and failures from the command line
        match std::env::var("CTF_GPU_MAX_BINDING") {
            Ok(v) => {
                let bytes: u64 =
                    v.parse().map_err(|_| anyhow::anyhow!("CTF_GPU_MAX_BINDING={v:?} is not a number of bytes"))?;
                Ok(backend.with_max_binding(bytes))
            }
            Err(_) => Ok(backend),
        }
    }

    /// Adapter name and graphics backend, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu), lookups
    /// in uniform buffers", and the layouts where they are not the hardware default.
    pub fn adapter(&self) -> String {
        let lookups = if self.lookups == LookupMemory::Uniform { ", lookups in uniform buffers" } else { "" };
        let layout = if self.layout_of_sensing == SenseLayout::Sector { ", sensing per sector" } else { "" };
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

    /// Bind the lookups as `lookups` says (the step for it is compiled when first needed).
    pub fn with_lookup_memory(mut self, lookups: LookupMemory) -> GpuBackend {
        self.lookups = lookups;
        self
    }

    /// Pretend the uniform buffer holds at most `n` cell blocks (tests of the fallback to storage).
    pub fn with_uniform_blocks(mut self, n: usize) -> GpuBackend {
        self.uniform_blocks = n.min(UNIFORM_BLOCKS);
        self
    }

    /// How this batch's lookups are bound: this backend's layout, or storage where its cells do not fit
    /// the uniform buffer.
    pub fn lookups_for(&self, batch: &Batch) -> LookupMemory {
        if self.lookups == LookupMemory::Storage || block_words(batch) <= self.uniform_blocks {
            self.lookups
        } else {
            LookupMemory::Storage
        }
    }

    /// How this batch's lookups are bound, and the step compiled for that.
    /// Compile the step for the default config's shape, so that a shader this adapter cannot build is
    /// known before any batch is played (`--backend auto` then takes the CPU instead).
    pub fn check_step_builds(&self) -> Result<()> {
        self.pipelines(self.lookups, Shape::of(&crate::config::Config::default().step_params(), self.layout_of_sensing))
            .map(drop)
    }

    fn pipelines_for(&self, batch: &Batch) -> Result<(Arc<Pipelines>, LookupMemory)> {
        let lookups = self.lookups_for(batch);
        Ok((self.pipelines(lookups, Shape::of(&batch.params, self.layout_of_sensing))?, lookups))
    }

    fn pipelines(&self, lookups: LookupMemory, shape: Shape) -> Result<Arc<Pipelines>> {
        let key = (lookups, shape);
        // the map is held only to find the key's slot: threads compile different shapes at once, and
        // wait for each other only on the same one
        let slot = self.pipes.lock().unwrap_or_else(|p| p.into_inner()).entry(key).or_default().clone();
        let mut slot = slot.lock().unwrap_or_else(|p| p.into_inner());
        if slot.is_none() {
            *slot = Some(Arc::new(build(&self.device, &self.info, key.0, key.1)?));
        }
        Ok(slot.as_ref().expect("just built").clone())
    }

    /// A buffer for `contents` (zeroed: an empty array still gets 16 bytes to bind), not yet written.
    fn buffer_for(&self, label: &str, contents: &Contents, usage: wgpu::BufferUsages) -> wgpu::Buffer {
        let size = contents.len().max(16) as u64;
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Write `contents` into `buf` through the queue (rather than mapped at creation: on a lost device
    /// wgpu's `create_buffer_init` panics, this reports an error). wgpu loses the device when it cannot
    /// get the staging memory of a write, so [`GpuBackend::play_part`] makes every buffer first.
    fn fill(&self, buf: &wgpu::Buffer, contents: &Contents) {
        match contents {
            Contents::Bytes([]) => {}
            Contents::Bytes(bytes) => self.queue.write_buffer(buf, 0, bytes),
            Contents::Conns(conns) => {
                if let Some(mut view) =
                    wgpu::BufferSize::new(contents.len() as u64).and_then(|n| self.queue.write_buffer_with(buf, 0, n))
                {
                    view.slice(..).write_iter(conns.words().flat_map(i32::to_le_bytes));
                }
            }
        }
    }

    /// Copy several buffers (`(buffer, bytes)`, sizes multiples of 4) into one staging buffer with one
    /// submission and one map, and return each one's bytes.
    fn read(&self, srcs: &[(&wgpu::Buffer, u64)]) -> Result<Vec<Vec<u8>>> {
        let total: u64 = srcs.iter().map(|s| s.1).sum();
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: total,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
        let mut at = 0;
        for &(src, len) in srcs {
            enc.copy_buffer_to_buffer(src, 0, &staging, at, len);
            at += len;
        }
        self.queue.submit([enc.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        staging.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| anyhow::anyhow!("GPU failed while finishing the batch: {e}"))?;
        rx.recv().context("GPU readback was dropped")?.map_err(|e| anyhow::anyhow!("GPU readback failed: {e}"))?;
        let view = staging.slice(..).get_mapped_range().map_err(|e| anyhow::anyhow!("GPU readback failed: {e:?}"))?;
        let mut out = Vec::with_capacity(srcs.len());
        let mut at = 0usize;
        for &(_, len) in srcs {
            out.push(view[at..at + len as usize].to_vec());
            at += len as usize;
        }
        Ok(out)
    }
}

impl Backend for GpuBackend {
    fn name(&self) -> String {
        format!("gpu: {}", self.adapter())
    }

    fn play_steps(&self, batch: &mut Batch, steps: u32) -> Result<()> {
        let parts = self.parts(batch)?;
        if parts.len() == 1 {
            return self.play_part(batch, steps, Readback::State).map(drop);
        }
        for r in parts {
            let mut sub = batch.sub_batch(r.clone());
            self.play_part(&mut sub, steps, Readback::State)?;
            batch.merge(r, &sub);
        }
        Ok(())
    }

    fn prepare(&self, batch: &Batch) -> Result<()> {
        // llvmpipe compiles a pipeline at its first dispatch: one step of one running game, thrown away
        // (a batch with none has nothing to play, and nothing to compile for)
        match batch.games.iter().position(|g| g.outcome == RUNNING && g.step < batch.params.max_steps) {
            Some(i) => self.play_part(&mut batch.sub_batch(i..i + 1), 1, Readback::State).map(drop),
            None => Ok(()),
        }
    }

    fn play_outcomes(&self, mut batch: Batch) -> Result<Vec<Outcome>> {
        let parts = self.parts(&batch)?;
        if parts.len() == 1 {
            return self.play_part(&mut batch, u32::MAX, Readback::Outcomes);
        }
        let mut all = Vec::with_capacity(batch.games.len());
        for r in parts {
            all.extend(self.play_part(&mut batch.sub_batch(r), u32::MAX, Readback::Outcomes)?);
        }
        Ok(all)
    }
}

/// What [`GpuBackend::play_part`] copies back from the device.
#[derive(Clone, Copy, PartialEq)]
enum Readback {
    /// Games, robots and activations, into the batch (to go on stepping, or hash the final state).
    State,
    /// Only the 32-byte outcome record of each game; the batch is left as it was.
    Outcomes,
}

impl GpuBackend {
    /// The sub-batches that each fit the device's bindings (see [`GpuBackend::split`]).
    fn parts(&self, batch: &Batch) -> Result<Vec<std::ops::Range<usize>>> {
        let max = self.max_binding();
        let in_uniform = self.lookups_for(batch) == LookupMemory::Uniform;
        let cells = if in_uniform { 0 } else { 4 * block_words(batch) };
        let fixed = [cells, std::mem::size_of_val(batch.worlds.as_slice())];
        if fixed.iter().any(|&b| b as u64 > max) {
            bail!(
                "the worlds of this batch need {} bytes in one binding; {} binds at most {max}",
                fixed[0],
                self.info.name
            );
        }
        self.split(batch)
    }

    /// Destroy the device, as a driver reset or a lost GPU would: every later call must fail clearly
    /// (tests of fault handling; nothing else calls it).
    pub fn lose_device(&self) {
        self.device.destroy();
    }

    /// Make every later call record a dispatch the device must refuse (more workgroups than its limit):
    /// a validation error, as a driver or shader fault would give; the call must fail clearly and keep
    /// nothing (tests of fault handling; nothing else calls it). Clones made before are unaffected.
    pub fn with_invalid_dispatch(mut self) -> GpuBackend {
        self.invalid_dispatch = true;
        self
    }

    /// Sense per robot inside `think`, or per (robot, sector) in a pass of its own.
    pub fn with_sense_layout(mut self, layout: SenseLayout) -> GpuBackend {
        self.layout_of_sensing = layout;
        self
    }

    /// Pretend the device binds at most `bytes` per storage buffer (tests of batch splitting).
    pub fn with_max_binding(mut self, bytes: u64) -> GpuBackend {
        self.limits.max_storage_buffer_binding_size = bytes.min(self.limits.max_storage_buffer_binding_size);
        self
    }

    fn max_binding(&self) -> u64 {
        self.limits.max_storage_buffer_binding_size.min(self.limits.max_buffer_size)
    }

    /// Ranges of consecutive games whose arrays (games, robots, proposals, activations, genomes) each fit
    /// one binding of the device. A genome's bytes count once per range that uses it.
    pub fn split(&self, batch: &Batch) -> Result<Vec<std::ops::Range<usize>>> {
        use crate::game::CTRL_NET;
        let max = self.max_binding();
        // robots (40 B each; 600 B of readings in the per-sector layout) or header
        let per_robot = if self.layout_of_sensing == SenseLayout::Sector { 600 } else { 40 };
        let per_game = (batch.robots_per_game() as u64 * per_robot).max(64);
        let mut parts = Vec::new();
        let (mut start, mut acts, mut nets) = (0usize, 0u64, 0u64);
        let mut seen: std::collections::HashSet<u32> = Default::default();
        for (i, g) in batch.games.iter().enumerate() {
            let end = batch.games.get(i + 1).map_or(batch.activations.len(), |n| n.act_offset as usize);
            let my_acts = 4 * (end - g.act_offset as usize) as u64;
            let genomes: Vec<u32> = g.controller.iter().filter(|&&c| c >= CTRL_NET).map(|&c| c - CTRL_NET).collect();
            let cost = |seen: &std::collections::HashSet<u32>| -> u64 {
                let mut d: Vec<u32> = genomes.iter().copied().filter(|x| !seen.contains(x)).collect();
                d.dedup();
                d.iter().map(|&x| genome_bytes(&batch.nets, x)).sum()
            };
            let alone = cost(&Default::default());
            if per_game > max || my_acts > max || alone > max {
                bail!("game {i} alone needs more than the {max} bytes {} binds per buffer", self.info.name);
            }
            let n = (i - start + 1) as u64;
            if n * per_game > max || acts + my_acts > max || nets + cost(&seen) > max {
                parts.push(start..i);
                (start, acts, nets) = (i, 0, 0);
                seen.clear();
            }
            acts += my_acts;
            nets += cost(&seen);
            seen.extend(genomes);
        }
        parts.push(start..batch.games.len());
        Ok(parts)
    }

    /// Play up to `steps` steps of a batch that fits the device's bindings and read back what `want`
    /// says (the outcome records, for [`Readback::Outcomes`]).
    /// An error if the device has been lost (a driver reset, a removed GPU, [`GpuBackend::lose_device`]).
    fn check_device(&self) -> Result<()> {
        if let Some(why) = self.lost.lock().unwrap_or_else(|p| p.into_inner()).as_ref() {
            // (wgpu loses the device when the memory for an upload runs out)
            let hint = if why.to_lowercase().contains("memory") {
                " (fewer games at once need less memory: a smaller --games or --pop)"
            } else {
                ""
            };
            bail!("the GPU {} was lost ({why}); no result was kept{hint}", self.info.name);
        }
        Ok(())
    }

    fn play_part(&self, batch: &mut Batch, steps: u32, want: Readback) -> Result<Vec<Outcome>> {
        self.check_device()?;
        let n = batch.games.len() as u32;
        let remaining = batch
            .games
            .iter()
            .filter(|g| g.outcome == RUNNING)
            .map(|g| batch.params.max_steps.saturating_sub(g.step))
            .max()
            .unwrap_or(0);
        let total = steps.min(remaining);
        if n == 0 || (total == 0 && want == Readback::State) {
            return Ok(Vec::new());
        }
        let max_binding = self.max_binding();
        let (pipes, lookups) = self.pipelines_for(batch)?;
        let (world_blocks, mut blocks) = cell_blocks(batch);
        // the uniform binding is always its whole 64 KiB
        if lookups == LookupMemory::Uniform {
            blocks.resize(UNIFORM_BLOCKS, 0);
        }
        // the uniform array of layout.wgsl: MAX_RAYS entries (config limits rays_per_sector to 4)
        if batch.ray_offsets.len() > crate::sense::MAX_RAYS {
            bail!("{} rays per robot; the GPU step holds at most {}", batch.ray_offsets.len(), crate::sense::MAX_RAYS);
        }
        let conns = PackedConns::of(&batch.nets);
        let mut rays_padded = batch.ray_offsets.clone();
        rays_padded.resize(crate::sense::MAX_RAYS, 0);
        use Contents::Bytes;
        let arrays: [(&str, Contents); 10] = [
            ("params", Bytes(bytemuck::bytes_of(&batch.params))),
            ("worlds", Bytes(bytemuck::cast_slice(&world_blocks))),
            ("cells", Bytes(bytemuck::cast_slice(&blocks))),
            ("games", Bytes(bytemuck::cast_slice(&batch.games))),
            ("robots", Bytes(bytemuck::cast_slice(&batch.robots))),
            ("nets", Bytes(bytemuck::cast_slice(&batch.nets.headers))),
            ("neurons", Bytes(bytemuck::cast_slice(&conns.ranges))),
            ("conns", Contents::Conns(&conns)),
            ("activations", Bytes(bytemuck::cast_slice(&batch.activations))),
            ("ray_offsets", Bytes(bytemuck::cast_slice(&rays_padded))),
        ];
        for (i, (name, contents)) in arrays.iter().enumerate() {
            // (the uniform cells are 64 KiB, always within the uniform limit checked when opening)
            if contents.len() as u64 > max_binding && !(i == 2 && lookups == LookupMemory::Uniform) {
                bail!("batch too large for {}: its {name} array is {} bytes, the device binds at most {max_binding}; play fewer games per batch", self.info.name, contents.len());
            }
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let out_of_memory = |e: wgpu::Error| {
            let bytes: usize = arrays.iter().map(|a| a.1.len()).sum();
            anyhow::anyhow!("GPU out of memory on {} for a batch of {n} games ({:.1} MB on the device): {e}; no result was kept (fewer games at once need less: a smaller --games or --pop)", self.info.name, bytes as f64 / 1e6)
        };
        let uniform = |i: usize| i == 0 || i == 9 || (i == 2 && lookups == LookupMemory::Uniform);
        let bufs: Vec<wgpu::Buffer> = arrays
            .iter()
            .enumerate()
            .map(|(i, (name, contents))| {
                let usage = if uniform(i) {
                    wgpu::BufferUsages::UNIFORM
                } else if matches!(i, 3 | 4 | 8) {
                    wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC
                } else {
                    wgpu::BufferUsages::STORAGE
                };
                self.buffer_for(name, contents, usage)
            })
            .collect();
        let wg_max = self.limits.max_compute_workgroups_per_dimension;
        let n_robots = batch.robots.len() as u32;
        let (gx, gy, games_per_row) = grid(n, wg_max);
        let (rx, ry, robots_per_row) = grid(n_robots, wg_max);
        let sector = self.layout_of_sensing == SenseLayout::Sector;
        let (sx, sy, sectors_per_row) = grid(n_robots * crate::sense::SECTORS as u32, wg_max);
        let d = Dispatch { n_games: n, n_robots, games_per_row, robots_per_row, sectors_per_row, pad: [0; 3] };
        let dispatch = Bytes(bytemuck::bytes_of(&d));
        let ubuf = self.buffer_for("dispatch", &dispatch, wgpu::BufferUsages::UNIFORM);
        let props = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("props"),
            size: (n_robots as u64 * 16).max(16),
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let summary = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("summary"),
            size: n as u64 * 32,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readings_size = if sector { n_robots as u64 * 600 } else { 16 };
        let readings = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readings"),
            size: readings_size,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        // every buffer made before anything is written: a buffer the device cannot hold is then an error
        // of this call with the device unharmed (where the memory for a write would lose it)
        if let Some(e) = pollster::block_on(oom.pop()) {
            self.check_device()?;
            return Err(out_of_memory(e));
        }
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        for (buf, (_, contents)) in bufs.iter().zip(&arrays) {
            self.fill(buf, contents);
        }
        self.fill(&ubuf, &dispatch);
        let mut entries: Vec<wgpu::BindGroupEntry> = bufs
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry { binding: i as u32, resource: b.as_entire_binding() })
            .collect();
        entries.push(wgpu::BindGroupEntry { binding: 10, resource: self.tables.as_entire_binding() });
        entries.push(wgpu::BindGroupEntry { binding: 11, resource: ubuf.as_entire_binding() });
        entries.push(wgpu::BindGroupEntry { binding: 12, resource: props.as_entire_binding() });
        entries.push(wgpu::BindGroupEntry { binding: 13, resource: summary.as_entire_binding() });
        entries.push(wgpu::BindGroupEntry { binding: 14, resource: readings.as_entire_binding() });
        let bg = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("batch"),
            layout: &pipes.layout,
            entries: &entries,
        });
        let mut done = 0;
        loop {
            let last = total - done <= STEPS_PER_SUBMIT;
            let mut enc = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("steps") });
            {
                let mut pass = enc
                    .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("steps"), timestamp_writes: None });
                pass.set_bind_group(0, &bg, &[]);
                if self.invalid_dispatch {
                    pass.set_pipeline(&pipes.resolve);
                    pass.dispatch_workgroups(wg_max.saturating_add(1), 1, 1);
                }
                for _ in 0..STEPS_PER_SUBMIT.min(total - done) {
                    if let Some(sense) = &pipes.sense_sectors {
                        pass.set_pipeline(sense);
                        pass.dispatch_workgroups(sx, sy, 1);
                    }
                    pass.set_pipeline(&pipes.think);
                    pass.dispatch_workgroups(rx, ry, 1);
                    pass.set_pipeline(&pipes.resolve);
                    pass.dispatch_workgroups(gx, gy, 1);
                    done += 1;
                }
                if last && want == Readback::Outcomes {
                    pass.set_pipeline(&pipes.summarize);
                    pass.dispatch_workgroups(gx, gy, 1);
                }
            }
            self.queue.submit([enc.finish()]);
            if last {
                break;
            }
        }
        // the buffers as created: an empty array got 16 bytes
        let size = |k: usize| arrays[k].1.len().max(16) as u64;
        let back = match want {
            Readback::State => self.read(&[(&bufs[3], size(3)), (&bufs[4], size(4)), (&bufs[8], size(8))]),
            Readback::Outcomes => self.read(&[(&summary, n as u64 * 32)]),
        };
        // a device lost during the call explains any failure better than the failure itself, and an
        // error the scopes caught (a buffer refused for want of memory) better than a failed readback
        self.check_device()?;
        if let Some(e) = pollster::block_on(oom.pop()) {
            return Err(out_of_memory(e));
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            bail!("GPU error on {}: {e}; no result was kept", self.info.name);
        }
        let back = back?;
        if want == Readback::Outcomes {
            return Ok(bytemuck::cast_slice(&back[0]).to_vec());
        }
        let (games, robots, acts) = (&back[0], &back[1], &back[2]);
        let gl = std::mem::size_of_val(batch.games.as_slice());
        batch.games.copy_from_slice(bytemuck::cast_slice(&games[..gl]));
        let rl = std::mem::size_of_val(batch.robots.as_slice());
        batch.robots.copy_from_slice(bytemuck::cast_slice(&robots[..rl]));
        let al = std::mem::size_of_val(batch.activations.as_slice());
        batch.activations.copy_from_slice(bytemuck::cast_slice(&acts[..al]));
        Ok(Vec::new())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_packed_directions_unpack_to_the_cpu_tables() {
        let (t, all) = (tables(), lookup_tables());
        assert_eq!(all.len() % 4, 0);
        for (k, &w) in all.iter().enumerate().take(t.cos.len()) {
            // layout.wgsl `dir`: the low half sign-extended, the high half by an arithmetic shift
            assert_eq!(((w << 16) >> 16, w >> 16), (t.cos[k], t.sin[k]), "direction {k}");
        }
        assert_eq!(&all[t.cos.len()..t.cos.len() + t.squash.len()], &t.squash[..]);
    }

    #[test]
    fn the_packed_connections_unpack_to_each_neurons_own() {
        let mut rng = crate::rng::Rng::new(7, 0);
        let mut nets = crate::net::PackedNets::default();
        for (hidden, conns) in [(0, 1), (2, 50), (5, 7), (30, 400)] {
            nets.push(&crate::net::Genome::random(&mut rng, hidden, conns));
        }
        let packed = PackedConns::of(&nets);
        // what the split counts is what the three bindings hold
        let counted: u64 = (0..nets.headers.len() as u32).map(|x| genome_bytes(&nets, x)).sum();
        assert_eq!(counted, (16 * nets.headers.len() + 8 * packed.ranges.len() + 16 * packed.elements) as u64);
        let words: Vec<i32> = packed.words().collect();
        assert_eq!(words.len(), 4 * packed.elements);
        assert_eq!(Contents::Conns(&packed).len(), 16 * packed.elements);
        assert_eq!(packed.ranges.len(), nets.neurons.len());
        for (&[a, b], &[p, q]) in nets.neurons.iter().zip(&packed.ranges) {
            let words = &words[4 * p as usize..4 * q as usize];
            let n = (b - a) as usize;
            // whole elements, no more than needed; the padding zero words
            assert_eq!(words.len(), n.div_ceil(4) * 4);
            assert!(words[n..].iter().all(|&w| w == 0));
            // shaders/net.wgsl: source in the low 9 bits, weight by an arithmetic shift
            let unpacked: Vec<(u32, i32)> = words[..n].iter().map(|&w| ((w & 511) as u32, w >> 9)).collect();
            let want: Vec<(u32, i32)> = nets.conns[a as usize..b as usize].iter().map(|c| (c.src, c.weight)).collect();
            assert_eq!(unpacked, want);
        }
        // extreme weights and the last source survive
        let mut g = crate::net::Genome::random(&mut rng, 0, 0);
        g.connections = vec![
            crate::net::Connection { from: 150, to: 151, weight: -crate::net::MAX_WEIGHT_Q },
            crate::net::Connection { from: 152, to: 152, weight: crate::net::MAX_WEIGHT_Q },
        ];
        let mut one = crate::net::PackedNets::default();
        one.push(&g);
        let w: Vec<(u32, i32)> =
            PackedConns::of(&one).words().filter(|&w| w != 0).map(|w| ((w & 511) as u32, w >> 9)).collect();
        assert_eq!(w, [(150, -crate::net::MAX_WEIGHT_Q), (152, crate::net::MAX_WEIGHT_Q)]);
    }

    #[test]
    fn each_cell_block_holds_the_walls_of_the_five_by_five_cells_from_it() {
        let cfg = crate::config::Config::default();
        let mut worlds = crate::world::training_worlds();
        worlds.push(crate::world::evaluation_world());
        let specs = [crate::game::GameSpec {
            world: 2,
            start_seed: 1,
            red: crate::game::Controller::Kb,
            green: crate::game::Controller::Idle,
        }];
        let batch = Batch::new(&cfg, &worlds, &specs).unwrap();
        let (headers, words) = cell_blocks(&batch);
        assert_eq!(words.len(), block_words(&batch));
        // the eight worlds of a run fit the uniform layout
        assert!(words.len() <= UNIFORM_BLOCKS, "{} blocks", words.len());
        let mut seen = vec![false; words.len()];
        for (w, h) in batch.worlds.iter().zip(&headers) {
            let (width, height) = (w.width as i32, w.height as i32);
            let wall = |x: i32, y: i32| {
                !(-1..=width).contains(&x) || !(-1..=height).contains(&y) || batch.cells[w.index(x, y)] != 0
            };
            for (o, (sx, sy)) in QUADRANTS.into_iter().enumerate() {
                // the cells a walk into the quadrant can be in, and shaders/sense.wgsl `block_at`'s index
                let (xs, ys) = (
                    if sx > 0 { 0..=width } else { -1..=width - 1 },
                    if sy > 0 { 0..=height } else { -1..=height - 1 },
                );
                let at = |x: i32, y: i32| {
                    let s = h.stride as i32;
                    let (col, row) = (if sx > 0 { x } else { width - 1 - x }, if sy > 0 { y } else { height - 1 - y });
                    (h.cell_offset as i32 + o as i32 * s * (height + 1) + col + row * s) as usize
                };
                for y in ys.clone() {
                    for x in xs.clone() {
                        for (i, j) in (0..5).flat_map(|j| (0..5).map(move |i| (i, j))) {
                            assert_eq!(
                                words[at(x, y)] >> (i + 5 * j) & 1 == 1,
                                wall(x + sx * i, y + sy * j),
                                "world {width}×{height}, table {o}, block ({x}, {y}), cell ({i}, {j})"
                            );
                        }
                        // a step along the quadrant's x is the next word, along its y the next row
                        if xs.contains(&(x + sx)) {
                            assert_eq!(at(x + sx, y), at(x, y) + 1);
                        }
                        if ys.contains(&(y + sy)) {
                            assert_eq!(at(x, y + sy), at(x, y) + h.stride as usize);
                        }
                        assert!(!seen[at(x, y)], "two cells at word {}", at(x, y));
                        seen[at(x, y)] = true;
                    }
                }
            }
        }
        assert!(seen.iter().all(|&s| s), "words no cell uses");
        // shaders/sense.wgsl `wall_at`: bit 0 of cell (x, y)'s block in table [x < 0] + 2·[y < 0] is the
        // cell, for every cell a robot, a move or a ray can be in
        for (w, h) in batch.worlds.iter().zip(&headers) {
            let (width, height, s) = (w.width as i32, w.height as i32, h.stride as i32);
            for y in -1..=height {
                for x in -1..=width {
                    let (col, row) = (if x < 0 { width - 1 - x } else { x }, if y < 0 { height - 1 - y } else { y });
                    let o = (x < 0) as i32 + 2 * (y < 0) as i32;
                    let at = (h.cell_offset as i32 + o * s * (height + 1) + col + row * s) as usize;
                    assert_eq!(words[at] & 1, batch.cells[w.index(x, y)], "world {width}×{height}, cell ({x}, {y})");
                }
            }
        }
    }

    #[test]
    fn specialise_repeats_the_marked_lines_for_the_shape() {
        let src = "a\n    //@each slot s[$q] = $class;\n  //@each group g($iu);\nb\n";
        // 1 v 1: no teammate, the opponent, own goal, opponent goal
        let one = specialise(src, Shape { team_size: 1, n_rays: 30, rays_per_sector: 1, sensing: SenseLayout::Robot });
        assert!(one.starts_with("const TEAM_SIZE: u32 = 1u;\nconst N_RAYS: u32 = 30u;\nconst RAYS_PER_SECTOR: u32 = 1u;\nconst SECTOR_LAYOUT: bool = false;\nconst SLOT_CLASS = array<u32, 3>(2u, 3u, 4u);\n"), "{one}");
        assert!(one.ends_with("a\n    s[0] = 2;\n    s[1] = 3;\n    s[2] = 4;\n  g(0u);\n  g(4u);\n  g(8u);\n  g(12u);\n  g(16u);\n  g(20u);\n  g(24u);\n  g(28u);\nb\n"), "{one}");
        // 3 v 3: two teammates, three opponents, the goals; 60 rays in 15 groups
        let three =
            specialise(src, Shape { team_size: 3, n_rays: 60, rays_per_sector: 2, sensing: SenseLayout::Sector });
        let slots: Vec<&str> = three.lines().filter(|l| l.contains("s[")).collect();
        assert_eq!(
            slots,
            [
                "    s[0] = 1;",
                "    s[1] = 1;",
                "    s[2] = 2;",
                "    s[3] = 2;",
                "    s[4] = 2;",
                "    s[5] = 3;",
                "    s[6] = 4;"
            ]
        );
        assert_eq!(three.lines().filter(|l| l.contains("g(")).count(), 15);
        assert!(three.contains("const SLOT_CLASS = array<u32, 7>(1u, 1u, 2u, 2u, 2u, 3u, 4u);\n"), "{three}");
        assert!(three.contains("const SECTOR_LAYOUT: bool = true;\n"), "{three}");
        assert!(!three.contains("//@each"));
    }
}
