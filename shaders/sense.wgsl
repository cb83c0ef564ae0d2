// Mirrors src/sense.rs in its `CircleRays::Windows` form (the same readings as the CPU's culled search,
// tested in tests/sensing.rs): `sense` tests each seen circle against the rays of the groups in its
// window, `sense_sector` (the `CircleRays::All` form) every ray of its sector. TEAM_SIZE, N_RAYS and
// RAYS_PER_SECTOR are constants that src/backend/gpu/shader.rs `specialise` puts before the shader, for the
// batch being played.

// The index of cell (x, y)'s block in the table of quadrant (sx, sy) = (1 - 2·back_x, 1 - 2·back_y) of
// the world (src/backend/gpu/pack.rs `cell_blocks`), for 0 <= x <= width (sx = 1) or -1 <= x < width
// (sx = -1), likewise y.
fn block_at(w: WorldHeader, back_x: vec4<bool>, back_y: vec4<bool>, x: i32, y: i32) -> vec4<i32> {
    let stride = i32(w.stride);
    let table = i32(w.cell_offset) + (select(vec4<i32>(0), vec4<i32>(1), back_x) + select(vec4<i32>(0), vec4<i32>(2), back_y)) * (stride * (i32(w.height) + 1));
    let col = select(vec4<i32>(x), vec4<i32>(i32(w.width) - 1 - x), back_x);
    let row = select(vec4<i32>(y), vec4<i32>(i32(w.height) - 1 - y), back_y);
    return table + col + row * stride;
}

// Whether cell (x, y), -1 <= x <= width, -1 <= y <= height, is a wall: bit 0 of its block in a
// table that holds it.
fn wall_at(w: WorldHeader, x: i32, y: i32) -> bool {
    return (block(u32(block_at(w, vec4<bool>(x < 0), vec4<bool>(y < 0), x, y).x)) & 1u) != 0u;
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

// The CPU's `march` (src/sense.rs) for four rays at once, each giving exactly what it gives: a SIMD
// lane then has four independent walks in flight (their loads and multiplies overlap, where one walk
// waits on each load), and adjacent rays of one robot have similar lengths, so few steps are wasted on
// the shorter ones. Its state is three values a ray, so that four rays fit the registers.
// `sense_sector` walks its sector's (up to four) rays with it too.
fn march4(w: WorldHeader, px: i32, py: i32, dx: vec4<i32>, dy: vec4<i32>, range: i32) -> vec4<i32> {
    let cx = px >> 10u;
    let cy = py >> 10u;
    let zero = vec4<i32>(0);
    let ax = abs(dx);
    let ay = abs(dy);
    let sx0 = select(vec4<i32>(px - (cx << 10u)), vec4<i32>(((cx + 1) << 10u) - px), dx > zero);
    let sy0 = select(vec4<i32>(py - (cy << 10u)), vec4<i32>(((cy + 1) << 10u) - py), dy > zero);
    // A crossing at s lies beyond the range when s·2^14 >= range·|d|, i.e. s >= ceil(range·|d| / 2^14).
    // The crossings of an axis are at s0, s0 + 1024, …, and the walk takes them in the order of their
    // distance along the ray, so it stops for the range after exactly this many steps: the loop counts
    // them down instead of comparing s (docs/NUMERICS.md).
    let mx = (range * ax + 16383) >> vec4<u32>(14u);
    let my = (range * ay + 16383) >> vec4<u32>(14u);
    let within = max((mx - sx0 + 1023) >> vec4<u32>(10u), zero) + max((my - sy0 + 1023) >> vec4<u32>(10u), zero);
    // The CPU's test `sx·|dy| <= sy·|dx|` (x is crossed next, ties to x) as one running difference
    // e = sx·|dy| - sy·|dx|, moved by a constant per step (|e| < 2^29). e = 1 for |dx| = 0 keeps x from
    // being taken (it never changes then), and for |dy| = 0, e = -sy·|dx| <= 0 takes x every step: the
    // CPU's two special cases.
    let e0 = select(sx0 * ay - sy0 * ax, vec4<i32>(1), ax == zero);
    let de_x = ay * 1024;
    let de_y = ax * 1024;
    // The walk reads a block of 5 × 5 cells at a time from its quadrant's table (src/backend/gpu/pack.rs
    // `cell_blocks`): the block of the ray's cell, cell i + 5j of it i cells along the ray's x and j
    // along its y, so that each of the next four steps, whichever axis it takes, stays in it. `b` is the
    // ray's cell in the block, moved by 1 on an x step and 5 on a y step; the table is mirrored so that
    // the cell's index moves by 1 and stride. A ray with dx = 0 never steps on x (and one with dy = 0
    // never on y), so either table of that axis serves it.
    let stride = i32(w.stride);
    var at = block_at(w, dx < zero, dy < zero, cx, cy);
    var e = e0;
    // crossings left within the range at the start of the pass, and the x steps taken
    var left = within;
    var kx = zero;
    let nde_y = -de_y;
    // Whether each ray has stopped in a wall. Carried from pass to pass (a ray that stops in a wall
    // stays there: every later pass starts at that cell, bit 0 of its block) rather than read after the
    // loop from the last pass's block and cell: Mesa's GLSL compiler (llvmpipe through OpenGL, Mesa
    // 22.3) gives a value assigned afresh in every pass, read after the loop's `break`, the value of
    // the loop's first pass (docs/NUMERICS.md, "OpenGL"). Values carried across passes come out right.
    var wall = vec4<bool>(false);
    // Each pass loads the four rays' blocks and walks up to four steps in them: step s tests the cell
    // the ray is in (the robot's own cell is never a wall) and, unless it is a wall or s >= left (no
    // crossing left within the range), crosses into the next one; a ray that stops stays where it is,
    // its later steps in the pass change nothing (its cell stays a wall, or s only grows). e moves on
    // regardless: a ray that stopped never steps again. The fifth test, in the same block, tells
    // whether any ray goes on, so that no pass runs only to find that none does (llvmpipe would run its
    // steps masked). In the bench's games a ray takes 3.8 steps on average.
    loop {
        let blk = vec4<u32>(block(u32(at.x)), block(u32(at.y)), block(u32(at.z)), block(u32(at.w)));
        var b = zero;
        step4(&b, &e, open4(blk, b) & (left > zero), de_x, nde_y);
        step4(&b, &e, open4(blk, b) & (left > vec4<i32>(1)), de_x, nde_y);
        step4(&b, &e, open4(blk, b) & (left > vec4<i32>(2)), de_x, nde_y);
        step4(&b, &e, open4(blk, b) & (left > vec4<i32>(3)), de_x, nde_y);
        // the block's cell b is b = i + 5j with i, j < 5 (j = floor(b·13 / 64) for b < 25): the pass
        // took i steps on x and j on y, and the cell's index moves by i + j·stride
        let j = (b * 13) >> vec4<u32>(6u);
        kx = kx + b - 5 * j;
        left = left - (b - 4 * j);
        at = at + b + j * (stride - 5);
        // the ray's cell is bit b of its block
        wall = wall | !open4(blk, b);
        if (!any(!wall & (left > zero))) {
            break;
        }
    }
    let k = within - left;
    let ky = k - kx;
    // The last crossing taken on each axis; the walk's last step is the later of the two along the ray
    // (at a tie the walk took x first, so y was last). A ray that stopped in a wall entered it there.
    let xl = sx0 + (kx - 1) * 1024;
    let yl = sy0 + (ky - 1) * 1024;
    let last_x = (kx > zero) & ((ky == zero) | (xl * ay > yl * ax));
    // (at least 0: a ray that took no step has no last crossing, and its t is not used)
    let s = max(select(yl, xl, last_x), zero);
    let a = max(select(ay, ax, last_x), vec4<i32>(1));
    let t = vec4<i32>(exact_div(s.x << 14u, a.x), exact_div(s.y << 14u, a.y), exact_div(s.z << 14u, a.z), exact_div(s.w << 14u, a.w));
    return select(vec4<i32>(range), t, wall);
}

// Whether cell b of each ray's block is free of walls.
fn open4(blk: vec4<u32>, b: vec4<i32>) -> vec4<bool> {
    return ((blk >> vec4<u32>(b)) & vec4<u32>(1u)) == vec4<u32>(0u);
}

// One step of march4's four walks: across the next x crossing where e <= 0 (it comes first along the
// ray, ties to x), else the next y crossing. b, the ray's cell in its block, moves only where `go`; e
// moves on every ray (nde_y is -de_y).
fn step4(b: ptr<function, vec4<i32>>, e: ptr<function, vec4<i32>>, go: vec4<bool>, de_x: vec4<i32>, nde_y: vec4<i32>) {
    let take_x = *e <= vec4<i32>(0);
    *b = select(*b, *b + select(vec4<i32>(5), vec4<i32>(1), take_x), go);
    *e = *e + select(nde_y, de_x, take_x);
}

// The CPU's `circle_hit` for four rays at once against circle c = (wx, wy, r, r·r): the distance along
// each ray to the circle ahead, NO_HIT where a ray misses it. The same b and cr; the integer square root
// of v = r·r - cr·cr (|cr| clamped to r, so 0 <= v < 2^18 for r < 0.5 units, exact in f32) from an f32
// root: adding 1.5·2^23 and taking the bits rounds it to an integer (nearest, or toward zero, whichever
// the adapter's f32 addition does), which for a root within half a unit of the truth is the floor or
// one either side of it, then corrected to the floor in integers — src/fixed.rs `isqrt`'s result on
// every adapter. (Rounding and correcting in integers avoids the clamps naga puts on every f32 → i32
// conversion.)
// The bitcast comes right after the addition: NIR folds (x + m) - m for floats it may treat as
// inexact, so the rounding cannot be kept in f32: the results would change.
const NO_HIT: i32 = 0x7fffffff;
fn circle_hit4(c: vec4<i32>, dx: vec4<i32>, dy: vec4<i32>) -> vec4<i32> {
    let sh = vec4<u32>(14u);
    let b = (c.x * dx + c.y * dy) >> sh;
    let cr = (c.x * dy - c.y * dx) >> sh;
    let cc = min(abs(cr), vec4<i32>(c.z));
    let v = vec4<i32>(c.w) - cc * cc;
    var q = bitcast<vec4<i32>>(sqrt(vec4<f32>(v)) + vec4<f32>(12582912.0)) - vec4<i32>(0x4B400000);
    q = select(q, q - 1, q * q > v);
    q = select(q, q + 1, (q + 1) * (q + 1) <= v);
    let t = max(b - q, vec4<i32>(0));
    return select(vec4<i32>(NO_HIT), t, b > vec4<i32>(0) & abs(cr) < vec4<i32>(c.z));
}

// The circle of slot `q` of robot me's view as (wx, wy, r, r·r) relative to the robot, r = 0 (never
// hit) when it is out of range or behind the robot (the CPU's `consider`). The 2k + 1 slots, each of one
// class whatever the robot: its k - 1 teammates (me skipped), the k opponents, its own goal, the
// opponent goal. A slot's class is then a constant of the unrolled code (`$class` in specialise).
fn seen_slot(g: Game, rbase: u32, me: u32, q: u32, px: i32, py: i32, hc: i32, hs: i32) -> vec4<i32> {
    let team = me / TEAM_SIZE;
    var cx: i32;
    var cy: i32;
    var r: i32;
    if (q < 2u * TEAM_SIZE - 1u) {
        var j: u32;
        if (q < TEAM_SIZE - 1u) {
            j = team * TEAM_SIZE + q + select(0u, 1u, q >= me % TEAM_SIZE);
        } else {
            j = (1u - team) * TEAM_SIZE + q - (TEAM_SIZE - 1u);
        }
        cx = robots[rbase + j].x >> 6u;
        cy = robots[rbase + j].y >> 6u;
        r = params.robot_radius;
    } else {
        let side = select(1u - team, team, q == 2u * TEAM_SIZE - 1u);
        cx = goals_x(g)[side] >> 6u;
        cy = goals_y(g)[side] >> 6u;
        r = params.goal_radius;
    }
    let wx = cx - px;
    let wy = cy - py;
    let reach = params.range + r;
    let out = abs(wx) >= reach || abs(wy) >= reach || wx * wx + wy * wy >= reach * reach;
    // behind the robot's lateral line by more than r: outside the 180° field of view
    let behind = ((wx * hc + wy * hs) >> 14u) <= -r;
    let seen = select(r, 0, out || behind);
    return vec4<i32>(wx, wy, seen, seen * seen);
}

// The CPU's `group_window` (src/sense.rs, the same f32 arithmetic) for slot circle c = (wx, wy, r, r·r):
// the groups of four rays (bit g: rays 4g to 4g + 3) that may meet it, a superset of those that do
// (docs/NUMERICS.md; tests/sensing.rs checks it against every ray that meets a circle). 0 for an unseen
// slot (r = 0).
const RAD_UNITS: f32 = 10430.378; // binary angle units per radian (65536 / 2π)
const WINDOW_MARGIN: f32 = 64.0;
fn group_window(c: vec4<i32>, hc: i32, hs: i32) -> u32 {
    let fx = f32(c.x);
    let fy = f32(c.y);
    // the centre in the robot's frame (scaled by |heading| ≈ 2^14)
    let fc = f32(hc);
    let fs = f32(hs);
    let u = fx * fc + fy * fs;
    let v = fy * fc - fx * fs;
    // atan2(v, u): a degree-9 odd polynomial for atan on [0, 1] (error below 1e-5 rad), by octant
    let au = abs(u);
    let av = abs(v);
    let z = min(au, av) / max(max(au, av), 1.0);
    let z2 = z * z;
    var a = z * (0.999866 + z2 * (-0.3302995 + z2 * (0.180141 + z2 * (-0.0851330 + z2 * 0.0208351))));
    a = select(a, 1.5707964 - a, av > au);
    a = select(a, 3.1415927 - a, u < 0.0);
    a = select(a, -a, v < 0.0);
    // sin of the largest angle: asin(x) <= x + (π/2 - 1)·x³ on [0, 1]
    let sn = f32(c.z + 1) / sqrt(max(fx * fx + fy * fy, 1.0));
    let half = (sn + 0.5707964 * sn * sn * sn) * RAD_UNITS + WINDOW_MARGIN;
    // ray i's nominal offset is (2i + 1)·2^14 / N_RAYS - 2^14 (less up to 1): rays lo..hi
    let at = (a * RAD_UNITS + 16384.0) * (f32(N_RAYS) / 32768.0) - 0.5;
    let span = half * (f32(N_RAYS) / 32768.0);
    let last = f32(N_RAYS - 1u);
    let lo = u32(clamp(floor(at - span), 0.0, last)) >> 2u;
    let hi = u32(clamp(ceil(at + span), 0.0, last)) >> 2u;
    let all = (2u << ((N_RAYS - 1u) >> 2u)) - 1u;
    let m = select((2u << hi) - (1u << lo), all, sn >= 1.0);
    return select(m, 0u, c.z == 0);
}

// sense's state, private to the invocation (module-scope for the reason `vals` is, layout.wgsl):
// per circle slot, its circle and the ray groups that may meet it (bit g for rays 4g to 4g + 3); the
// nearest wall and circle of each class in the sector being swept; the five readings of the last even
// sector, written with the next sector's into one word each.
var<private> slots: array<vec4<i32>, MAX_CIRCLES>;
var<private> windows: array<u32, MAX_CIRCLES>;
var<private> nearest: array<i32, CLASSES>;
var<private> evens: array<i32, CLASSES>;

// Fill the packed readings of vals (layout.wgsl) with robot `me`'s (classes: 0 wall, 1 teammate,
// 2 opponent, 3 own goal, 4 opponent goal; reading index class * 30 + sector). The CPU's
// `CircleRays::Windows` form: the circles that survive its first cull (in range, not behind) are tested
// against the rays of the groups in their windows, four rays at a time, as soon as march4 has their
// walls, the rays' directions still in registers. The CPU's search along each circle's run of rays gives
// the same readings (tests/sensing.rs) but costs far more on SIMD lanes, where its loops run as long as
// the longest run among the lanes; a group's loop over its circles runs about once (docs/PERFORMANCE.md).
//
// Unrolled for the batch's shape (src/backend/gpu/shader.rs `specialise`: TEAM_SIZE, N_RAYS, RAYS_PER_SECTOR
// are constants, and each `//@each` line is repeated): every index into the private arrays is then a
// constant, and the slots stay in registers. Private arrays indexed at run time are memory on llvmpipe,
// read and written one SIMD lane at a time, and local memory on GPUs.
fn sense(g: Game, rbase: u32, me: u32) {
    let rb = robots[rbase + me];
    let px = rb.x >> 6u;
    let py = rb.y >> 6u;
    let hk = trig_index(rb.heading);
    let hd = dir(hk);
    let hc = hd.x;
    let hs = hd.y;
    //@each slot slots[$q] = seen_slot(g, rbase, me, $qu, px, py, hc, hs);
    //@each slot windows[$q] = group_window(slots[$q], hc, hs);
    nearest = array<i32, CLASSES>(NO_HIT, NO_HIT, NO_HIT, NO_HIT, NO_HIT);
    evens = array<i32, CLASSES>(0, 0, 0, 0, 0);
    let w = world(g.world);
    //@each group ray_group($iu, w, rb.heading, px, py);
}

// The directions (Q14) of rays j: their cosines, then their sines.
fn ray_dirs(heading: i32, j: vec4<u32>) -> array<vec4<i32>, 2> {
    let dk = vec4<u32>(trig_index(heading + ray_offset(j.x)), trig_index(heading + ray_offset(j.y)), trig_index(heading + ray_offset(j.z)), trig_index(heading + ray_offset(j.w)));
    let d0 = dir(dk.x);
    let d1 = dir(dk.y);
    let d2 = dir(dk.z);
    let d3 = dir(dk.w);
    let dx = vec4<i32>(d0.x, d1.x, d2.x, d3.x);
    let dy = vec4<i32>(d0.y, d1.y, d2.y, d3.y);
    return array<vec4<i32>, 2>(dx, dy);
}

// Rays i to i + 3 (those below N_RAYS): their walls, their circle hits, and their sectors' readings.
// 30 or 90 rays leave two rays in the last group; its other two walk the last ray again, unused.
fn ray_group(i: u32, w: WorldHeader, heading: i32, px: i32, py: i32) {
    let d = ray_dirs(heading, min(vec4<u32>(i, i + 1u, i + 2u, i + 3u), vec4<u32>(N_RAYS - 1u)));
    let dx = d[0];
    let dy = d[1];
    let tw = march4(w, px, py, dx, dy, params.range);
    // per ray, the nearest circle of each class 1 to 4 (hidden behind the wall or not: see sweep_ray);
    // c[0] (walls) unused, so that the index is the class
    var c = array<vec4<i32>, CLASSES>(vec4<i32>(NO_HIT), vec4<i32>(NO_HIT), vec4<i32>(NO_HIT), vec4<i32>(NO_HIT), vec4<i32>(NO_HIT));
    // the slots whose window holds this group (bit q for slot q): tested one a pass, lowest first, as
    // long as any lane has one left. A lane with none tests the empty circle (r = 0: no hit).
    var cand = 0u;
    //@each slot cand = cand | (((windows[$q] >> (i >> 2u)) & 1u) << $qu);
    loop {
        let low = cand & (0u - cand);
        var s = vec4<i32>(0);
        var cls = 0u;
        //@each slot s = select(s, slots[$q], low == (1u << $qu)); cls = select(cls, $classu, low == (1u << $qu));
        let h = circle_hit4(s, dx, dy);
        c[1] = min(c[1], select(vec4<i32>(NO_HIT), h, vec4<bool>(cls == TEAMMATE)));
        c[2] = min(c[2], select(vec4<i32>(NO_HIT), h, vec4<bool>(cls == OPPONENT)));
        c[3] = min(c[3], select(vec4<i32>(NO_HIT), h, vec4<bool>(cls == OWN_GOAL)));
        c[4] = min(c[4], select(vec4<i32>(NO_HIT), h, vec4<bool>(cls == OPPONENT_GOAL)));
        cand = cand ^ low;
        if (cand == 0u) {
            break;
        }
    }
    sweep_ray(i, tw.x, vec4<i32>(c[1].x, c[2].x, c[3].x, c[4].x));
    sweep_ray(i + 1u, tw.y, vec4<i32>(c[1].y, c[2].y, c[3].y, c[4].y));
    sweep_ray(i + 2u, tw.z, vec4<i32>(c[1].z, c[2].z, c[3].z, c[4].z));
    sweep_ray(i + 3u, tw.w, vec4<i32>(c[1].w, c[2].w, c[3].w, c[4].w));
}

// Ray `ray` (wall at tw, nearest circle of classes 1 to 4 in c) into its sector's minima; after the
// sector's last ray, its five readings (kept in `even` after an even sector, written two to a word
// after the odd one that follows: 30 sectors make the pairs whole). A circle counts only in front of
// the wall: the nearest circle nearer than the wall is the nearest of all circles when that one is
// nearer than the wall, and there is none otherwise, so one comparison per class and ray does. `ray` is a constant (unrolled), so all
// of this folds to straight code.
fn sweep_ray(ray: u32, tw: i32, c: vec4<i32>) {
    if (ray >= N_RAYS) {
        return;
    }
    let seen = select(vec4<i32>(NO_HIT), c, c < vec4<i32>(tw));
    nearest[0] = min(nearest[0], tw);
    nearest[1] = min(nearest[1], seen.x);
    nearest[2] = min(nearest[2], seen.y);
    nearest[3] = min(nearest[3], seen.z);
    nearest[4] = min(nearest[4], seen.w);
    if ((ray + 1u) % RAYS_PER_SECTOR == 0u) {
        let s = ray / RAYS_PER_SECTOR;
        let range = params.range;
        let inv_range = params.inv_range;
        let r = array<i32, CLASSES>(reading(nearest[0], range, inv_range), reading(nearest[1], range, inv_range), reading(nearest[2], range, inv_range), reading(nearest[3], range, inv_range), reading(nearest[4], range, inv_range));
        if (s % 2u == 0u) {
            evens = r;
        } else {
            // readings c·SECTORS + s - 1 and c·SECTORS + s share word (c·SECTORS + s - 1) / 2 (layout.wgsl)
            let at = (s - 1u) / 2u;
            vals[WALL * SECTORS / 2u + at] = evens[0] | (r[0] << 16u);
            vals[TEAMMATE * SECTORS / 2u + at] = evens[1] | (r[1] << 16u);
            vals[OPPONENT * SECTORS / 2u + at] = evens[2] | (r[2] << 16u);
            vals[OWN_GOAL * SECTORS / 2u + at] = evens[3] | (r[3] << 16u);
            vals[OPPONENT_GOAL * SECTORS / 2u + at] = evens[4] | (r[4] << 16u);
        }
        nearest = array<i32, CLASSES>(NO_HIT, NO_HIT, NO_HIT, NO_HIT, NO_HIT);
    }
}

// Mirrors the CPU's conversion (src/sense.rs): (R - b)/R in Q12, 0 at or beyond the range.
fn reading(b: i32, range: i32, inv_range: i32) -> i32 {
    return select(0, ((range - b) * inv_range) >> 16u, b < range);
}

// The other layout (CTF_GPU_SENSE=sector): robot `me`'s five readings in one sector, one invocation per
// (robot, sector), written to one element of the scratch array (layout.wgsl), `out`: (wall | teammate
// << 16, opponent | own goal << 16, opponent goal, 0), each reading 0..4096. 30 times the invocations of
// `sense`, neighbouring lanes marching neighbouring rays: slower on llvmpipe (an invocation costs ~25 ns
// there even when empty), meant for hardware GPUs, where it has not been measured yet. Same readings:
// the same slots, the same march4 and circle_hit4, the same minima.
fn sense_sector(g: Game, rbase: u32, me: u32, sector: u32, out: u32) {
    let rb = robots[rbase + me];
    let px = rb.x >> 6u;
    let py = rb.y >> 6u;
    let hk = trig_index(rb.heading);
    let hd = dir(hk);
    let hc = hd.x;
    let hs = hd.y;
    // the sector's rays, four at once: with fewer than four to a sector the last is walked again, which
    // leaves every minimum as it is
    let first = sector * RAYS_PER_SECTOR;
    let d = ray_dirs(rb.heading, first + min(vec4<u32>(0u, 1u, 2u, 3u), vec4<u32>(RAYS_PER_SECTOR - 1u)));
    let tw = march4(world(g.world), px, py, d[0], d[1], params.range);
    var near = array<i32, CLASSES>(min(min(tw.x, tw.y), min(tw.z, tw.w)), NO_HIT, NO_HIT, NO_HIT, NO_HIT);
    for (var q = 0u; q < 2u * TEAM_SIZE + 1u; q = q + 1u) {
        let tc = circle_hit4(seen_slot(g, rbase, me, q, px, py, hc, hs), d[0], d[1]);
        // in front of the wall only (see sweep_ray)
        let seen = select(vec4<i32>(NO_HIT), tc, tc < tw);
        let cls = SLOT_CLASS[q];
        near[cls] = min(near[cls], min(min(seen.x, seen.y), min(seen.z, seen.w)));
    }
    let range = params.range;
    let inv = params.inv_range;
    let packed = vec4<i32>(reading(near[0], range, inv), reading(near[2], range, inv), reading(near[4], range, inv), 0);
    scratch[out] = packed | (vec4<i32>(reading(near[1], range, inv), reading(near[3], range, inv), 0, 0) << vec4<u32>(16u));
}
