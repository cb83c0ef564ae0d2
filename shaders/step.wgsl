// A step in two passes (mirrors src/step.rs `step_game`): `think`, one invocation per robot,
// senses and runs the robot's controller and proposes a move; `resolve`, one invocation per game, applies
// the moves in parallel and the rules. Games that have ended are left alone.
//
// One step per dispatch pair, and one robot per invocation, also keep every invocation far below
// llvmpipe's limit of 65,535 loop iterations per shader invocation (beyond it llvmpipe silently ends
// loops early): a whole 8 v 8 step of capped networks in one invocation crossed it.

// The per-sector layout's sensing pass, before `think`: one invocation per (robot, sector).
@compute @workgroup_size(WORKGROUP)
fn sense_sectors(@builtin(global_invocation_id) gid: vec3<u32>) {
    let t = gid.x + gid.y * dispatch.sectors_per_row;
    if (t >= dispatch.n_robots * SECTORS) {
        return;
    }
    let r = t / SECTORS;
    let n = 2u * params.team_size;
    let gi = r / n;
    let g = games[gi];
    let i = r % n;
    if (g.outcome != RUNNING || controllers(g)[i / params.team_size] == CTRL_IDLE) {
        return;
    }
    sense_sector(g, gi * n, i, t % SECTORS, dispatch.n_robots + t);
}

@compute @workgroup_size(WORKGROUP)
fn think(@builtin(global_invocation_id) gid: vec3<u32>) {
    let r = gid.x + gid.y * dispatch.robots_per_row;
    if (r >= dispatch.n_robots) {
        return;
    }
    let k = params.team_size;
    let n = 2u * k;
    let gi = r / n;
    let i = r % n;
    let g = games[gi];
    if (g.outcome != RUNNING) {
        return;
    }
    let rbase = gi * n;
    let team = i / k;
    let ctrl = controllers(g)[team];
    var m = vec2<i32>(0, 0);
    var sat = 0;
    if (ctrl != CTRL_IDLE) {
        // SECTOR_LAYOUT (from specialise): `sense_sectors` sensed, `think` reads its readings; compiled
        // in, so that each layout's `think` holds only its own sensing (llvmpipe runs both sides of a
        // branch, masked)
        if (SECTOR_LAYOUT) {
            // sectors 2q and 2q + 1 (sense.wgsl `sense_sector`'s elements) give word q of each class's
            // readings (class c's in words c·15 + q, layout.wgsl)
            let at = dispatch.n_robots + r * SECTORS;
            for (var q = 0u; q < SECTORS / 2u; q = q + 1u) {
                let a = scratch[at + 2u * q];
                let b = scratch[at + 2u * q + 1u];
                let lo = vec4<i32>(a.x, a.x >> 16u, a.y, a.y >> 16u) & vec4<i32>(0xffff);
                let hi = vec4<i32>(b.x, b.x >> 16u, b.y, b.y >> 16u) & vec4<i32>(0xffff);
                let w = lo | (hi << vec4<u32>(16u));
                vals[q] = w.x;
                vals[SECTORS / 2u + q] = w.y;
                vals[SECTORS + q] = w.z;
                vals[3u * SECTORS / 2u + q] = w.w;
                vals[2u * SECTORS + q] = a.z | (b.z << 16u);
            }
        } else {
            sense(g, rbase, i);
        }
        vals[N_READINGS - PACKED_READINGS] = VAL_ONE;
        if (ctrl == CTRL_KB) {
            m = kb();
        } else if (ctrl >= CTRL_ORACLE) {
            m = oracle(g, rbase, i, ctrl - CTRL_ORACLE);
        } else {
            let idx = ctrl - CTRL_NET;
            let s = net_hidden(idx) + N_OUTPUTS;
            // this robot's slice of the game's activations: red's robots first, then green's
            var at = g.act_offset + (i % k) * s;
            if (team == 1u && is_net(g.controller[0])) {
                at = at + k * (net_hidden(g.controller[0] - CTRL_NET) + N_OUTPUTS);
            }
            for (var j = 0u; j < s; j = j + 1u) {
                vals[NEURONS_AT + j] = acts[at + j];
            }
            vals[NEURONS_AT + s] = role_value(i % k, k);
            let out = eval_net(idx);
            for (var j = 0u; j < s; j = j + 1u) {
                acts[at + j] = vals[NEURONS_AT + j];
            }
            sat = out.z;
            m = out.xy;
        }
    }
    let p = propose(robots[rbase + i], m.x, m.y);
    scratch[r] = vec4<i32>(p, sat);
}

@compute @workgroup_size(WORKGROUP)
fn resolve(@builtin(global_invocation_id) gid: vec3<u32>) {
    let gi = gid.x + gid.y * dispatch.games_per_row;
    if (gi >= dispatch.n_games) {
        return;
    }
    let g = games[gi];
    if (g.outcome != RUNNING) {
        return;
    }
    let rbase = gi * 2u * TEAM_SIZE;
    var pr: array<vec3<i32>, MAX_ROBOTS>;
    var saturated = vec2<u32>(g.saturated[0], g.saturated[1]);
    for (var i = 0u; i < 2u * TEAM_SIZE; i = i + 1u) {
        let q = scratch[rbase + i];
        pr[i] = q.xyz;
        if (q.w != 0) {
            saturated[i / TEAM_SIZE] = 1u;
        }
    }
    let after = resolve_step(g, rbase, &pr);
    // what a step changes (each field stored is a loop over the lanes on llvmpipe)
    games[gi].step = after.x;
    games[gi].outcome = after.y;
    games[gi].capture_step = after.z;
    games[gi].saturated = array<u32, 2>(saturated.x, saturated.y);
}

// Mirrors src/game.rs `Batch::outcomes`: the record of each game (src/layout.rs `Outcome`: outcome,
// step, capture step, flags, then per team the best distance record and the nearest approach), all
// that is read back for fitness. Written as scratch elements 2·gi and 2·gi + 1, over the proposals of
// the last step, which `resolve` has used (a game has at least two robots, so the records fit).
@compute @workgroup_size(WORKGROUP)
fn summarize(@builtin(global_invocation_id) gid: vec3<u32>) {
    let gi = gid.x + gid.y * dispatch.games_per_row;
    if (gi >= dispatch.n_games) {
        return;
    }
    let k = params.team_size;
    var flags = 0u;
    var best = vec2<i32>(0, 0);
    var near = vec2<i32>(0, 0);
    for (var t = 0u; t < 2u; t = t + 1u) {
        var b = 0;
        var d = robots[gi * 2u * k + t * k].goal_d2;
        var stuck = 0u;
        for (var i = 0u; i < k; i = i + 1u) {
            let rb = robots[gi * 2u * k + t * k + i];
            b = max(b, rb.max_d2);
            d = min(d, rb.goal_d2);
            stuck = stuck | rb.stuck;
        }
        best[t] = b;
        near[t] = d;
        flags = flags | (select(0u, 1u, games[gi].saturated[t] != 0u) << t) | (select(0u, 4u, stuck != 0u) << t);
    }
    scratch[2u * gi] = bitcast<vec4<i32>>(vec4<u32>(games[gi].outcome, games[gi].step, games[gi].capture_step, flags));
    scratch[2u * gi + 1u] = vec4<i32>(best, near);
}
