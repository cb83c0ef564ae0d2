//! What a finished game says, typed: who won ([`Winner`]), and per team one [`TeamRecord`] that fitness,
//! tournaments, selection and the JSON output all use. Backends produce [`Outcome`]s (the 32-byte
//! record the shaders write); everything else reads them through [`Outcome::result`] and
//! [`Outcome::team`].

use crate::fixed;
use crate::layout::{Game, Outcome, GREEN_WINS, RED_WINS, RUNNING};
use serde::Serialize;

/// The end of a game; serialised as `"red"`, `"green"` or `"draw"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Winner {
    Red,
    Green,
    Draw,
}

/// One team's result; serialised as `"win"`, `"loss"` or `"draw"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TeamResult {
    Win,
    Loss,
    Draw,
}

/// Teams of a game: red is 0, green 1 (the order of every per-team array).
pub const RED: usize = 0;
pub const GREEN: usize = 1;

/// What one game said about one team.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TeamRecord {
    pub result: TeamResult,
    /// The largest distance from its start that the team's best robot reached, in units.
    #[serde(rename = "best_distance")]
    pub distance: f64,
    /// Some robot of the team was stuck in some window.
    pub stuck: bool,
    /// The team's network produced an output outside [-1, 1].
    pub saturated: bool,
    /// The step at which the team captured the goal (1-based); 0 unless it won. The game's capture
    /// step is in [`GameResult`], so the JSON leaves it out here.
    #[serde(skip)]
    pub capture_step: u32,
    /// The closest the team's robots came to the opponent goal's centre (the start included), in units.
    pub approach: f64,
}

impl Winner {
    /// What an outcome code says ([`Game::outcome`]): `None` while the game runs.
    pub fn of_code(code: u32) -> Option<Winner> {
        match code {
            RUNNING => None,
            RED_WINS => Some(Winner::Red),
            GREEN_WINS => Some(Winner::Green),
            _ => Some(Winner::Draw),
        }
    }

    /// A win of team `team` ([`RED`] or [`GREEN`]).
    pub fn team(team: usize) -> Winner {
        if team == RED {
            Winner::Red
        } else {
            Winner::Green
        }
    }

    /// The JSON name: "red", "green" or "draw".
    pub fn name(self) -> &'static str {
        match self {
            Winner::Red => "red",
            Winner::Green => "green",
            Winner::Draw => "draw",
        }
    }
}

impl TeamRecord {
    pub fn won(&self) -> bool {
        self.result == TeamResult::Win
    }
    pub fn lost(&self) -> bool {
        self.result == TeamResult::Loss
    }
}

/// The result of one game, as `ctf play --json` writes it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GameResult {
    pub outcome: Winner,
    pub capture_step: Option<u32>,
    pub steps: u32,
    pub red: TeamRecord,
    pub green: TeamRecord,
}

impl Game {
    /// Whether the game is still being played.
    pub fn running(&self) -> bool {
        self.outcome == RUNNING
    }

    /// Who won, once the game has ended.
    pub fn winner(&self) -> Option<Winner> {
        Winner::of_code(self.outcome)
    }
}

impl Outcome {
    /// FNV-1a over outcome records: equal hashes mean equal results (`ctf bench` prints it).
    /// `goal_d2`, a measurement added after the hash was pinned, is hashed as 0.
    pub fn hash(all: &[Outcome]) -> u64 {
        let all: Vec<Outcome> = all.iter().map(|o| Outcome { goal_d2: [0; 2], ..*o }).collect();
        fixed::fnv1a(bytemuck::cast_slice(&all), fixed::FNV_OFFSET)
    }

    /// Who won (a record is of a finished game; a running one's would read as a draw).
    pub fn winner(&self) -> Winner {
        Winner::of_code(self.outcome).unwrap_or(Winner::Draw)
    }

    /// Team `team`'s record ([`RED`] or [`GREEN`]).
    pub fn team(&self, team: usize) -> TeamRecord {
        let result = match (self.winner(), team) {
            (Winner::Red, RED) | (Winner::Green, GREEN) => TeamResult::Win,
            (Winner::Draw, _) => TeamResult::Draw,
            _ => TeamResult::Loss,
        };
        TeamRecord {
            result,
            distance: (self.best_d2[team] as f64).sqrt() / 64.0,
            stuck: self.flags & (4 << team) != 0,
            saturated: self.flags & (1 << team) != 0,
            capture_step: if result == TeamResult::Win { self.capture_step } else { 0 },
            approach: (self.goal_d2[team] as f64).sqrt() / 64.0,
        }
    }

    pub fn result(&self) -> GameResult {
        GameResult {
            outcome: self.winner(),
            capture_step: (self.capture_step > 0).then_some(self.capture_step),
            steps: self.step,
            red: self.team(RED),
            green: self.team(GREEN),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::DRAW;

    #[test]
    fn each_team_reads_its_own_half_of_an_outcome() {
        let o = Outcome {
            outcome: GREEN_WINS,
            step: 90,
            capture_step: 90,
            flags: 0b0110,
            best_d2: [64 * 64 * 4, 64 * 64 * 9],
            goal_d2: [64 * 64 * 25, 64 * 64 * 36],
        };
        let (r, g) = (o.team(RED), o.team(GREEN));
        assert_eq!((r.result, g.result), (TeamResult::Loss, TeamResult::Win));
        assert_eq!((r.distance, g.distance), (2.0, 3.0));
        assert_eq!((r.saturated, g.saturated, r.stuck, g.stuck), (false, true, true, false));
        assert_eq!((r.capture_step, g.capture_step), (0, 90));
        let json = serde_json::to_value(o.result()).unwrap();
        assert_eq!(json["outcome"], "green");
        assert_eq!(o.winner().name(), "green");
        assert_eq!(json["red"]["result"], "loss");
        assert_eq!(json["green"]["best_distance"], 3.0);
        assert!(json["green"].get("capture_step").is_none());
        let d = Outcome { outcome: DRAW, ..o };
        assert_eq!((d.winner(), d.team(RED).result, d.team(GREEN).capture_step), (Winner::Draw, TeamResult::Draw, 0));
    }
}
