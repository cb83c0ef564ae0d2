//! A backend held to the CPU reference on one batch: the state hash at the end and, where the two
//! differ, the first step after which they do and the game, robot and field that differ there. What
//! `ctf gpu-check` reports for each adapter and layout; the pinned games it plays.

use crate::backend::Backend;
use crate::config::Config;
use crate::game::{is_net, Batch, Game, GameSpec, Robot, CTRL_NET};
use anyhow::Result;
use std::fmt;

/// A game of the conformance check: `games` games in `world` between `red` and `green` (controller
/// names as `ctf play` takes them), teams of `team_size`, the starts from `seed`.
#[derive(Debug, Clone, Copy)]
pub struct PinnedGames {
    pub world: &'static str,
    pub red: &'static str,
    pub green: &'static str,
    pub team_size: u32,
    pub games: usize,
    pub seed: u64,
}

/// The two sets of games every implementation must play as the CPU does: the maze with kb against a
/// random network, and the evaluation world with teams of five (a network against kb).
pub const PINNED: [PinnedGames; 2] = [
    PinnedGames { world: "07", red: "kb", green: "random:3", team_size: 3, games: 50, seed: 11 },
    PinnedGames { world: "eval", red: "random:5", green: "kb", team_size: 5, games: 50, seed: 12 },
];

impl PinnedGames {
    /// The batch, as `ctf play --world W --red R --green G --team-size K --games N --seed S` builds it.
    pub fn batch(&self) -> Result<Batch> {
        let mut cfg = Config::default();
        cfg.game.team_size = self.team_size;
        let cfg = cfg.validated()?;
        let w = crate::world::resolve(self.world)?;
        let red = crate::player::parse(self.red, &cfg.net)?;
        let green = crate::player::parse(self.green, &cfg.net)?;
        let specs: Vec<GameSpec> = (0..self.games as u64)
            .map(|i| GameSpec {
                world: 0,
                start_seed: crate::rng::derive(self.seed, i),
                red: red.clone(),
                green: green.clone(),
            })
            .collect();
        Batch::new(&cfg, std::slice::from_ref(&w), &specs)
    }
}

impl fmt::Display for PinnedGames {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(
            f,
            "{} {} vs {}, team {}, {} games, seed {}",
            self.world, self.red, self.green, self.team_size, self.games, self.seed
        )
    }
}

/// Where two states of one batch first differ: after which step, in which game and robot (None: the
/// game's header), which field, and its two values.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Difference {
    pub step: u32,
    pub game: usize,
    pub robot: Option<usize>,
    pub field: String,
    pub cpu: String,
    pub other: String,
}

impl fmt::Display for Difference {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let robot = self.robot.map_or(String::new(), |r| format!(" robot {r}"));
        write!(
            f,
            "after step {}, game {}{robot}: {} is {} on the CPU, {}",
            self.step, self.game, self.field, self.cpu, self.other
        )
    }
}

/// The first of `fields` in which `a` and `b` differ: (name, a's value, b's value).
macro_rules! first_field {
    ($a:expr, $b:expr; $($f:ident),*) => {{
        let (a, b) = ($a, $b);
        let mut out = None;
        $(if out.is_none() && a.$f != b.$f {
            out = Some((stringify!($f).to_string(), format!("{:?}", a.$f), format!("{:?}", b.$f)));
        })*
        out
    }};
}

fn game_field(a: &Game, b: &Game) -> Option<(String, String, String)> {
    first_field!(a, b; world, step, outcome, capture_step, goal_x, goal_y, controller, saturated, act_offset)
}

fn robot_field(a: &Robot, b: &Robot) -> Option<(String, String, String)> {
    first_field!(a, b; x, y, heading, start_x, start_y, anchor_x, anchor_y, max_d2, stuck, goal_d2)
}

/// The first difference between two states of the same batch (`want` the reference's), game by game:
/// its header, its robots, its robots' network values; None if they are the same.
pub fn first_difference(want: &Batch, got: &Batch) -> Option<Difference> {
    let per = want.robots_per_game();
    let k = want.params.team_size as usize;
    let step = want.games.iter().map(|g| g.step).max().unwrap_or(0);
    let at = |game, robot, (field, cpu, other)| Difference { step, game, robot, field, cpu, other };
    for (gi, (a, b)) in want.games.iter().zip(&got.games).enumerate() {
        if let Some(d) = game_field(a, b) {
            return Some(at(gi, None, d));
        }
        for r in 0..per {
            if let Some(d) = robot_field(&want.robots[gi * per + r], &got.robots[gi * per + r]) {
                return Some(at(gi, Some(r), d));
            }
        }
        // the game's activations: each network robot's slice in turn, red's robots first
        let mut start = a.act_offset as usize;
        for (team, &c) in a.controller.iter().enumerate() {
            if !is_net(c) {
                continue;
            }
            let s = want.nets.state_size(c - CTRL_NET);
            for i in 0..k {
                let (x, y) = (&want.activations[start..start + s], &got.activations[start..start + s]);
                if let Some(j) = (0..s).find(|&j| x[j] != y[j]) {
                    let value = format!("network value {j} (of {s})");
                    return Some(at(gi, Some(team * k + i), (value, x[j].to_string(), y[j].to_string())));
                }
                start += s;
            }
        }
    }
    None
}

/// How a backend played a batch against the reference.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Verdict {
    pub cpu_state_hash: String,
    pub state_hash: String,
    /// None when the two agree.
    pub difference: Option<Difference>,
}

impl Verdict {
    pub fn matches(&self) -> bool {
        self.difference.is_none()
    }
}

/// Steps played at a time while looking for the first difference.
const CHUNK: u32 = 50;

/// Play `batch` to the end on `reference` and on `backend` and compare the final states; where they
/// differ, play both again from the start, `CHUNK` steps at a time and then step by step within the
/// first chunk that differs, to find the first step after which they do.
pub fn compare(reference: &dyn Backend, backend: &dyn Backend, batch: &Batch) -> Result<Verdict> {
    let (mut want, mut got) = (batch.clone(), batch.clone());
    reference.play(&mut want)?;
    backend.play(&mut got)?;
    let hash = |b: &Batch| format!("{:016x}", b.state_hash());
    let (cpu_state_hash, state_hash) = (hash(&want), hash(&got));
    // the hash leaves out what no result depends on (the approach record): compare every field
    let difference = match first_difference(&want, &got) {
        None => None,
        Some(at_end) => Some(first_step_that_differs(reference, backend, batch)?.unwrap_or(at_end)),
    };
    Ok(Verdict { cpu_state_hash, state_hash, difference })
}

fn first_step_that_differs(
    reference: &dyn Backend,
    backend: &dyn Backend,
    batch: &Batch,
) -> Result<Option<Difference>> {
    let (mut want, mut got) = (batch.clone(), batch.clone());
    while want.games.iter().any(Game::running) {
        let (before_want, before_got) = (want.clone(), got.clone());
        reference.play_steps(&mut want, CHUNK)?;
        backend.play_steps(&mut got, CHUNK)?;
        if first_difference(&want, &got).is_some() {
            let (mut want, mut got) = (before_want, before_got);
            for _ in 0..CHUNK {
                reference.play_steps(&mut want, 1)?;
                backend.play_steps(&mut got, 1)?;
                if let Some(d) = first_difference(&want, &got) {
                    return Ok(Some(d));
                }
            }
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::cpu::CpuBackend;

    /// A backend that plays as the CPU does but moves game `game`'s robot 2 one unit (Q16) on x after
    /// step `at`: a stand-in for an implementation that computes something else.
    struct Off {
        cpu: CpuBackend,
        game: usize,
        at: u32,
    }

    impl Backend for Off {
        fn name(&self) -> String {
            "off".into()
        }
        fn play_steps(&self, batch: &mut Batch, steps: u32) -> Result<()> {
            let per = batch.robots_per_game();
            for _ in 0..steps {
                if !batch.games.iter().any(Game::running) {
                    break;
                }
                let before = batch.games[self.game].step;
                self.cpu.play_steps(batch, 1)?;
                if before < self.at && batch.games[self.game].step == self.at {
                    batch.robots[self.game * per + 2].x += 1;
                }
            }
            Ok(())
        }
    }

    #[test]
    fn a_backend_that_differs_is_caught_at_the_step_game_robot_and_field_where_it_does() {
        let batch = PinnedGames { games: 4, ..PINNED[0] }.batch().unwrap();
        let cpu = CpuBackend::new(Some(1)).unwrap();
        let same = compare(&cpu, &cpu, &batch).unwrap();
        assert!(same.matches() && same.state_hash == same.cpu_state_hash, "{same:?}");
        // a nudge halfway through the longest game, past the first chunk of steps: what is reported
        let mut played = batch.clone();
        cpu.play(&mut played).unwrap();
        let game = (0..4).max_by_key(|&g| played.games[g].step).unwrap();
        let at = played.games[game].step / 2;
        assert!(at > CHUNK, "the longest game ends at step {}", played.games[game].step);
        let off = Off { cpu: CpuBackend::new(Some(1)).unwrap(), game, at };
        let v = compare(&cpu, &off, &batch).unwrap();
        assert_ne!(v.state_hash, v.cpu_state_hash);
        let d = v.difference.expect("the nudge is found");
        assert_eq!((d.step, d.game, d.robot, d.field.as_str()), (at, game, Some(2), "x"), "{d}");
        assert_eq!(d.other.parse::<i64>().unwrap() - d.cpu.parse::<i64>().unwrap(), 1, "{d}");
        assert!(d.to_string().starts_with(&format!("after step {at}, game {game} robot 2: x is ")), "{d}");
    }

    #[test]
    fn network_values_are_compared_and_named() {
        let batch = PinnedGames { games: 2, ..PINNED[1] }.batch().unwrap();
        let mut a = batch.clone();
        CpuBackend::new(Some(1)).unwrap().play_steps(&mut a, 5).unwrap();
        let mut b = a.clone();
        // red plays a network in these games: robot 1's second value
        let s = a.nets.state_size(a.games[0].controller[0] - CTRL_NET);
        b.activations[a.games[0].act_offset as usize + s + 1] += 1;
        let d = first_difference(&a, &b).unwrap();
        assert_eq!((d.step, d.game, d.robot), (5, 0, Some(1)), "{d}");
        assert_eq!(d.field, format!("network value 1 (of {s})"));
        assert!(first_difference(&a, &a).is_none());
    }
}
