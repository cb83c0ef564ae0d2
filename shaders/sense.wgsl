// Mirrors src/sense.rs: `sense` searches each circle's rays around its bearing as the CPU does;
// `sense_sector` tests every ray of its sector against every circle (the CPU's `cull: false`, which gives
// the same readings, tested in tests/sensing.rs).

fn cell_index(w: WorldHeader, x: i32, y: i32) -> i32 {
    return i32(w.cell_offset) + (y + 1) * i32(w.stride) + x + 1;
}

// floor(num / den) for 0 <= num < 2^30, 0 < den, num / den < 2^15 (march's hit distances stay below the
// range): an f32 quotient is within one of the truth and is corrected. Vector integer division does not
// exist on the CPUs that run lavapipe: LLVM splits it into one scalar division per lane.
fn exact_div(num: i32, den: i32) -> i32 {
    var q = i32(f32(num) / f32(den));
    if (q * den > num) {
        q = q - 1;
    }
    if ((q + 1) * den <= num) {
        q = q + 1;
    }
    return q;
}

fn march(w: WorldHeader, px: i32, py: i32, dx: i32, dy: i32, range: i32) -> i32 {
    let cx = px >> 10u;
    let cy = py >> 10u;
    let ax = abs(dx);
    let ay = abs(dy);
    let step_x = select(select(0, -1, dx < 0), 1, dx > 0);
    let step_y = select(select(0, -1, dy < 0), 1, dy > 0) * i32(w.stride);
    var at = cell_index(w, cx, cy);
    var sx = select(px - (cx << 10u), ((cx + 1) << 10u) - px, dx > 0);
    var sy = select(py - (cy << 10u), ((cy + 1) << 10u) - py, dy > 0);
    let lim_x = range * ax;
    let lim_y = range * ay;
    // the CPU's two branches as one, with selects: SIMD lanes that take different axes then share
    // one gather instead of running both branches masked
    loop {
        let take_x = ax != 0 && (ay == 0 || sx * ay <= sy * ax);
        let s = select(sy, sx, take_x);
        if ((s << 14u) >= select(lim_y, lim_x, take_x)) {
            return range;
        }
        at = at + select(step_y, step_x, take_x);
        if (cells[at] != 0u) {
            return exact_div(s << 14u, select(ay, ax, take_x));
        }
        sx = sx + select(0, 1024, take_x);
        sy = sy + select(1024, 0, take_x);
    }
    return range; // not reached: the wall border stops every ray
}

// Distance to the circle ahead along the ray, or -1. Without branches, as march: |cr| < 31·1024, so
// cr·cr < 2^30, and the square root is only used when r·r - cr·cr > 0.
fn circle_hit(wx: i32, wy: i32, r: i32, dx: i32, dy: i32) -> i32 {
    let b = (wx * dx + wy * dy) >> 14u;
    let cr = (wx * dy - wy * dx) >> 14u;
    let t = max(b - isqrt(max(r * r - cr * cr, 0)), 0);
    return select(-1, t, b > 0 && abs(cr) < r);
}

// Mirrors sense::approx_atan2: atan2(y, x) in binary-angle units (65536 a turn), error below 0.3°. Only
// chooses where the search for a circle's rays starts, never a result. |x|, |y| < 2^15 here.
fn approx_atan2(y: i32, x: i32) -> i32 {
    if (x == 0 && y == 0) {
        return 0;
    }
    let ax = abs(x);
    let ay = abs(y);
    let mn = min(ax, ay);
    let mx = max(ax, ay);
    let z = (mn << 12u) / mx;
    var a = ((8192 * z) >> 12u) + ((2848 * ((z * (4096 - z)) >> 12u)) >> 12u);
    if (ay > ax) {
        a = 16384 - a;
    }
    if (x < 0) {
        a = 32768 - a;
    }
    return select(a, -a, y < 0);
}

// Circle j of robot me's view (robots 0..2k, then its own goal, then the opponent's) as (wx, wy, r,
// class) relative to the robot, class -1 when it is out of range or behind the robot (mirrors the CPU's
// `consider`). j == me is not asked.
fn seen_circle(g: Game, rbase: u32, me: u32, j: u32, px: i32, py: i32, hc: i32, hs: i32) -> vec4<i32> {
    let k = params.team_size;
    let n = 2u * k;
    let team = me / k;
    var cx: i32;
    var cy: i32;
    var r: i32;
    var cls: i32;
    if (j < n) {
        cx = robots[rbase + j].x >> 6u;
        cy = robots[rbase + j].y >> 6u;
        r = params.robot_radius;
        cls = select(2, 1, (j >= k) == (team == 1u));
    } else {
        let side = select(1u - team, team, j == n);
        cx = g.goal_x[side] >> 6u;
        cy = g.goal_y[side] >> 6u;
        r = params.goal_radius;
        cls = select(4, 3, j == n);
    }
    let wx = cx - px;
    let wy = cy - py;
    let reach = params.range + r;
    let out = abs(wx) >= reach || abs(wy) >= reach || wx * wx + wy * wy >= reach * reach;
    // behind the robot's lateral line by more than r: outside the 180° field of view
    let behind = ((wx * hc + wy * hs) >> 14u) <= -r;
    return vec4<i32>(wx, wy, r, select(cls, -1, out || behind));
}

// Fill vals[0..150] with robot `me`'s readings (classes: 0 wall, 1 teammate, 2 opponent, 3 own goal,
// 4 opponent goal; reading index class * 30 + sector).
fn sense(g: Game, rbase: u32, me: u32, vals: ptr<function, array<i32, 409>>) {
    let k = params.team_size;
    let n = 2u * k;
    let range = params.range;
    let w = worlds[g.world];
    let rb = robots[rbase + me];
    let px = rb.x >> 6u;
    let py = rb.y >> 6u;
    let hk = trig_index(rb.heading);
    let hc = tables[hk];
    let hs = tables[SIN_AT + hk];

    var cwx: array<i32, 18>;
    var cwy: array<i32, 18>;
    var cr: array<i32, 18>;
    var cclass: array<u32, 18>;
    var ns = 0u;
    for (var j = 0u; j < n + 2u; j = j + 1u) {
        if (j == me) {
            continue;
        }
        let c = seen_circle(g, rbase, me, j, px, py, hc, hs);
        if (c.w < 0) {
            continue;
        }
        let wx = c.x;
        let wy = c.y;
        let r = c.z;
        let cls = u32(c.w);
        cwx[ns] = wx;
        cwy[ns] = wy;
        cr[ns] = r;
        cclass[ns] = cls;
        ns = ns + 1u;
    }

    // vals[0..150] first holds the nearest distance per (class, sector), then the reading
    for (var s = 0u; s < 150u; s = s + 1u) {
        (*vals)[s] = range;
    }
    // every ray's wall distance first (the sector of ray i is i / rays_per_sector, counted rather than
    // divided), then each circle against the rays near its bearing only, as the CPU's culled search
    let n_rays = params.n_rays;
    var ray_dx: array<i32, 120>;
    var ray_dy: array<i32, 120>;
    var ray_tw: array<i32, 120>;
    var ray_sector: array<u32, 120>;
    var sector = 0u;
    var in_sector = 0u;
    for (var i = 0u; i < n_rays; i = i + 1u) {
        if (in_sector == params.rays_per_sector) {
            sector = sector + 1u;
            in_sector = 0u;
        }
        in_sector = in_sector + 1u;
        let dk = trig_index(rb.heading + ray_offsets[i]);
        let dx = tables[dk];
        let dy = tables[SIN_AT + dk];
        let tw = march(w, px, py, dx, dy, range);
        ray_dx[i] = dx;
        ray_dy[i] = dy;
        ray_tw[i] = tw;
        ray_sector[i] = sector;
        (*vals)[sector] = min((*vals)[sector], tw);
    }
    for (var c = 0u; c < ns; c = c + 1u) {
        let wx = cwx[c];
        let wy = cwy[c];
        let r = cr[c];
        let base = cclass[c] * SECTORS;
        // the rays that meet a circle are one run of consecutive rays around its bearing: find one near
        // the estimated bearing, then extend the run both ways until a ray misses (mirrors the CPU)
        let rel = ((approx_atan2(wy, wx) - rb.heading + 32768) & 0xffff) - 32768;
        let centre = clamp(((rel + 16384) * i32(n_rays)) >> 15u, 0, i32(n_rays) - 1);
        var j = -1;
        for (var i = max(centre - 2, 0); i <= min(centre + 2, i32(n_rays) - 1); i = i + 1) {
            if (circle_hit(wx, wy, r, ray_dx[i], ray_dy[i]) >= 0) {
                j = i;
                break;
            }
        }
        if (j < 0) {
            continue;
        }
        // down from j (j included), then up from j + 1: two loops, not one over both directions, which
        // measured ~2 % slower on lavapipe (0.433 against 0.442 M robot-steps/s, medians of 3)
        for (var i = j; i >= 0; i = i - 1) {
            let tc = circle_hit(wx, wy, r, ray_dx[i], ray_dy[i]);
            if (tc < 0) {
                break;
            }
            if (tc < ray_tw[i]) {
                let slot = base + ray_sector[i];
                (*vals)[slot] = min((*vals)[slot], tc);
            }
        }
        for (var i = j + 1; i < i32(n_rays); i = i + 1) {
            let tc = circle_hit(wx, wy, r, ray_dx[i], ray_dy[i]);
            if (tc < 0) {
                break;
            }
            if (tc < ray_tw[i]) {
                let slot = base + ray_sector[i];
                (*vals)[slot] = min((*vals)[slot], tc);
            }
        }
    }
    for (var s = 0u; s < 150u; s = s + 1u) {
        let b = (*vals)[s];
        (*vals)[s] = select(0, ((range - b) * params.inv_range) >> 16u, b < range);
    }
}

// The other layout (CTF_GPU_SENSE=sector): robot `me`'s five readings in one sector, one invocation per
// (robot, sector), written to readings[robot * 150 + class * 30 + sector]. 30 times the invocations of
// `sense`, neighbouring lanes marching neighbouring rays: slower on llvmpipe (an invocation costs ~25 ns
// there even when empty), meant for hardware GPUs, where it has not been measured yet. Same readings:
// the same culls, the same march and circle tests, the same minima.
fn sense_sector(g: Game, rbase: u32, me: u32, sector: u32, out: u32) {
    let k = params.team_size;
    let n = 2u * k;
    let range = params.range;
    let w = worlds[g.world];
    let rb = robots[rbase + me];
    let px = rb.x >> 6u;
    let py = rb.y >> 6u;
    let hk = trig_index(rb.heading);
    let hc = tables[hk];
    let hs = tables[SIN_AT + hk];
    var best = array<i32, 5>(range, range, range, range, range);
    let rps = params.rays_per_sector;
    var ray_dx: array<i32, 4>;
    var ray_dy: array<i32, 4>;
    var ray_wall: array<i32, 4>;
    for (var q = 0u; q < rps; q = q + 1u) {
        let dk = trig_index(rb.heading + ray_offsets[sector * rps + q]);
        ray_dx[q] = tables[dk];
        ray_dy[q] = tables[SIN_AT + dk];
        ray_wall[q] = march(w, px, py, ray_dx[q], ray_dy[q], range);
        best[0] = min(best[0], ray_wall[q]);
    }
    for (var j = 0u; j < n + 2u; j = j + 1u) {
        if (j == me) {
            continue;
        }
        let c = seen_circle(g, rbase, me, j, px, py, hc, hs);
        if (c.w < 0) {
            continue;
        }
        let wx = c.x;
        let wy = c.y;
        let r = c.z;
        let cls = u32(c.w);
        for (var q = 0u; q < rps; q = q + 1u) {
            let tc = circle_hit(wx, wy, r, ray_dx[q], ray_dy[q]);
            if (tc >= 0 && tc < ray_wall[q]) {
                best[cls] = min(best[cls], tc);
            }
        }
    }
    for (var c = 0u; c < 5u; c = c + 1u) {
        let b = best[c];
        readings[out + c * SECTORS + sector] = select(0, ((range - b) * params.inv_range) >> 16u, b < range);
    }
}
