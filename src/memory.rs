//! Memory known before it is spent: what a request of games needs, against what the machine has, so
//! that an oversized request (`ctf play --games 4000000000`, `CtfVectorEnv(10**9, …)`) is refused with
//! the bytes it would need instead of aborting the process when an allocation fails.

use crate::layout::{Game, Outcome, Robot};
use crate::result::GameResult;

/// Why a request was refused: it would need more memory than the machine has.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{what} would need {} of memory, and this machine has {} available: ask for fewer at a time", gb(*.bytes), gb(*.available))]
pub struct TooLarge {
    pub what: String,
    pub bytes: u128,
    pub available: u64,
}

fn gb(bytes: impl Into<u128>) -> String {
    format!("{:.1} GB", bytes.into() as f64 / 1e9)
}

/// The memory available to new allocations (Linux: `MemAvailable`), if known.
pub fn available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
}

/// Refuse `bytes` of work named `what` that would not fit: more than the memory available (where it
/// is known) or than an address space can hold.
pub fn ensure_fits(bytes: u128, what: &str) -> Result<(), TooLarge> {
    let available = available().unwrap_or(u64::MAX);
    if bytes > available as u128 || bytes > isize::MAX as u128 {
        return Err(TooLarge { what: what.to_string(), bytes, available });
    }
    Ok(())
}

/// Bytes one game takes while it is built, played and reported, with teams of `team_size` and
/// `state` neuron values a robot across both sides' networks (0 for kb and idle): its start and
/// spec, header, robots, activations, outcome record and typed result.
pub fn bytes_per_game(team_size: u32, state: usize) -> u128 {
    let robots = 2 * team_size as u128;
    let spec = 48; // GameSpec: world, seed, two controllers
    let fixed = std::mem::size_of::<Game>() + std::mem::size_of::<Outcome>() + std::mem::size_of::<GameResult>();
    spec + fixed as u128 + robots * std::mem::size_of::<Robot>() as u128 + team_size as u128 * 4 * state as u128
}

/// [`ensure_fits`] for a batch of `specs` in `worlds` with teams of `team_size`: its games, the neuron
/// values of their networks and the oracles' distance fields. Kept out of line: inlined into
/// `Batch::new` it changed how the compiler laid out the CPU step's code (+8 % instructions on the
/// default bench, callgrind).
#[inline(never)]
pub fn ensure_batch_fits(
    specs: &[crate::game::GameSpec],
    worlds: &[crate::world::World],
    team_size: u32,
) -> Result<(), TooLarge> {
    let extra: u128 = specs
        .iter()
        .filter_map(|s| {
            let w = worlds.get(s.world)?;
            Some(s.red.bytes_per_game(team_size, w) + s.green.bytes_per_game(team_size, w))
        })
        .sum();
    let need = specs.len() as u128 * bytes_per_game(team_size, 0) + extra;
    ensure_fits(need, &format!("a batch of {} games", specs.len()))
}

/// The memory one batch of a request played in batches (`ctf play`, tournaments) may take.
pub const CHUNK_BYTES: u128 = 256 << 20;

/// Games of teams of `team_size` with `state` neuron values a robot (as [`bytes_per_game`]) that one
/// batch of [`CHUNK_BYTES`] holds (at least one).
pub fn chunk_games(team_size: u32, state: usize) -> u64 {
    (CHUNK_BYTES / bytes_per_game(team_size, state)).clamp(1, u64::MAX as u128) as u64
}

/// [`ensure_fits`] for `games` games of [`bytes_per_game`].
pub fn ensure_games_fit(games: u128, team_size: u32, state: usize, what: &str) -> Result<(), TooLarge> {
    ensure_fits(games.saturating_mul(bytes_per_game(team_size, state)), what)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_beyond_the_machine_is_refused_with_its_bytes_and_what_is_available() {
        assert!(ensure_games_fit(1000, 3, 10, "1000 games").is_ok());
        let e = ensure_games_fit(4_000_000_000, 3, 10, "--games 4000000000").unwrap_err();
        assert_eq!(e.what, "--games 4000000000");
        assert!(e.bytes >= 4_000_000_000 * bytes_per_game(3, 10));
        let text = e.to_string();
        assert!(text.starts_with("--games 4000000000 would need ") && text.contains("available"), "{text}");
        assert!(ensure_fits(u128::MAX, "everything").is_err());
    }
}
