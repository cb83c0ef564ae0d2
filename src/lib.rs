//! ctf-evo: evolving neural Capture-the-Flag robot controllers with a bit-exact batched evaluator.
//!
//! The data flow: [`world`] → a [`game::Batch`] of games in flat arrays → a [`backend::Backend`] steps it
//! ([`sense`], [`net`], [`control`], [`game`] rules, all integer fixed point as in [`fixed`]) → per-game
//! results. [`report`] and `cli` sit at the edges.

pub mod backend;
pub mod behaviour;
pub mod bench;
pub mod blocks;
pub mod config;
pub mod conformance;
pub mod control;
pub mod eval;
pub mod evolve;
pub mod fixed;
pub mod game;
pub mod lanes;
pub mod layout;
pub mod lock;
pub mod maze;
pub mod memory;
pub mod net;
pub mod oracle;
pub mod player;
pub mod plot;
pub mod replay;
pub mod report;
pub mod result;
pub mod rng;
pub mod role;
pub mod rundir;
pub mod sense;
pub mod start;
pub mod step;
pub mod stream;
pub mod sweep;
pub mod vecenv;
pub mod world;
