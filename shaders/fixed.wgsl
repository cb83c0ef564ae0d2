// Mirrors src/fixed.rs: table index of a heading, the squashing function (its integer square root is
// in sense.wgsl `circle_hit4`, in f32).

fn trig_index(angle: i32) -> u32 {
    return u32(((angle + 8) >> 4u) & 4095);
}

fn squash(sum: i32) -> i32 {
    let s = clamp(sum, -32768, 32767);
    let i = u32((s >> 4u) + 2048);
    let frac = s & 15;
    let lo = tab(SQUASH_AT + i);
    let hi = tab(SQUASH_AT + i + 1u);
    return lo + (((hi - lo) * frac) >> 4u);
}
