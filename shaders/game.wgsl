// Mirrors src/game.rs: proposed moves, collision refusal, capture, stuck windows, distance records.

fn circle_hits_wall(w: WorldHeader, cx: i32, cy: i32, r: i32) -> bool {
    let x0 = (cx - r) >> 10u;
    let x1 = (cx + r) >> 10u;
    let y0 = (cy - r) >> 10u;
    let y1 = (cy + r) >> 10u;
    for (var gy = y0; gy <= y1; gy = gy + 1) {
        for (var gx = x0; gx <= x1; gx = gx + 1) {
            if (wall_at(w, gx, gy)) {
                let dx = cx - clamp(cx, gx << 10u, (gx + 1) << 10u);
                let dy = cy - clamp(cy, gy << 10u, (gy + 1) << 10u);
                if (dx * dx + dy * dy < r * r) {
                    return true;
                }
            }
        }
    }
    return false;
}

fn closer_than(ax: i32, ay: i32, bx: i32, by: i32, dist: i32) -> bool {
    let dx = ax - bx;
    let dy = ay - by;
    return abs(dx) < dist && abs(dy) < dist && dx * dx + dy * dy < dist * dist;
}

fn propose(r: Robot, left: i32, right: i32) -> vec3<i32> {
    let vl = (left * params.wheel_speed) >> 12u;
    let vr = (right * params.wheel_speed) >> 12u;
    let v = (vl + vr) >> 1u;
    let k = trig_index(r.heading);
    let d = dir(k);
    let nx = r.x + ((v * d.x) >> 14u);
    let ny = r.y + ((v * d.y) >> 14u);
    let nh = (r.heading + (((vr - vl) * params.rot_mul) >> 16u)) & 65535;
    return vec3<i32>(nx, ny, nh);
}

// `robots` and `games` are storage buffers: on llvmpipe each load or store of one field is a loop over
// the SIMD lanes, so the pass reads every robot's position once (into `at`) and writes back only the
// fields a step changes. The loops run to the constant 2·TEAM_SIZE (specialise), so that the compiler
// may unroll the small ones.
// Returns the game's new step, outcome and capture step.
fn resolve_step(g: Game, rbase: u32, pr: ptr<function, array<vec3<i32>, MAX_ROBOTS>>) -> vec3<u32> {
    const N = 2u * TEAM_SIZE;
    let r = params.robot_radius;
    let two_r = 2 * r;
    let goal_clear = r + params.goal_radius;
    let w = world(g.world);
    let goal_x = goals_x(g);
    let goal_y = goals_y(g);
    // this step's positions, before the moves (Q16)
    var at: array<vec2<i32>, MAX_ROBOTS>;
    for (var i = 0u; i < N; i = i + 1u) {
        at[i] = vec2<i32>(robots[rbase + i].x, robots[rbase + i].y);
    }
    var accept: array<bool, MAX_ROBOTS>;
    for (var i = 0u; i < N; i = i + 1u) {
        let nx = (*pr)[i].x >> 6u;
        let ny = (*pr)[i].y >> 6u;
        var ok = !circle_hits_wall(w, nx, ny, r);
        for (var t = 0u; t < 2u; t = t + 1u) {
            ok = ok && !closer_than(nx, ny, goal_x[t] >> 6u, goal_y[t] >> 6u, goal_clear);
        }
        for (var j = 0u; j < N; j = j + 1u) {
            if (j != i) {
                ok = ok && !closer_than(nx, ny, at[j].x >> 6u, at[j].y >> 6u, two_r);
                ok = ok && !closer_than(nx, ny, (*pr)[j].x >> 6u, (*pr)[j].y >> 6u, two_r);
            }
        }
        accept[i] = ok;
    }
    let step = g.step + 1u;
    let window_ends = step % params.stuck_window == 0u;
    var captured = vec2<bool>(false, false);
    for (var i = 0u; i < N; i = i + 1u) {
        let ri = rbase + i;
        var p = at[i];
        if (accept[i]) {
            p = (*pr)[i].xy;
            robots[ri].x = p.x;
            robots[ri].y = p.y;
        }
        robots[ri].heading = (*pr)[i].z;
        let team = i / TEAM_SIZE;
        let opp = 1u - team;
        if (closer_than(p.x >> 6u, p.y >> 6u, goal_x[opp] >> 6u, goal_y[opp] >> 6u, params.capture_radius)) {
            captured[team] = true;
        }
        let dx = (p.x >> 10u) - (robots[ri].start_x >> 10u);
        let dy = (p.y >> 10u) - (robots[ri].start_y >> 10u);
        let d2 = dx * dx + dy * dy;
        if (d2 > robots[ri].max_d2) {
            robots[ri].max_d2 = d2;
        }
        let gx = (p.x >> 10u) - (goal_x[opp] >> 10u);
        let gy = (p.y >> 10u) - (goal_y[opp] >> 10u);
        let g2 = gx * gx + gy * gy;
        if (g2 < robots[ri].goal_d2) {
            robots[ri].goal_d2 = g2;
        }
        if (window_ends) {
            let ax = (p.x >> 10u) - (robots[ri].anchor_x >> 10u);
            let ay = (p.y >> 10u) - (robots[ri].anchor_y >> 10u);
            if (ax * ax + ay * ay < params.stuck_d2) {
                robots[ri].stuck = 1u;
            }
            robots[ri].anchor_x = p.x;
            robots[ri].anchor_y = p.y;
        }
    }
    var outcome = RUNNING;
    if (captured.x && captured.y) {
        outcome = DRAW;
    } else if (captured.x) {
        outcome = RED_WINS;
    } else if (captured.y) {
        outcome = GREEN_WINS;
    } else if (step >= params.max_steps) {
        outcome = DRAW;
    }
    return vec3<u32>(step, outcome, select(g.capture_step, step, captured.x != captured.y));
}
