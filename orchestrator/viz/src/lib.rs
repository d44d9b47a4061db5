//! Seeing a trial: recording it, then one frame as an image or the whole run as an HTML
//! page.
//!
//! - [`record`]: a trial to MCAP and back;
//! - [`palette`]: the colours, shared by the images and the replay page;
//! - [`layout`]: where a point of the arena lands on the picture;
//! - [`font`]: a small pixel font, so images need no system font;
//! - [`render`]: one frame, drawn with `plotters` (PNG or SVG);
//! - [`replay`]: the self-contained HTML replay.

#![warn(missing_docs)]

pub mod font;
pub mod layout;
pub mod palette;
pub mod record;
pub mod render;
pub mod replay;
