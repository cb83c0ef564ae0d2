//! The one source of the batch layout: every `#[repr(C)]` type, size and code the shaders bind or
//! hold. It imports only the fixed-point formats ([`crate::fixed`], which imports nothing of the
//! crate), so every module (and the GPU backend) can use it without a cycle. shaders/layout.wgsl
//! declares the same structs field for field (tests/layout.rs checks every size, field name and offset
//! against it), and the constants below reach the shaders only through [`WgslHeader`], which the GPU
//! backend puts at the head of the step's source: no shader file writes one of these numbers itself.

use crate::fixed::{SQUASH_SIZE, TRIG_SIZE, VAL_ONE, VAL_SHIFT};
use bytemuck::{Pod, Zeroable};
use serde::Serialize;

/// Readings a robot senses: 30 sectors × 5 classes.
pub const SECTORS: u32 = 30;
pub const N_READINGS: u32 = 150;
/// The readings and the bias input.
pub const N_INPUTS: u32 = 151;
/// Words the readings take in the shaders' per-robot values, two to a word (a reading is 0..=4096); a
/// value index i >= N_READINGS (bias, hidden, outputs) is word i − PACKED_READINGS (shaders/layout.wgsl).
pub const PACKED_READINGS: u32 = N_READINGS / 2;

/// Reading classes (the class of a reading `c · SECTORS + sector`), [`CLASSES`] of them.
pub const CLASSES: u32 = 5;
pub const WALL: u32 = 0;
pub const TEAMMATE: u32 = 1;
pub const OPPONENT: u32 = 2;
pub const OWN_GOAL: u32 = 3;
pub const OPPONENT_GOAL: u32 = 4;

/// Integer parameters of the step, derived from the config (`Config::step_params`). Lengths are Q10 unless
/// they say otherwise.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct StepParams {
    pub team_size: u32,
    pub max_steps: u32,
    pub robot_radius: i32,
    pub goal_radius: i32,
    pub capture_radius: i32,
    /// Q16 units per step at motor command 1.0.
    pub wheel_speed: i32,
    /// Binary-angle units per Q16 unit of wheel-speed difference, as a Q16 multiplier.
    pub rot_mul: i32,
    pub stuck_window: u32,
    /// Squared displacement (Q6²) below which a window counts as stuck.
    pub stuck_d2: i32,
    pub range: i32,
    /// round(2^28 / range): readings are `((range - t) · inv_range) >> 16`, Q12.
    pub inv_range: i32,
    pub n_rays: u32,
    pub rays_per_sector: u32,
    pub _pad: [u32; 3],
}

const _: () = assert!(
    std::mem::size_of::<StepParams>() == 64 && std::mem::size_of::<Game>() == 64 && std::mem::size_of::<Robot>() == 40
);

/// One robot. Positions are Q16, the heading a binary angle (65536 per turn).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable, Serialize)]
pub struct Robot {
    pub x: i32,
    pub y: i32,
    pub heading: i32,
    pub start_x: i32,
    pub start_y: i32,
    /// Position at the start of the current stuck window.
    pub anchor_x: i32,
    pub anchor_y: i32,
    /// Largest squared distance from the start reached so far, Q6² (1/4096 unit²).
    pub max_d2: i32,
    /// 1 once the robot has been stuck in some window.
    pub stuck: u32,
    /// Smallest squared distance from the opponent goal's centre reached so far (the start included),
    /// Q6² as `max_d2`. A measurement for fitness shaping: it never feeds back into the game, and
    /// `state_hash` leaves it out, so no game's result or hash depends on it.
    pub goal_d2: i32,
}

/// Most robots per team: a game's per-robot arrays in the step (here and in the shaders) hold
/// [`MAX_ROBOTS`] = 2 · 8 = 16 robots.
pub const MAX_TEAM_SIZE: u32 = 8;
/// Most robots per game.
pub const MAX_ROBOTS: u32 = 2 * MAX_TEAM_SIZE;
/// Most circles a robot senses: its k − 1 teammates, k opponents and the two goals.
pub const MAX_CIRCLES: u32 = 2 * MAX_TEAM_SIZE + 1;
/// Most rays per sector (the config's bound) and per robot.
pub const MAX_RAYS_PER_SECTOR: u32 = 4;
pub const MAX_RAYS: u32 = SECTORS * MAX_RAYS_PER_SECTOR;

/// Most hidden neurons of a network, and its outputs (the two wheels).
pub const MAX_HIDDEN: u32 = 256;
pub const N_OUTPUTS: u32 = 2;
/// Values a network evaluation works on at most: the inputs (readings and bias), hidden neurons,
/// outputs and the role input after them (src/net.rs), 410.
pub const NET_VALUES: u32 = N_INPUTS + MAX_HIDDEN + N_OUTPUTS + 1;
/// A connection's source index in the shaders' packed connection word `weight << SOURCE_BITS | source`
/// (src/backend/gpu/pack.rs): every value index must fit.
pub const SOURCE_BITS: u32 = 9;
const _: () = assert!(NET_VALUES <= 1 << SOURCE_BITS);
/// Words of a robot's values in the shaders (the readings two to a word, then one a word), 335, and
/// the word of the first hidden neuron.
pub const PACKED_VALUES: u32 = NET_VALUES - PACKED_READINGS;
pub const NEURONS_AT: u32 = N_INPUTS - PACKED_READINGS;

/// The shaders' lookup table (src/backend/gpu/pack.rs `lookup_tables`): the TRIG_SIZE directions,
/// then the squash table's SQUASH_SIZE + 1 entries from [`SQUASH_AT`], in elements of four words.
pub const SQUASH_AT: u32 = TRIG_SIZE as u32;
pub const TABLE_ELEMENTS: u32 = (SQUASH_AT + SQUASH_SIZE as u32 + 1).div_ceil(4);

/// Game outcome codes in [`Game::outcome`].
pub const RUNNING: u32 = 0;
pub const RED_WINS: u32 = 1;
pub const GREEN_WINS: u32 = 2;
pub const DRAW: u32 = 3;

/// Controller codes: [`CTRL_IDLE`], [`CTRL_KB`], `CTRL_NET + genome index` in the batch, or
/// `CTRL_ORACLE + distance field index` (src/oracle.rs). The oracle's codes sit at the top of the range
/// so that the codes of the older controllers, which the pinned state hashes cover, keep their values.
pub const CTRL_IDLE: u32 = 0;
pub const CTRL_KB: u32 = 1;
pub const CTRL_NET: u32 = 2;
pub const CTRL_ORACLE: u32 = 1 << 31;

/// Is `c` a network's code (`CTRL_NET + genome index`)?
#[inline(always)]
pub const fn is_net(c: u32) -> bool {
    c >= CTRL_NET && c < CTRL_ORACLE
}

/// One game's header. Team 0 is red, team 1 green; `goal[t]` belongs to team t.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct Game {
    pub world: u32,
    /// Steps played so far.
    pub step: u32,
    pub outcome: u32,
    /// The step (1-based) at which the game was won; 0 for a draw or a running game.
    pub capture_step: u32,
    pub goal_x: [i32; 2],
    pub goal_y: [i32; 2],
    pub controller: [u32; 2],
    /// 1 once a team's network produced a raw output outside [-1, 1].
    pub saturated: [u32; 2],
    /// Offset of this game's network activations in the batch's activations.
    pub act_offset: u32,
    pub _pad: [u32; 3],
}

/// A world in the batch's packed cell array. The cells are stored with a border of wall cells one cell
/// wide, so a ray or a circle test never needs a bounds check: cell (x, y) for x in -1..=width and y in
/// -1..=height is at `cell_offset + (y + 1) · stride + (x + 1)`, with `stride = width + 2`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct WorldHeader {
    pub width: u32,
    pub height: u32,
    pub cell_offset: u32,
    pub stride: u32,
}

impl WorldHeader {
    /// Index of cell (x, y), -1 <= x <= width, -1 <= y <= height.
    #[inline]
    pub fn index(&self, x: i32, y: i32) -> usize {
        (self.cell_offset as i32 + (y + 1) * self.stride as i32 + x + 1) as usize
    }
}

/// What a finished game leaves for fitness and reports: 32 bytes per game, all that a backend needs to
/// send back after playing a batch (shaders/step.wgsl `summarize` writes the same record; src/result.rs reads it).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct Outcome {
    pub outcome: u32,
    pub step: u32,
    pub capture_step: u32,
    /// Bit 0/1: red/green saturated; bit 2/3: red/green had a stuck robot.
    pub flags: u32,
    /// Per team, the largest squared distance from its start that its best robot reached (Q4 units²,
    /// as [`Robot::max_d2`]).
    pub best_d2: [i32; 2],
    /// Per team, the smallest [`Robot::goal_d2`] of its robots: how near the opponent goal it came.
    /// Left out of `Outcome::hash` (src/result.rs), as `Robot::goal_d2` is out of `state_hash`.
    pub goal_d2: [i32; 2],
}

/// Per-genome header in the packed arrays.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct NetHeader {
    /// First of this genome's neurons in the packed neurons.
    pub neuron_offset: u32,
    pub hidden: u32,
    pub _pad: [u32; 2],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
/// The size of the batch and of the dispatch grids (invocations per row of workgroups), and where the
/// networks and the oracle's distance fields start in the step's read-only array of worlds and networks
/// (src/backend/gpu/pack.rs `WorldsAndNets`).
pub struct Dispatch {
    pub n_games: u32,
    pub n_robots: u32,
    pub games_per_row: u32,
    pub robots_per_row: u32,
    pub sectors_per_row: u32,
    pub nets_at: u32,
    pub fields_at: u32,
    pub pad: u32,
}

/// The constants above as WGSL declarations, for the head of the step's source. The sizes that bound
/// a game's arrays are fields, so that a test can generate the shaders for other bounds (they must
/// still validate and give the same games); [`WgslHeader::default`] is this crate's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct WgslHeader {
    pub max_team_size: u32,
    pub max_hidden: u32,
}

impl Default for WgslHeader {
    fn default() -> WgslHeader {
        WgslHeader { max_team_size: MAX_TEAM_SIZE, max_hidden: MAX_HIDDEN }
    }
}

impl WgslHeader {
    /// The declarations, one `const` a line; an error if the bounds break the packed formats.
    pub fn source(&self) -> anyhow::Result<String> {
        let net_values = N_INPUTS + self.max_hidden + N_OUTPUTS + 1;
        if self.max_team_size == 0 || net_values > 1 << SOURCE_BITS {
            anyhow::bail!(
                "a shader header for teams of up to {} and {} hidden neurons: teams of at least 1, and at most {} values a network",
                self.max_team_size,
                self.max_hidden,
                1 << SOURCE_BITS
            );
        }
        let u = [
            ("SECTORS", SECTORS),
            ("N_READINGS", N_READINGS),
            ("N_INPUTS", N_INPUTS),
            ("PACKED_READINGS", PACKED_READINGS),
            ("CLASSES", CLASSES),
            ("WALL", WALL),
            ("TEAMMATE", TEAMMATE),
            ("OPPONENT", OPPONENT),
            ("OWN_GOAL", OWN_GOAL),
            ("OPPONENT_GOAL", OPPONENT_GOAL),
            ("MAX_TEAM_SIZE", self.max_team_size),
            ("MAX_ROBOTS", 2 * self.max_team_size),
            ("MAX_CIRCLES", 2 * self.max_team_size + 1),
            ("MAX_RAYS", MAX_RAYS),
            ("RAY_OFFSET_ELEMENTS", MAX_RAYS / 4),
            ("MAX_HIDDEN", self.max_hidden),
            ("N_OUTPUTS", N_OUTPUTS),
            ("NET_VALUES", net_values),
            ("PACKED_VALUES", net_values - PACKED_READINGS),
            ("NEURONS_AT", NEURONS_AT),
            ("SOURCE_BITS", SOURCE_BITS),
            ("SOURCE_MASK", (1 << SOURCE_BITS) - 1),
            ("VAL_SHIFT", VAL_SHIFT),
            ("TRIG_SIZE", TRIG_SIZE as u32),
            ("SQUASH_AT", SQUASH_AT),
            ("TABLE_ELEMENTS", TABLE_ELEMENTS),
            ("RUNNING", RUNNING),
            ("RED_WINS", RED_WINS),
            ("GREEN_WINS", GREEN_WINS),
            ("DRAW", DRAW),
            ("CTRL_IDLE", CTRL_IDLE),
            ("CTRL_KB", CTRL_KB),
            ("CTRL_NET", CTRL_NET),
            ("CTRL_ORACLE", CTRL_ORACLE),
        ];
        let i = [("VAL_ONE", VAL_ONE)];
        let mut out: String = u.iter().map(|(name, v)| format!("const {name}: u32 = {v}u;\n")).collect();
        out.extend(i.iter().map(|(name, v)| format!("const {name}: i32 = {v};\n")));
        Ok(out)
    }
}
