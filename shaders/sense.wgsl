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
        if (cell(u32(at)) != 0u) {
            return exact_div(s << 14u, select(ay, ax, take_x));
        }
        sx = sx + select(0, 1024, take_x);
        sy = sy + select(1024, 0, take_x);
    }
    return range; // not reached: the wall border stops every ray
}

// Four rays at once, each giving exactly what `march` gives: a SIMD lane then has four independent
// walks in flight (their loads and multiplies overlap, where one walk waits on each load), and adjacent
// rays of one robot have similar lengths, so few steps are wasted on the shorter ones. Measured on
// llvmpipe (1,000 games): one ray at a time 0.65, two 0.80, four 0.83, four with this lean state 0.99 M
// robot-steps/s (docs/PERFORMANCE.md). `sense_sector` keeps the one-ray `march`.
fn march4(w: WorldHeader, px: i32, py: i32, dx: vec4<i32>, dy: vec4<i32>, range: i32) -> vec4<i32> {
    let cx = px >> 10u;
    let cy = py >> 10u;
    let zero = vec4<i32>(0);
    let ax = abs(dx);
    let ay = abs(dy);
    let step_x = select(select(zero, vec4<i32>(-1), dx < zero), vec4<i32>(1), dx > zero);
    let step_y = select(select(zero, vec4<i32>(-1), dy < zero), vec4<i32>(1), dy > zero) * i32(w.stride);
    var at = vec4<i32>(cell_index(w, cx, cy));
    var sx = select(vec4<i32>(px - (cx << 10u)), vec4<i32>(((cx + 1) << 10u) - px), dx > zero);
    var sy = select(vec4<i32>(py - (cy << 10u)), vec4<i32>(((cy + 1) << 10u) - py), dy > zero);
    // a crossing at s lies beyond the range when s·2^14 >= range·|d|, i.e. s >= ceil(range·|d| / 2^14)
    let mx = (range * ax + 16383) >> vec4<u32>(14u);
    let my = (range * ay + 16383) >> vec4<u32>(14u);
    // The CPU's test `sx·|dy| <= sy·|dx|` (x is crossed next, ties to x) as one running difference
    // e = sx·|dy| - sy·|dx|, moved by a constant per step (|e| < 2^29, docs/NUMERICS.md). e = 1 for
    // |dx| = 0 keeps x from being taken (it never changes then), and for |dy| = 0, e = -sy·|dx| <= 0
    // takes x every step: the CPU's two special cases.
    var e = select(sx * ay - sy * ax, vec4<i32>(1), ax == zero);
    let de_x = ay * 1024;
    let de_y = ax * 1024;
    var last_x = vec4<bool>(false);
    // Each step tests the cell the ray is in (the robot's own cell is never a wall) and, unless it is a
    // wall or the next crossing is beyond the range, crosses into the next one. A ray that stops stays
    // where it is. Fewer values per ray than `march`, which keeps four rays in the registers.
    loop {
        let take_x = e <= zero;
        let open = vec4<u32>(cell(u32(at.x)), cell(u32(at.y)), cell(u32(at.z)), cell(u32(at.w))) == vec4<u32>(0u);
        let go = open & (select(sy, sx, take_x) < select(my, mx, take_x));
        if (!any(go)) {
            break;
        }
        at = select(at, at + select(step_y, step_x, take_x), go);
        sx = select(sx, sx + 1024, go & take_x);
        sy = select(sy, sy + 1024, go & !take_x);
        e = select(e, e + select(-de_y, de_x, take_x), go);
        last_x = select(last_x, take_x, go);
    }
    // a ray that stopped in a wall entered it at the boundary of its last step, 1024 before its s now
    let s = select(sy, sx, last_x) - 1024;
    // (|d| along the axis taken, never 0 for a ray that stopped in a wall; 1 keeps the others' unused
    // quotients finite)
    let a = max(select(ay, ax, last_x), vec4<i32>(1));
    let wall = vec4<u32>(cell(u32(at.x)), cell(u32(at.y)), cell(u32(at.z)), cell(u32(at.w))) != vec4<u32>(0u);
    let t = vec4<i32>(exact_div(s.x << 14u, a.x), exact_div(s.y << 14u, a.y), exact_div(s.z << 14u, a.z), exact_div(s.w << 14u, a.w));
    return select(vec4<i32>(range), t, wall);
}

// Distance to the circle ahead along the ray, or -1. Without branches, as march: |cr| < 31·1024, so
// cr·cr < 2^30, and the square root is only used when r·r - cr·cr > 0.
fn circle_hit(wx: i32, wy: i32, r: i32, dx: i32, dy: i32) -> i32 {
    let b = (wx * dx + wy * dy) >> 14u;
    let cr = (wx * dy - wy * dx) >> 14u;
    let t = max(b - isqrt(max(r * r - cr * cr, 0)), 0);
    return select(-1, t, b > 0 && abs(cr) < r);
}

// circle_hit for a direction packed as (dx << 16) | (dy & 0xffff)
fn circle_hit_packed(wx: i32, wy: i32, r: i32, d: i32) -> i32 {
    return circle_hit(wx, wy, r, d >> 16u, (d << 16u) >> 16u);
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
    // (mn << 12) < 2^27 and z <= 4096: exact_div's bounds; no vector integer division
    let z = exact_div(mn << 12u, mx);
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
fn seen_circle(g: Game, rbase: u32, me: u32, j: u32, px: i32, py: i32, hc: i32, hs: i32, k: u32, radii: vec2<i32>, range: i32) -> vec4<i32> {
    let n = 2u * k;
    let team = me / k;
    var cx: i32;
    var cy: i32;
    var r: i32;
    var cls: i32;
    if (j < n) {
        cx = robots[rbase + j].x >> 6u;
        cy = robots[rbase + j].y >> 6u;
        r = radii.x;
        cls = select(2, 1, (j >= k) == (team == 1u));
    } else {
        let side = select(1u - team, team, j == n);
        cx = g.goal_x[side] >> 6u;
        cy = g.goal_y[side] >> 6u;
        r = radii.y;
        cls = select(4, 3, j == n);
    }
    let wx = cx - px;
    let wy = cy - py;
    let reach = range + r;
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
    let radii = vec2<i32>(params.robot_radius, params.goal_radius);
    let inv_range = params.inv_range;
    let w = worlds[g.world];
    let rb = robots[rbase + me];
    let px = rb.x >> 6u;
    let py = rb.y >> 6u;
    let hk = trig_index(rb.heading);
    let hc = tab(hk);
    let hs = tab(SIN_AT + hk);

    // vals[0..150] arrives zeroed (think's fresh array): a reading of 0 is "nothing in range". A reading
    // falls as the distance grows, so the reading of the nearest hit is the largest of the hits'
    // readings: each sector's wall reading is written once, circle hits keep the maximum, and the CPU's
    // minimum distances converted at the end give the same numbers without a pass over all 150.
    // Every ray's wall distance first, then each circle against the rays near its bearing only, as the
    // CPU's culled search (circles in the same order: robots, own goal, opponent goal).
    let n_rays = params.n_rays;
    // each ray's direction packed in one word (|dx|, |dy| <= 2^14 fit 16 signed bits): one store per
    // ray instead of two, and private arrays are memory on llvmpipe
    var ray_d: array<i32, 120>;
    var ray_tw: array<i32, 120>;
    let rps = params.rays_per_sector;
    // rays four at a time; st gathers the sector being swept (see wall_ray). n_rays = 30 · rps is even:
    // 30 or 90 rays leave two in the last group, and its other two walk the last ray again, unused.
    var st = vec3<i32>(0, 0, range);
    let irps = i32(rps);
    for (var i = 0u; i < n_rays; i = i + 4u) {
        let j = min(vec4<u32>(i, i + 1u, i + 2u, i + 3u), vec4<u32>(n_rays - 1u));
        let dk = vec4<u32>(trig_index(rb.heading + ray_offset(j.x)), trig_index(rb.heading + ray_offset(j.y)), trig_index(rb.heading + ray_offset(j.z)), trig_index(rb.heading + ray_offset(j.w)));
        let dx = vec4<i32>(tab(dk.x), tab(dk.y), tab(dk.z), tab(dk.w));
        let dy = vec4<i32>(tab(SIN_AT + dk.x), tab(SIN_AT + dk.y), tab(SIN_AT + dk.z), tab(SIN_AT + dk.w));
        let tw = march4(w, px, py, dx, dy, range);
        let d = (dx << vec4<u32>(16u)) | (dy & vec4<i32>(0xffff));
        ray_d[i] = d.x;
        ray_d[i + 1u] = d.y;
        ray_tw[i] = tw.x;
        ray_tw[i + 1u] = tw.y;
        wall_ray(tw.x, &st, vals, irps, range, inv_range);
        wall_ray(tw.y, &st, vals, irps, range, inv_range);
        if (i + 2u < n_rays) {
            ray_d[i + 2u] = d.z;
            ray_d[i + 3u] = d.w;
            ray_tw[i + 2u] = tw.z;
            ray_tw[i + 3u] = tw.w;
            wall_ray(tw.z, &st, vals, irps, range, inv_range);
            wall_ray(tw.w, &st, vals, irps, range, inv_range);
        }
    }
    // the sector of ray i is i / rps: an f32 quotient of integers below 2^24 is correctly rounded, so
    // exact at multiples of rps and at least 1/rps short of the next integer elsewhere
    let per_sector = f32(rps);
    // each circle as it is found, not gathered into arrays first: private arrays are memory on llvmpipe
    for (var jc = 0u; jc < n + 2u; jc = jc + 1u) {
        if (jc == me) {
            continue;
        }
        let c = seen_circle(g, rbase, me, jc, px, py, hc, hs, k, radii, range);
        if (c.w < 0) {
            continue;
        }
        let wx = c.x;
        let wy = c.y;
        let r = c.z;
        let base = u32(c.w) * SECTORS;
        // the rays that meet a circle are one run of consecutive rays around its bearing: find one near
        // the estimated bearing, then extend the run both ways until a ray misses (mirrors the CPU)
        let rel = ((approx_atan2(wy, wx) - rb.heading + 32768) & 0xffff) - 32768;
        let centre = clamp(((rel + 16384) * i32(n_rays)) >> 15u, 0, i32(n_rays) - 1);
        var j = -1;
        for (var i = max(centre - 2, 0); i <= min(centre + 2, i32(n_rays) - 1); i = i + 1) {
            if (circle_hit_packed(wx, wy, r, ray_d[i]) >= 0) {
                j = i;
                break;
            }
        }
        if (j < 0) {
            continue;
        }
        // down from j (j included), then up from j + 1: two loops, not one over both directions, which
        // measured ~2 % slower on lavapipe (0.433 against 0.442 M robot-steps/s, medians of 3)
        let cc = vec4<i32>(wx, wy, r, i32(base));
        for (var i = j; i >= 0; i = i - 1) {
            if (!circle_ray(cc, i, ray_d[i], ray_tw[i], per_sector, range, inv_range, vals)) {
                break;
            }
        }
        for (var i = j + 1; i < i32(n_rays); i = i + 1) {
            if (!circle_ray(cc, i, ray_d[i], ray_tw[i], per_sector, range, inv_range, vals)) {
                break;
            }
        }
    }
}

// Ray i (packed direction d, wall at tw) against circle c = (wx, wy, r, class · 30): false where it
// misses, which ends the circle's run; a hit nearer than the wall raises its (class, sector) reading.
fn circle_ray(c: vec4<i32>, i: i32, d: i32, tw: i32, per_sector: f32, range: i32, inv_range: i32, vals: ptr<function, array<i32, 409>>) -> bool {
    let tc = circle_hit_packed(c.x, c.y, c.z, d);
    if (tc >= 0 && tc < tw) {
        let slot = u32(c.w) + u32(f32(i) / per_sector);
        (*vals)[slot] = max((*vals)[slot], reading(tc, range, inv_range));
    }
    return tc >= 0;
}

// One ray's wall distance into the sector being swept, st = (sector, its rays so far, nearest wall):
// the sector's reading is written once, when its last ray is in (rays come in order, rps to a sector).
fn wall_ray(tw: i32, st: ptr<function, vec3<i32>>, vals: ptr<function, array<i32, 409>>, rps: i32, range: i32, inv_range: i32) {
    var s = *st;
    s.z = min(s.z, tw);
    s.y = s.y + 1;
    if (s.y == rps) {
        (*vals)[u32(s.x)] = reading(s.z, range, inv_range);
        s = vec3<i32>(s.x + 1, 0, range);
    }
    *st = s;
}

// Mirrors the CPU's conversion (src/sense.rs): (R - b)/R in Q12, 0 at or beyond the range.
fn reading(b: i32, range: i32, inv_range: i32) -> i32 {
    return select(0, ((range - b) * inv_range) >> 16u, b < range);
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
    let radii = vec2<i32>(params.robot_radius, params.goal_radius);
    let inv_range = params.inv_range;
    let w = worlds[g.world];
    let rb = robots[rbase + me];
    let px = rb.x >> 6u;
    let py = rb.y >> 6u;
    let hk = trig_index(rb.heading);
    let hc = tab(hk);
    let hs = tab(SIN_AT + hk);
    var best = array<i32, 5>(range, range, range, range, range);
    let rps = params.rays_per_sector;
    var ray_dx: array<i32, 4>;
    var ray_dy: array<i32, 4>;
    var ray_wall: array<i32, 4>;
    for (var q = 0u; q < rps; q = q + 1u) {
        let dk = trig_index(rb.heading + ray_offset(sector * rps + q));
        ray_dx[q] = tab(dk);
        ray_dy[q] = tab(SIN_AT + dk);
        ray_wall[q] = march(w, px, py, ray_dx[q], ray_dy[q], range);
        best[0] = min(best[0], ray_wall[q]);
    }
    for (var j = 0u; j < n + 2u; j = j + 1u) {
        if (j == me) {
            continue;
        }
        let c = seen_circle(g, rbase, me, j, px, py, hc, hs, k, radii, range);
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
        readings[out + c * SECTORS + sector] = reading(b, range, inv_range);
    }
}
