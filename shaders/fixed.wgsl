// Mirrors src/fixed.rs: table index of a heading, the squashing function, integer square root.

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

// The floor of the square root, as src/fixed.rs's `isqrt`, for 0 <= v < 2^24 (circle_hit calls it with
// v <= r^2 < 2^18): f32 holds v exactly and any sqrt within one unit of the truth is corrected to the
// floor, so the result is exact on every adapter. A loop per bit, as on the CPU, cost SIMD lanes dearly.
fn isqrt(v: i32) -> i32 {
    var r = i32(sqrt(f32(v)));
    if (r * r > v) {
        r = r - 1;
    }
    if ((r + 1) * (r + 1) <= v) {
        r = r + 1;
    }
    return r;
}
