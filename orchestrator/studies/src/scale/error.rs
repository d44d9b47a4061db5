//! Why `swarm scale` stopped before writing its outputs.

use super::policy::TradeOffError;
use crate::campaign::figures::FigureError;
use crate::files::FileError;

/// Why a scaling study failed (a failed grid point is not one: it is reported in the
/// outcome and the others are kept).
#[derive(Debug, thiserror::Error)]
pub enum ScaleError {
    /// An output or the points on record could not be read or written.
    #[error(transparent)]
    File(#[from] FileError),
    /// The trade-off study could not record or aggregate its trials.
    #[error(transparent)]
    TradeOff(#[from] TradeOffError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] FigureError),
}
