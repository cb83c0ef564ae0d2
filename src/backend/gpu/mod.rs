//! The GPU backend: the WGSL shaders in `shaders/` step the very arrays of a [`Batch`] on any wgpu
//! adapter with the integer formats and tables of the CPU reference, so the results are identical bit
//! for bit (tests/gpu.rs holds it to the CPU, step by step and game by game). Each step is two
//! dispatches, `think` (one invocation per robot: sense, controller, proposed move) and `resolve` (one per
//! game: the rules), with a `sense_sectors` pass before them in the per-sector layout; the state stays on
//! the device for all the steps of a call, and at the end only the 32-byte outcome records are read back
//! (`play_outcomes`) or, where the caller needs it, the whole state (`play_steps`). The step is compiled
//! for each batch shape (team size and rays, `specialise`) when a batch of that shape first comes.

use super::Backend;
use crate::game::{Batch, Outcome, RUNNING};
use crate::layout::WgslHeader;
use anyhow::Result;
use std::sync::{Arc, Mutex};

mod device;
mod faults;
mod pack;
mod play;
pub mod port;
mod shader;
mod spirv;

use crate::blocks::block_words;
use play::Readback;
use shader::{build, Shape, StepSlot};
pub use shader::{ShaderPath, LOOKUP_STORAGE, LOOKUP_UNIFORM, SHADER_FILES, UNIFORM_BLOCKS};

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

/// What a compiled step is compiled for.
type StepKey = (LookupMemory, Shape, ShaderPath);

/// A clone shares the device and the compiled steps (and loses the device with the original).
#[derive(Clone)]
pub struct GpuBackend {
    device: wgpu::Device,
    queue: wgpu::Queue,
    /// The step compiled for each binding of the lookups and shape met so far (compiled when first
    /// needed: an unrolled step takes a second or two on llvmpipe). Batches whose cells do not fit the
    /// uniform buffer use the storage variant.
    pipes: Arc<Mutex<std::collections::HashMap<StepKey, StepSlot>>>,
    shader_path: ShaderPath,
    /// Whether the device was opened to take SPIR-V as it is (a Vulkan adapter that can).
    takes_spirv: bool,
    lookups: LookupMemory,
    /// Cell blocks at most in the uniform buffer (UNIFORM_BLOCKS; less in tests of the fallback).
    uniform_blocks: usize,
    layout_of_sensing: SenseLayout,
    /// The bounds the step is generated for (src/layout.rs's own but in tests of other bounds).
    header: WgslHeader,
    /// Set by the device-lost callback: why the device was lost.
    lost: Arc<Mutex<Option<String>>>,
    info: wgpu::AdapterInfo,
    limits: wgpu::Limits,
    tables: wgpu::Buffer,
    /// Record one dispatch beyond the device's workgroup limit in every call (tests of fault handling).
    invalid_dispatch: bool,
    /// Held for the whole of each call on an OpenGL adapter (None on the others): wgpu's OpenGL backend
    /// has one context per device and panics when a thread waits more than 6 s for it (a shader compile
    /// or a long submission on llvmpipe takes that), so calls from several threads take turns here.
    turns: Option<Arc<Mutex<()>>>,
}

/// How the step senses: in `think`, one invocation per robot (the default), or in a pass of its own
/// with one invocation per (robot, sector) (`CTF_GPU_SENSE=sector`). Both give the same readings (the
/// conformance suite runs both); which is faster depends on the device.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SenseLayout {
    Robot,
    Sector,
}

/// Where the shaders read the read-only lookups, the worlds' cell blocks (binding 2, [`crate::blocks::cell_blocks`]) and
/// the trig and squash tables (binding 7). `Storage`: storage buffers, for hardware GPUs (lanes reading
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

impl GpuBackend {
    /// Bind the lookups as `lookups` says (the step for it is compiled when first needed).
    pub fn with_lookup_memory(mut self, lookups: LookupMemory) -> GpuBackend {
        self.lookups = lookups;
        self
    }

    /// Give the step to the device as `path` says (`Spirv` only where the device takes SPIR-V as it is:
    /// elsewhere the backend stays as it was).
    pub fn with_shader_path(mut self, path: ShaderPath) -> GpuBackend {
        if path == ShaderPath::Wgsl || self.takes_spirv {
            self.shader_path = path;
        }
        self
    }

    /// How the step reaches the device.
    pub fn shader_path(&self) -> ShaderPath {
        self.shader_path
    }

    /// Where the step reads its lookups (for batches whose cells fit: [`GpuBackend::lookups_for`]).
    pub fn lookups(&self) -> LookupMemory {
        self.lookups
    }

    /// How the step senses.
    pub fn sense_layout(&self) -> SenseLayout {
        self.layout_of_sensing
    }

    /// The adapter as wgpu describes it.
    pub fn info(&self) -> &wgpu::AdapterInfo {
        &self.info
    }

    /// Whether the device takes the step as the SPIR-V written here ([`ShaderPath::Spirv`]).
    pub fn takes_spirv(&self) -> bool {
        self.takes_spirv
    }

    /// This backend in every layout its adapter runs: both lookup and both sensing layouts, given to the
    /// device its own way; where that is SPIR-V, wgpu's compilation of the WGSL too (per-robot sensing,
    /// the default). What the conformance checks (`ctf gpu-check`, tests/gpu_layouts.rs) go through.
    pub fn every_layout(&self) -> Vec<GpuBackend> {
        let mut out = Vec::new();
        for lookups in [LookupMemory::Storage, LookupMemory::Uniform] {
            for sensing in [SenseLayout::Robot, SenseLayout::Sector] {
                out.push(self.clone().with_lookup_memory(lookups).with_sense_layout(sensing));
            }
        }
        if self.shader_path == ShaderPath::Spirv {
            out.push(self.clone().with_sense_layout(SenseLayout::Robot).with_shader_path(ShaderPath::Wgsl));
        }
        out
    }

    /// Sense per robot inside `think`, or per (robot, sector) in a pass of its own.
    pub fn with_sense_layout(mut self, layout: SenseLayout) -> GpuBackend {
        self.layout_of_sensing = layout;
        self
    }

    /// Generate the step for other bounds of a game's arrays than src/layout.rs's (tests that the
    /// shaders hold no size of their own: the games must come out the same). Batches beyond the bounds
    /// are refused.
    pub fn with_header(mut self, header: WgslHeader) -> GpuBackend {
        self.header = header;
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
        let _turn = self.turn();
        self.pipelines(
            self.lookups,
            Shape::of(&crate::config::Config::default().step_params(), self.layout_of_sensing, self.header),
        )
        .map(drop)
    }

    /// This thread's turn on the device, where calls must take turns (see `turns`).
    fn turn(&self) -> Option<std::sync::MutexGuard<'_, ()>> {
        self.turns.as_ref().map(|t| t.lock().unwrap_or_else(|p| p.into_inner()))
    }

    fn pipelines_for(&self, batch: &Batch) -> Result<(Arc<Pipelines>, LookupMemory)> {
        let lookups = self.lookups_for(batch);
        Ok((self.pipelines(lookups, Shape::of(&batch.params, self.layout_of_sensing, self.header))?, lookups))
    }

    fn pipelines(&self, lookups: LookupMemory, shape: Shape) -> Result<Arc<Pipelines>> {
        let key = (lookups, shape, self.shader_path);
        // the map is held only to find the key's slot: threads compile different shapes at once, and
        // wait for each other only on the same one
        let slot = self.pipes.lock().unwrap_or_else(|p| p.into_inner()).entry(key).or_default().clone();
        let mut slot = slot.lock().unwrap_or_else(|p| p.into_inner());
        if slot.is_none() {
            *slot = Some(Arc::new(build(&self.device, &self.info, key.0, key.1, key.2)?));
        }
        Ok(slot.as_ref().expect("just built").clone())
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
