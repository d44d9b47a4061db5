//! How a child process learns that it must stop: the orchestrator's stop byte on its
//! stdin, or end of file there (the orchestrator is gone).

use std::io::Read;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use super::control::STOP_BYTE;

/// Raised by [`watch_stdin`].
#[derive(Clone, Default)]
pub(crate) struct StopFlags {
    /// Stop: the orchestrator asked, or is gone.
    stop: Arc<AtomicBool>,
    /// The orchestrator is gone (end of file on stdin): nobody else will clean up.
    orphaned: Arc<AtomicBool>,
}

impl StopFlags {
    /// True once the process must stop.
    pub fn stop(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }

    /// True once the orchestrator is gone.
    pub fn orphaned(&self) -> bool {
        self.orphaned.load(Ordering::SeqCst)
    }
}

/// Watches stdin on a thread: the stop byte or end-of-file (the orchestrator is gone)
/// raise the returned flags.
pub(crate) fn watch_stdin(mut stdin: impl Read + Send + 'static) -> StopFlags {
    let flags = StopFlags::default();
    let f = flags.clone();
    std::thread::spawn(move || {
        let mut b = [0u8; 1];
        loop {
            match stdin.read(&mut b) {
                Ok(1) if b[0] == STOP_BYTE => break,
                Ok(1) => continue,
                _ => {
                    f.orphaned.store(true, Ordering::SeqCst);
                    break;
                }
            }
        }
        f.stop.store(true, Ordering::SeqCst);
    });
    flags
}
