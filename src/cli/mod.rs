//! The `ctf` subcommands that live in files of their own.

pub mod ancestry;
pub mod bench;
pub mod gpu_check;
pub mod render;
pub mod sweep;
pub mod worlds;
