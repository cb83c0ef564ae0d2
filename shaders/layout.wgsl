// The batch layout and bindings shared by every shader file. The structs are the `#[repr(C)]` types of
// src/layout.rs, field for field (tests/layout.rs checks sizes, names and offsets); src/backend/gpu/ binds the same arrays the CPU backend
// steps. Every quantity is an integer in the formats of docs/NUMERICS.md.

struct Params {
    team_size: u32,
    max_steps: u32,
    robot_radius: i32,
    goal_radius: i32,
    capture_radius: i32,
    wheel_speed: i32,
    rot_mul: i32,
    stuck_window: u32,
    stuck_d2: i32,
    range: i32,
    inv_range: i32,
    n_rays: u32,
    rays_per_sector: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

struct Robot {
    x: i32,
    y: i32,
    heading: i32,
    start_x: i32,
    start_y: i32,
    anchor_x: i32,
    anchor_y: i32,
    max_d2: i32,
    stuck: u32,
    goal_d2: i32,
}

struct Game {
    world: u32,
    step: u32,
    outcome: u32,
    capture_step: u32,
    goal_x: array<i32, 2>,
    goal_y: array<i32, 2>,
    controller: array<u32, 2>,
    saturated: array<u32, 2>,
    act_offset: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

struct WorldHeader {
    width: u32,
    height: u32,
    cell_offset: u32,
    stride: u32,
}

struct NetHeader {
    neuron_offset: u32,
    hidden: u32,
    pad0: u32,
    pad1: u32,
}

// src/layout.rs `Outcome`: what is read back of a played game.
struct Outcome {
    outcome: u32,
    step: u32,
    capture_step: u32,
    flags: u32,
    best_d2: array<i32, 2>,
    goal_d2: array<i32, 2>,
}

// The size of the batch and of the dispatch grids (invocations per row of workgroups).
struct Dispatch {
    n_games: u32,
    n_robots: u32,
    games_per_row: u32,
    robots_per_row: u32,
    sectors_per_row: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

// A uniform buffer: every lane reads the same parameter at the same time (on llvmpipe one scalar load,
// where a storage load is a loop over the lanes)
@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> worlds: array<WorldHeader>;
// binding 2, the cells: lookup_storage.wgsl or lookup_uniform.wgsl
@group(0) @binding(3) var<storage, read_write> games: array<Game>;
@group(0) @binding(4) var<storage, read_write> robots: array<Robot>;
@group(0) @binding(5) var<storage, read> nets: array<NetHeader>;
@group(0) @binding(6) var<storage, read> neurons: array<vec2<u32>>;
// four connections to an element, each `weight << 9 | source`, a neuron's run padded with zeros
// (src/backend/gpu/pack.rs `PackedConns`); `neurons` holds each neuron's range in elements
@group(0) @binding(7) var<storage, read> conns: array<vec4<i32>>;
@group(0) @binding(8) var<storage, read_write> acts: array<i32>;
// The ray directions relative to the heading (at most 120 rays): a uniform buffer on every adapter, as
// all lanes read the same ray at the same time.
@group(0) @binding(9) var<uniform> ray_offsets_u: array<vec4<i32>, 30>;
fn ray_offset(i: u32) -> i32 {
    return ray_offsets_u[i >> 2u][i & 3u];
}
// binding 10, src/fixed.rs's tables: lookup_storage.wgsl or lookup_uniform.wgsl
@group(0) @binding(11) var<uniform> disp: Dispatch;
// Per robot, this step's proposed pose (x, y, heading) and whether its network saturated.
@group(0) @binding(12) var<storage, read_write> props: array<vec4<i32>>;
// Per game, its outcome record (written by `summarize` after the last step).
@group(0) @binding(13) var<storage, read_write> summary: array<Outcome>;
// Per robot, this step's 150 readings, in the per-sector layout only (written by `sense_sectors`).
@group(0) @binding(14) var<storage, read_write> readings: array<i32>;

// the lookup tables (src/backend/gpu/pack.rs `lookup_tables`): 4096 directions, then the squash table
const SQUASH_AT: u32 = 4096u;
// N_INPUTS, N_READINGS, SECTORS, PACKED_READINGS, the reading classes, the outcome and controller codes:
// generated from src/layout.rs (`wgsl_constants`) at the head of the step's source.
// A robot's values as `think` holds them (array<i32, 334>): the 150 readings two to a word (a reading
// is 0..4096; reading 2p in the low half of word p, 2p + 1 in the high half), then the bias, hidden
// and output neurons one to a word. A network's value index i (src/net.rs: readings, bias, hidden,
// outputs; 151 + 256 + 2 = 409 at most) is word i - 75 from the bias on. Why packed: the array is read
// at run-time indices (the network's sources), so llvmpipe keeps it in memory and writes each element
// one lane at a time; packing halves the 150 reading stores of every step.
const NEURONS_AT: u32 = N_INPUTS - PACKED_READINGS;

// Direction k of the trigonometric table (Q14): its cosine in the low half of the word, its sine in
// the high half, so that one gather fetches both.
fn dir(k: u32) -> vec2<i32> {
    let w = tab(k);
    return vec2<i32>((w << 16u) >> 16u, w >> 16u);
}

// Network value `i` (any index a connection may name).
fn val_at(vals: ptr<function, array<i32, 334>>, i: u32) -> i32 {
    let packed = i < N_READINGS;
    let w = (*vals)[select(i - PACKED_READINGS, i >> 1u, packed)];
    return select(w, (w >> ((i & 1u) << 4u)) & 0xffff, packed);
}

// Reading `i` (class · 30 + sector).
fn reading_at(vals: ptr<function, array<i32, 334>>, i: u32) -> i32 {
    return ((*vals)[i >> 1u] >> ((i & 1u) << 4u)) & 0xffff;
}
