//! The commands, one file each; each returns what went wrong as a [`crate::error::CliError`].

pub mod learn;
pub mod reproduce;
pub mod run;
pub mod scale;
pub mod viz;
