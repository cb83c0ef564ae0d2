//! The role input of a network (src/net.rs): one more source after the outputs, whose value tells the
//! robots of a team apart, so that teammates running one network can behave differently
//! (docs/COEVOLUTION.md). Its value depends on the robot's rank in its team and the team's size only.

use crate::fixed::VAL_ONE;

/// The role input's value for the robot of rank `rank` (0-based, within its team) in teams of
/// `team_size`, Q12: evenly spaced from −1 (rank 0) to +1 (the last), 0 for a robot alone. Teams of
/// three get −1, 0, 1. Integer division truncates toward zero in Rust and in WGSL alike
/// (shaders/net.wgsl `role_value`); the products stay below 2^15.
pub const fn role_value(rank: u32, team_size: u32) -> i32 {
    if team_size < 2 {
        return 0;
    }
    let last = team_size as i32 - 1;
    (2 * rank as i32 - last) * VAL_ONE / last
}

/// [`role_value`] of rank r in teams of k at `[k][r]`, computed at compile time: the step reads its
/// robots' roles from here rather than dividing once per robot and step.
pub const ROLE_VALUES: [[i32; MAX_TEAM]; MAX_TEAM + 1] = {
    let mut t = [[0; MAX_TEAM]; MAX_TEAM + 1];
    let mut k = 1;
    while k <= MAX_TEAM {
        let mut r = 0;
        while r < k {
            t[k][r] = role_value(r as u32, k as u32);
            r += 1;
        }
        k += 1;
    }
    t
};
const MAX_TEAM: usize = crate::layout::MAX_TEAM_SIZE as usize;
