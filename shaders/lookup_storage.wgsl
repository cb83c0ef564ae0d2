// The read-only lookups in storage buffers: the worlds' cell blocks (src/backend/gpu/pack.rs `cell_blocks`:
// four quadrant tables a world, a word per cell with the 5 × 5 cells from it) and src/fixed.rs's
// tables. The layout for hardware GPUs, where storage loads are cached and lanes that read different
// addresses do not wait for each other (a uniform buffer read at addresses that differ across lanes is
// serialised on many GPUs).
@group(0) @binding(BINDING_CELLS) var<storage, read> cells: array<u32>;
// the TRIG_SIZE directions (cosine and sine, Q14, in one word; layout.wgsl `dir`), then from SQUASH_AT
// the squash table (Q12)
@group(0) @binding(BINDING_TABLES) var<storage, read> tables: array<i32>;

fn block(i: u32) -> u32 {
    return cells[i];
}

fn tab(i: u32) -> i32 {
    return tables[i];
}
