//! CPU ports of the shader algorithms that differ from the CPU reference, one ray or lane at a time, so
//! that where the GPU disagrees with the CPU the algorithm can be checked without a GPU. One file per
//! shader file it mirrors, named like it; each port is tested here equal to the reference it replaces.
//!
//! - [`sense`]: shaders/sense.wgsl `march4` (the grid walk by 5 × 5 blocks of cells, against
//!   src/sense.rs `march`), and the two steps that take an f32 result (a quotient, a square root),
//!   given that result, so that every result WGSL allows can be tried.
//! - [`net`]: shaders/net.wgsl `eval_net` (connections four to an element, against src/net.rs `eval`),
//!   with [`layout`]'s `val_at` and [`fixed`]'s `squash`.

pub mod fixed;
pub mod layout;
pub mod net;
pub mod sense;
