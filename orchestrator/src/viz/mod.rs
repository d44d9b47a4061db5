//! Seeing a recorded run: one frame as an image, or the whole run as an HTML page.
//!
//! - [`palette`]: the colours, shared by the images and the replay page;
//! - [`layout`]: where a point of the arena lands on the picture;
//! - [`font`]: a small pixel font, so images need no system font;
//! - [`render`]: one frame, drawn with `plotters` (PNG or SVG);
//! - [`replay`]: the self-contained HTML replay.

pub mod font;
pub mod layout;
pub mod palette;
pub mod render;
pub mod replay;
