// Mirrors src/control.rs: the knowledge-based controller on the 150 readings.

const KB_BLOCKED: i32 = 3754; // 4096 * 11 / 12

fn kb_side(s: u32) -> i32 {
    return 2 * i32(s) - 29;
}

fn kb() -> vec2<i32> {
    var gs = 0u;
    var gv = 0;
    for (var s = 0u; s < 30u; s = s + 1u) {
        let v = reading_at(120u + s);
        if (v > gv) {
            gv = v;
            gs = s;
        }
    }
    if (gv > 0) {
        let turn = kb_side(gs) * 4096 / 29;
        let base = 4096 - abs(turn) / 2;
        return vec2<i32>(clamp(base - turn / 2, -4096, 4096), clamp(base + turn / 2, -4096, 4096));
    }
    var obstacle: array<i32, 30>;
    var ahead = 0;
    var neg = 0;
    var pos = 0;
    for (var s = 0u; s < 30u; s = s + 1u) {
        let o = max(max(reading_at(s), reading_at(30u + s)), reading_at(60u + s));
        obstacle[s] = o;
        if (s >= 8u && s < 22u) {
            ahead = max(ahead, o);
        }
        if (s < 15u) {
            neg = neg + o;
        } else {
            pos = pos + o;
        }
    }
    if (ahead > KB_BLOCKED) {
        if (neg < pos) {
            return vec2<i32>(4096, -4096);
        }
        return vec2<i32>(-4096, 4096);
    }
    var open = 15u;
    for (var s = 0u; s < 30u; s = s + 1u) {
        let better = obstacle[s] < obstacle[open] || (obstacle[s] == obstacle[open] && abs(kb_side(s)) < abs(kb_side(open)));
        if (better) {
            open = s;
        }
    }
    let turn = kb_side(open) * 4096 / 58;
    let base = 4096 - abs(turn);
    return vec2<i32>(clamp(base - turn, -4096, 4096), clamp(base + turn, -4096, 4096));
}
