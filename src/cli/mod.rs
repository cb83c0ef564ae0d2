//! The `ctf` subcommands, one file each, and what they share (`common`).

pub mod ancestry;
pub mod bench;
pub mod common;
pub mod evolve;
pub mod gpu_check;
pub mod peers;
pub mod play;
pub mod render;
pub mod sweep;
pub mod tournament;
pub mod worlds;
