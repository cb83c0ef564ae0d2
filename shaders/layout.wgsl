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



// The size of the batch and of the dispatch grids, and where the networks and the oracle's distance
// fields start in `worlds_and_nets`.
struct Dispatch {
    n_games: u32,
    n_robots: u32,
    games_per_row: u32,
    robots_per_row: u32,
    sectors_per_row: u32,
    nets_at: u32,
    fields_at: u32,
    pad0: u32,
}

// Seven storage buffers at most (five with the lookups in uniform buffers): WebGPU's default limit is
// eight per shader stage, and the step asks an adapter for no more than the defaults.
//
// A uniform buffer: every lane reads the same parameter at the same time (on llvmpipe one scalar load,
// where a storage load is a loop over the lanes)
@group(0) @binding(BINDING_PARAMS) var<uniform> params: Params;
// The batch's worlds and networks, read-only, four words an element (src/backend/gpu/pack.rs
// `WorldsAndNets`): the world headers, then from dispatch.nets_at one element per genome (first neuron,
// hidden), one per neuron (first connection, end; element indices into this array), and the
// connections four to an element, each `weight << 9 | source`, a neuron's run padded with zeros, then
// from dispatch.fields_at the oracle's distance fields (oracle.wgsl).
@group(0) @binding(BINDING_WORLDS_AND_NETS) var<storage, read> worlds_and_nets: array<vec4<i32>>;
// the cells: lookup_storage.wgsl or lookup_uniform.wgsl
@group(0) @binding(BINDING_GAMES) var<storage, read_write> games: array<Game>;
@group(0) @binding(BINDING_ROBOTS) var<storage, read_write> robots: array<Robot>;
@group(0) @binding(BINDING_ACTS) var<storage, read_write> acts: array<i32>;
// The ray directions relative to the heading (MAX_RAYS at most): a uniform buffer on every adapter, as
// all lanes read the same ray at the same time.
@group(0) @binding(BINDING_RAY_OFFSETS) var<uniform> ray_offsets_u: array<vec4<i32>, RAY_OFFSET_ELEMENTS>;
fn ray_offset(i: u32) -> i32 {
    return ray_offsets_u[i >> 2u][i & 3u];
}
// src/fixed.rs's tables: lookup_storage.wgsl or lookup_uniform.wgsl
@group(0) @binding(BINDING_DISPATCH) var<uniform> dispatch: Dispatch;
// The step's scratch space: per robot, this step's proposed pose (x, y, heading) and whether its
// network saturated (element r); in the per-sector layout, after them, each (robot, sector)'s five
// readings (written by `sense_sectors`, read by `think`; sense.wgsl `sense_sector`); after the last
// step, each game's outcome record (two elements a game, written by `summarize` over the proposals,
// which are no longer needed then).
@group(0) @binding(BINDING_SCRATCH) var<storage, read_write> scratch: array<vec4<i32>>;

// A game's two goals' x and y, and its controllers, as vectors: indexed at run time, a vector is a
// vector, where an array member of a copied struct becomes a local array (src/backend/gpu/spirv.rs).
fn goals_x(g: Game) -> vec2<i32> {
    return vec2<i32>(g.goal_x[0], g.goal_x[1]);
}

fn goals_y(g: Game) -> vec2<i32> {
    return vec2<i32>(g.goal_y[0], g.goal_y[1]);
}

fn controllers(g: Game) -> vec2<u32> {
    return vec2<u32>(g.controller[0], g.controller[1]);
}

// World i's header.
fn world(i: u32) -> WorldHeader {
    let w = bitcast<vec4<u32>>(worlds_and_nets[i]);
    return WorldHeader(w.x, w.y, w.z, w.w);
}

// Is controller code c a network's (src/layout.rs `is_net`)?
fn is_net(c: u32) -> bool {
    return c >= CTRL_NET && c < CTRL_ORACLE;
}

// Hidden neurons of genome `idx`.
fn net_hidden(idx: u32) -> u32 {
    return u32(worlds_and_nets[dispatch.nets_at + idx].y);
}

// Every size, code and binding number named in capitals (SECTORS, N_READINGS, MAX_ROBOTS, VAL_ONE,
// BINDING_GAMES, ...) is generated from src/layout.rs (`WgslHeader`) at the head of the step's source.
// The lookup tables (src/backend/gpu/pack.rs `lookup_tables`): TRIG_SIZE directions, then the squash
// table from SQUASH_AT.
//
// A robot's values as `think` holds them (array<i32, PACKED_VALUES>): the N_READINGS readings two to
// a word (a reading is 0..VAL_ONE; reading 2p in the low half of word p, 2p + 1 in the high half),
// then the bias, hidden and output neurons one to a word. A network's value index i (src/net.rs:
// readings, bias, hidden, outputs; NET_VALUES at most) is word i - PACKED_READINGS from the bias on
// (NEURONS_AT is the first hidden neuron's word). Why packed: the array is read at run-time indices
// (the network's sources), so llvmpipe keeps it in memory and writes each element one lane at a time;
// packing halves the reading stores of every step.

// Direction k of the trigonometric table (Q14): its cosine in the low half of the word, its sine in
// the high half, so that one gather fetches both.
fn dir(k: u32) -> vec2<i32> {
    let w = tab(k);
    return vec2<i32>((w << 16u) >> 16u, w >> 16u);
}

// The robot's values as `think` holds them, private to its invocation (a module-scope variable, not
// a local passed by pointer: through OpenGL a pointer argument is an `inout` copy in and out of every
// call, and the copies of this array into sense's fifteen ray groups took Mesa's compiler a minute).
var<private> vals: array<i32, PACKED_VALUES>;

// Network value `i` (any index a connection may name).
fn val_at(i: u32) -> i32 {
    let packed = i < N_READINGS;
    let w = vals[select(i - PACKED_READINGS, i >> 1u, packed)];
    return select(w, (w >> ((i & 1u) << 4u)) & 0xffff, packed);
}

// Reading `i` (class · SECTORS + sector).
fn reading_at(i: u32) -> i32 {
    return (vals[i >> 1u] >> ((i & 1u) << 4u)) & 0xffff;
}
