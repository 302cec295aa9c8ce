//! The subcommands of the `cellflow` binary, one module each.

pub mod bench;
pub mod check;
pub mod gui;
pub mod reproduce;
pub mod run;
pub mod scene_args;
pub mod sweep;
