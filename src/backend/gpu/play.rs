//! Playing a batch on the device: splitting it to fit the bindings, uploading, stepping, reading back.

use super::pack::{field_bytes, genome_bytes, Contents, WorldsAndNets};
use super::shader::{binding, Access, BINDINGS, STEPS_PER_SUBMIT, UNIFORM_BLOCKS, WORKGROUP};
use super::{GpuBackend, LookupMemory, SenseLayout};
use crate::blocks::{block_words, cell_blocks};
use crate::game::{Batch, Outcome, RUNNING};
use crate::layout::Dispatch;
use anyhow::{bail, Context, Result};

/// What [`GpuBackend::play_part`] copies back from the device.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Readback {
    /// Games, robots and activations, into the batch (to go on stepping, or hash the final state).
    State,
    /// Only the 32-byte outcome record of each game; the batch is left as it was.
    Outcomes,
}

/// A 2-D grid of workgroups covering `n` invocations: (x, y) and invocations per row.
fn grid(n: u32, max_per_dim: u32) -> (u32, u32, u32) {
    let groups = n.div_ceil(WORKGROUP).max(1);
    let x = groups.min(max_per_dim);
    (x, groups.div_ceil(x), x * WORKGROUP)
}

impl GpuBackend {
    /// The sub-batches that each fit the device's bindings (see [`GpuBackend::split`]).
    pub(super) fn parts(&self, batch: &Batch) -> Result<Vec<std::ops::Range<usize>>> {
        let max = self.max_binding();
        let in_uniform = self.lookups_for(batch) == LookupMemory::Uniform;
        let cells = if in_uniform { 0 } else { 4 * block_words(batch) };
        let worlds = std::mem::size_of_val(batch.worlds.as_slice());
        if cells.max(worlds) as u64 > max {
            bail!(
                "the worlds of this batch need {} bytes in one binding; {} binds at most {max}",
                cells.max(worlds),
                self.info.name
            );
        }
        self.split(batch)
    }

    pub(super) fn max_binding(&self) -> u64 {
        self.limits.max_storage_buffer_binding_size.min(self.limits.max_buffer_size)
    }

    /// Ranges of consecutive games whose arrays (games, robots, scratch, activations, the worlds and
    /// genomes) each fit one binding of the device. A genome's bytes count once per range that uses it.
    pub fn split(&self, batch: &Batch) -> Result<Vec<std::ops::Range<usize>>> {
        use crate::game::{is_net, CTRL_NET, CTRL_ORACLE};
        let max = self.max_binding();
        // per robot: its 40 B, or its scratch (a proposal of 16 B, and 30 sectors' readings of 16 B in
        // the per-sector layout); per game: its 64 B header
        let scratch = if self.layout_of_sensing == SenseLayout::Sector { 16 * (1 + crate::sense::SECTORS) } else { 16 };
        let per_game = (batch.robots_per_game() as u64 * 40.max(scratch as u64)).max(64);
        // the world headers share their array with the genomes
        let worlds = 16 * batch.worlds.len() as u64;
        let mut parts = Vec::new();
        let (mut start, mut acts, mut nets) = (0usize, 0u64, worlds);
        // the genomes and distance fields in a range, by controller code (each counted once)
        let mut seen: std::collections::HashSet<u32> = Default::default();
        for (i, g) in batch.games.iter().enumerate() {
            let end = batch.games.get(i + 1).map_or(batch.activations.len(), |n| n.act_offset as usize);
            let my_acts = 4 * (end - g.act_offset as usize) as u64;
            let genomes: Vec<u32> = g.controller.iter().copied().filter(|&c| c >= CTRL_NET).collect();
            let cost = |seen: &std::collections::HashSet<u32>| -> u64 {
                let mut d: Vec<u32> = genomes.iter().copied().filter(|x| !seen.contains(x)).collect();
                d.dedup();
                d.iter()
                    .map(|&c| {
                        if is_net(c) {
                            genome_bytes(&batch.nets, c - CTRL_NET)
                        } else {
                            field_bytes(&batch.fields, c - CTRL_ORACLE)
                        }
                    })
                    .sum()
            };
            let alone = cost(&Default::default());
            if per_game > max || my_acts > max || worlds + alone > max {
                bail!("game {i} alone needs more than the {max} bytes {} binds per buffer", self.info.name);
            }
            let n = (i - start + 1) as u64;
            if n * per_game > max || acts + my_acts > max || nets + cost(&seen) > max {
                parts.push(start..i);
                (start, acts, nets) = (i, 0, worlds);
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
    pub(super) fn check_device(&self) -> Result<()> {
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

    pub(super) fn play_part(&self, batch: &mut Batch, steps: u32, want: Readback) -> Result<Vec<Outcome>> {
        let _turn = self.turn();
        self.check_device()?;
        // the step's arrays hold this many robots and values (src/layout.rs `WgslHeader`)
        let h = self.header;
        let hidden = batch.nets.headers.iter().map(|n| n.hidden).max().unwrap_or(0);
        if batch.params.team_size > h.max_team_size || hidden > h.max_hidden {
            bail!(
                "teams of {} and networks of {hidden} hidden neurons; this step holds teams of {} and {} hidden neurons at most",
                batch.params.team_size,
                h.max_team_size,
                h.max_hidden
            );
        }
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
        let worlds_and_nets = WorldsAndNets::of(&world_blocks, &batch.nets, &batch.fields);
        let mut rays_padded = batch.ray_offsets.clone();
        rays_padded.resize(crate::sense::MAX_RAYS, 0);
        let wg_max = self.limits.max_compute_workgroups_per_dimension;
        let n_robots = batch.robots.len() as u32;
        let (gx, gy, games_per_row) = grid(n, wg_max);
        let (rx, ry, robots_per_row) = grid(n_robots, wg_max);
        let sector = self.layout_of_sensing == SenseLayout::Sector;
        let (sx, sy, sectors_per_row) = grid(n_robots * crate::sense::SECTORS as u32, wg_max);
        let (nets_at, fields_at) = (worlds_and_nets.nets_at(), worlds_and_nets.fields_at());
        let d = Dispatch {
            n_games: n,
            n_robots,
            games_per_row,
            robots_per_row,
            sectors_per_row,
            nets_at,
            fields_at,
            pad: 0,
        };
        use Contents::Bytes;
        // what each binding of shader::BINDINGS holds (the tables are the backend's own; the scratch
        // array starts empty): proposals, then the per-sector readings (sense.wgsl `sense_sector`)
        let scratch_len = 16 * n_robots as usize * if sector { 1 + crate::sense::SECTORS } else { 1 };
        let arrays: [(&str, Contents); 10] = [
            ("params", Bytes(bytemuck::bytes_of(&batch.params))),
            ("worlds_and_nets", Contents::WorldsAndNets(&worlds_and_nets)),
            ("cells", Bytes(bytemuck::cast_slice(&blocks))),
            ("games", Bytes(bytemuck::cast_slice(&batch.games))),
            ("robots", Bytes(bytemuck::cast_slice(&batch.robots))),
            ("acts", Bytes(bytemuck::cast_slice(&batch.activations))),
            ("ray_offsets", Bytes(bytemuck::cast_slice(&rays_padded))),
            ("tables", Bytes(&[])),
            ("dispatch", Bytes(bytemuck::bytes_of(&d))),
            ("scratch", Contents::Zeroed(scratch_len)),
        ];
        let is_uniform = |name: &str| match BINDINGS[binding(name) as usize].1 {
            Access::Uniform => true,
            Access::Lookup => lookups == LookupMemory::Uniform,
            _ => false,
        };
        for (name, contents) in &arrays {
            // (the uniform cells are 64 KiB, always within the uniform limit checked when opening)
            if contents.len() as u64 > max_binding && !is_uniform(name) {
                bail!("batch too large for {}: its {name} array is {} bytes, the device binds at most {max_binding}; play fewer games per batch", self.info.name, contents.len());
            }
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let out_of_memory = |e: wgpu::Error| {
            let bytes: usize = arrays.iter().map(|a| a.1.len()).sum();
            anyhow::anyhow!("GPU out of memory on {} for a batch of {n} games ({:.1} MB on the device): {e}; no result was kept (fewer games at once need less: a smaller --games or --pop)", self.info.name, bytes as f64 / 1e6)
        };
        let bufs: Vec<Option<wgpu::Buffer>> = arrays
            .iter()
            .map(|(name, contents)| {
                let usage = if is_uniform(name) {
                    wgpu::BufferUsages::UNIFORM
                } else if matches!(*name, "games" | "robots" | "acts" | "scratch") {
                    wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC
                } else {
                    wgpu::BufferUsages::STORAGE
                };
                (*name != "tables").then(|| self.buffer_for(name, contents, usage))
            })
            .collect();
        // every buffer made before anything is written: a buffer the device cannot hold is then an error
        // of this call with the device unharmed (where the memory for a write would lose it)
        if let Some(e) = pollster::block_on(oom.pop()) {
            self.check_device()?;
            return Err(out_of_memory(e));
        }
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        for (buf, (_, contents)) in bufs.iter().zip(&arrays) {
            if let Some(buf) = buf {
                self.fill(buf, contents);
            }
        }
        let entries: Vec<wgpu::BindGroupEntry> = bufs
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: b.as_ref().unwrap_or(&self.tables).as_entire_binding(),
            })
            .collect();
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
        let buf = |name: &str| {
            let k = binding(name) as usize;
            (bufs[k].as_ref().expect("a buffer of the batch"), arrays[k].1.len().max(16) as u64)
        };
        let back = match want {
            Readback::State => self.read(&[buf("games"), buf("robots"), buf("acts")]),
            // step.wgsl `summarize`: the records over the first proposals
            Readback::Outcomes => self.read(&[(buf("scratch").0, n as u64 * 32)]),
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
            Contents::Bytes([]) | Contents::Zeroed(_) => {}
            Contents::Bytes(bytes) => self.queue.write_buffer(buf, 0, bytes),
            Contents::WorldsAndNets(w) => {
                if let Some(mut view) =
                    wgpu::BufferSize::new(contents.len() as u64).and_then(|n| self.queue.write_buffer_with(buf, 0, n))
                {
                    view.slice(..).write_iter(w.words().flat_map(i32::to_le_bytes));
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
