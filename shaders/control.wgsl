// Mirrors src/control.rs: the knowledge-based controller on the 150 readings.

fn kb_side(s: u32) -> i32 {
    return 2 * i32(s) - i32(SECTORS - 1u);
}

fn kb() -> vec2<i32> {
    var gs = 0u;
    var gv = 0;
    for (var s = 0u; s < SECTORS; s = s + 1u) {
        let v = reading_at(OPPONENT_GOAL * SECTORS + s);
        if (v > gv) {
            gv = v;
            gs = s;
        }
    }
    if (gv > 0) {
        let turn = kb_side(gs) * VAL_ONE / i32(SECTORS - 1u);
        let base = VAL_ONE - abs(turn) / 2;
        return vec2<i32>(clamp(base - turn / 2, -VAL_ONE, VAL_ONE), clamp(base + turn / 2, -VAL_ONE, VAL_ONE));
    }
    var obstacle: array<i32, SECTORS>;
    var ahead = 0;
    var neg = 0;
    var pos = 0;
    for (var s = 0u; s < SECTORS; s = s + 1u) {
        let o = max(max(reading_at(WALL * SECTORS + s), reading_at(TEAMMATE * SECTORS + s)), reading_at(OPPONENT * SECTORS + s));
        obstacle[s] = o;
        if (s >= KB_AHEAD_FROM && s < KB_AHEAD_TO) {
            ahead = max(ahead, o);
        }
        if (s < SECTORS / 2u) {
            neg = neg + o;
        } else {
            pos = pos + o;
        }
    }
    if (ahead > KB_BLOCKED) {
        if (neg < pos) {
            return vec2<i32>(VAL_ONE, -VAL_ONE);
        }
        return vec2<i32>(-VAL_ONE, VAL_ONE);
    }
    var open = SECTORS / 2u;
    for (var s = 0u; s < SECTORS; s = s + 1u) {
        let better = obstacle[s] < obstacle[open] || (obstacle[s] == obstacle[open] && abs(kb_side(s)) < abs(kb_side(open)));
        if (better) {
            open = s;
        }
    }
    let turn = kb_side(open) * VAL_ONE / i32(2u * (SECTORS - 1u));
    let base = VAL_ONE - abs(turn);
    return vec2<i32>(clamp(base - turn, -VAL_ONE, VAL_ONE), clamp(base + turn, -VAL_ONE, VAL_ONE));
}
