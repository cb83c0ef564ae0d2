// Mirrors src/oracle.rs: the oracle follows its distance field (in `worlds_and_nets` from
// dispatch.fields_at: one element per field, `first element, row stride`, then the fields' words four
// to an element) toward the opponent goal.

// Word j of the field whose words begin at element `first`.
fn oracle_at(first: u32, j: i32) -> u32 {
    let e = bitcast<vec4<u32>>(worlds_and_nets[first + (u32(j) >> 2u)]);
    return e[u32(j) & 3u];
}

// src/oracle.rs `passes_near`
fn oracle_passes_near(gx: i32, gy: i32, dx: i32, dy: i32, clear: i32) -> bool {
    if (abs(gx) > (3 << 10u) || abs(gy) > (3 << 10u)) {
        return false;
    }
    let d2 = dx * dx + dy * dy;
    let along = gx * dx + gy * dy;
    let across = gx * dy - gy * dx;
    if (along <= 0) {
        return gx * gx + gy * gy < clear * clear;
    }
    if (along >= (d2 << 10u)) {
        let ux = gx - (dx << 10u);
        let uy = gy - (dy << 10u);
        return ux * ux + uy * uy < clear * clear;
    }
    return across * across < clear * clear * d2;
}

// src/oracle.rs `taken`: does a robot of the game other than `i` stand within `r` of (x, y) (Q10)?
fn oracle_taken(rbase: u32, i: u32, x: i32, y: i32, r: i32) -> bool {
    for (var j = 0u; j < 2u * TEAM_SIZE; j = j + 1u) {
        let dx = (robots[rbase + j].x >> 6u) - x;
        let dy = (robots[rbase + j].y >> 6u) - y;
        if (j != i && abs(dx) < r && abs(dy) < r && dx * dx + dy * dy < r * r) {
            return true;
        }
    }
    return false;
}

// src/oracle.rs `toward`
fn oracle_toward(heading: i32, vx: i32, vy: i32) -> vec2<i32> {
    let d = dir(trig_index(heading));
    let dot = d.x * vx + d.y * vy;
    let cross = d.x * vy - d.y * vx;
    if (dot <= 0 || 2 * abs(cross) > dot) {
        if (cross >= 0) {
            return vec2<i32>(-VAL_ONE, VAL_ONE);
        }
        return vec2<i32>(VAL_ONE, -VAL_ONE);
    }
    let turn = clamp(cross / max(dot >> 12u, 1), -VAL_ONE / 2, VAL_ONE / 2);
    let base = VAL_ONE - abs(turn);
    return vec2<i32>(base - turn, base + turn);
}

// src/oracle.rs `steer`: robot i (of the game's robots from rbase) following field f.
fn oracle(g: Game, rbase: u32, i: u32, f: u32) -> vec2<i32> {
    let head = bitcast<vec4<u32>>(worlds_and_nets[dispatch.fields_at + f]);
    let first = head.x;
    let stride = i32(head.y);
    let team = i / params.team_size;
    let opp = 1u - team;
    let rx = robots[rbase + i].x;
    let ry = robots[rbase + i].y;
    let cx = rx >> 16u;
    let cy = ry >> 16u;
    let here = (cy + 1) * stride + cx + 1;
    let ex = (rx >> 6u) - (cx << 10u) - 512;
    let ey = (ry >> 6u) - (cy << 10u) - 512;
    let hv = oracle_at(first, here);
    var v: vec2<i32>;
    if (hv == 0u) {
        v = vec2<i32>((goals_x(g)[opp] >> 6u) - (rx >> 6u), (goals_y(g)[opp] >> 6u) - (ry >> 6u));
    } else {
        let ox = (cx << 10u) + 512;
        let oy = (cy << 10u) + 512;
        let gx = (goals_x(g)[team] >> 6u) - ox;
        let gy = (goals_y(g)[team] >> 6u) - oy;
        let clear = params.robot_radius + params.goal_radius + ORACLE_GOAL_MARGIN;
        var neighbours = ORACLE_NEIGHBOURS;
        var found = false;
        var bx = 0;
        var by = 0;
        var bd = hv;
        for (var q = 0u; q < 8u; q = q + 1u) {
            let dx = neighbours[q].x;
            let dy = neighbours[q].y;
            let d = oracle_at(first, here + dy * stride + dx);
            let diagonal = dx != 0 && dy != 0;
            let cut = (diagonal && (oracle_at(first, here + dx) == ORACLE_WALL || oracle_at(first, here + dy * stride) == ORACLE_WALL))
                || oracle_passes_near(gx, gy, dx, dy, clear);
            if (d < bd && !cut && !oracle_taken(rbase, i, ox + (dx << 10u), oy + (dy << 10u), ORACLE_TAKEN)
                && !oracle_taken(rbase, i, ox + (dx << 9u), oy + (dy << 9u), ORACLE_IN_THE_WAY)) {
                found = true;
                bx = dx;
                by = dy;
                bd = d;
            }
        }
        if (!found) {
            return vec2<i32>(0, 0);
        }
        let d2 = bx * bx + by * by;
        let off = bx * ey - by * ex;
        let along = max(bx * ex + by * ey, 0);
        if (off * off > ORACLE_ON_LINE * ORACLE_ON_LINE * d2) {
            v = vec2<i32>(along * bx / d2 - ex, along * by / d2 - ey);
        } else {
            v = vec2<i32>((bx << 10u) - ex, (by << 10u) - ey);
        }
    }
    return oracle_toward(robots[rbase + i].heading, v.x, v.y);
}
