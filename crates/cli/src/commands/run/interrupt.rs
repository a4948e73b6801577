//! Stopping a run by SIGINT (Ctrl-C) or SIGTERM.
//!
//! From the start of the schedule on, the first such signal only records itself (the
//! handler stores the signal's number in an atomic and does nothing else); the observer
//! looks at it between steps, so the run stops at the end of the step under way: it
//! writes its checkpoint and live outputs, `status.txt` becomes `incomplete: interrupted
//! (resume with blockfrac run --resume DIR)`, and the process exits with 128 + the
//! signal's number (130 for SIGINT, 143 for SIGTERM), as a shell reports a process ended
//! by it. A second signal while the run is stopping ends the process at once, by the
//! signal's default action: the folder keeps the checkpoint before (every file is
//! replaced atomically). Before the schedule (meshing, calibration, stages 1 and 2) a
//! signal ends the process at once too: there is nothing to checkpoint yet.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::flag;

use crate::commands::CliError;

/// The last stopping signal received (0: none).
static SIGNAL: AtomicUsize = AtomicUsize::new(0);
/// Whether a stopping signal was received: the next one takes its default action.
static STOPPING: AtomicBool = AtomicBool::new(false);

/// The signals that stop a run at the end of its step.
const SIGNALS: [i32; 2] = [SIGINT, SIGTERM];

/// Route SIGINT and SIGTERM to the stop request, for the rest of the process.
pub(super) fn install() -> Result<(), CliError> {
    let failed =
        |e: std::io::Error| CliError::Failed(format!("cannot handle SIGINT and SIGTERM: {e}"));
    for signal in SIGNALS {
        // The default action first: it acts only once a signal has been received (the
        // actions of a signal run in the order they were registered).
        flag::register_conditional_default(signal, &STOPPING).map_err(failed)?;
        flag::register_usize(signal, &SIGNAL, signal as usize).map_err(failed)?;
        flag::register(signal, &STOPPING).map_err(failed)?;
    }
    Ok(())
}

/// The signal that asked the run to stop, if one did.
pub(super) fn requested() -> Option<i32> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        s => i32::try_from(s).ok(),
    }
}

/// The name of a signal ("SIGTERM").
pub(super) fn name(signal: i32) -> String {
    signal_hook::low_level::signal_name(signal)
        .map_or_else(|| format!("signal {signal}"), str::to_string)
}
