// The read-only lookups in uniform buffers, for software adapters: llvmpipe (Mesa 22.3) turns every
// storage-buffer load into a loop over the 8 SIMD lanes with a bounds check and a branch per lane, and a
// uniform-buffer load into one 8-lane gather (docs/PERFORMANCE.md). Uniform arrays have 16-byte elements.
// The cell blocks (src/backend/gpu/pack.rs `cell_blocks`: per world four quadrant tables, a word per cell with
// the 5 × 5 cells from it): UNIFORM_BLOCKS of them, four to an element, in 64 KiB; the eight worlds of
// a run of 24 × 18 cells take 15,200; a batch with more falls back to lookup_storage.wgsl.
@group(0) @binding(BINDING_CELLS) var<uniform> cells: array<vec4<u32>, UNIFORM_BLOCKS / 4u>;
// the TRIG_SIZE directions (cosine and sine, Q14, in one word; layout.wgsl `dir`), then from SQUASH_AT
// the squash table (Q12), padded to whole elements
@group(0) @binding(BINDING_TABLES) var<uniform> tables: array<vec4<i32>, TABLE_ELEMENTS>;

fn block(i: u32) -> u32 {
    return cells[i >> 2u][i & 3u];
}

fn tab(i: u32) -> i32 {
    return tables[i >> 2u][i & 3u];
}
