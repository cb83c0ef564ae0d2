// Mirrors src/fixed.rs: table index of a heading, the squashing function, integer square root.

fn trig_index(angle: i32) -> u32 {
    return u32(((angle + 8) >> 4u) & 4095);
}

fn squash(sum: i32) -> i32 {
    let s = clamp(sum, -32768, 32767);
    let i = u32((s >> 4u) + 2048);
    let frac = s & 15;
    let lo = tables[SQUASH_AT + i];
    let hi = tables[SQUASH_AT + i + 1u];
    return lo + (((hi - lo) * frac) >> 4u);
}

fn isqrt(v: i32) -> i32 {
    var x = u32(v);
    var res = 0u;
    var bit = 1u << 30u;
    while (bit > x) {
        bit = bit >> 2u;
    }
    while (bit != 0u) {
        if (x >= res + bit) {
            x = x - (res + bit);
            res = (res >> 1u) + bit;
        } else {
            res = res >> 1u;
        }
        bit = bit >> 2u;
    }
    return i32(res);
}
