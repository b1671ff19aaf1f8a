//! The process's edges: standard output that reports its errors instead of
//! panicking (a closed pipe, as in `lumen info x | head -2`, ends the
//! command quietly with the conventional status 141, 128 + SIGPIPE),
//! standard error that never panics, and temporary files removed when
//! SIGINT or SIGTERM arrives (a thread waits for the signal, removes every
//! temporary output still registered by [`crate::output::write_atomic`],
//! and exits with 128 + the signal's number, as the default action would).

use std::io::Write;

/// The exit status after a broken pipe on standard output: 128 + SIGPIPE.
pub const BROKEN_PIPE_STATUS: i32 = 141;

/// Writes `text` and a newline to standard output.
///
/// # Errors
/// The system's error; [`std::io::ErrorKind::BrokenPipe`] when the reader
/// has gone.
pub fn out(text: &str) -> std::io::Result<()> {
    let mut o = std::io::stdout().lock();
    o.write_all(text.as_bytes())?;
    o.write_all(b"\n")?;
    o.flush()
}

/// Writes `text` and a newline to standard error; a failure is ignored
/// (there is nowhere left to report it), never a panic.
pub fn err(text: &str) {
    let mut e = std::io::stderr().lock();
    let _ = e.write_all(text.as_bytes());
    let _ = e.write_all(b"\n");
}

/// Installs the SIGINT/SIGTERM cleanup (once; later calls do nothing).
/// Where signals cannot be watched the default actions stay.
pub fn install_signal_cleanup() {
    use std::sync::Once;
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        #[cfg(unix)]
        {
            use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
            if let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])
            {
                let _ = std::thread::Builder::new()
                    .name("lumen-signals".into())
                    .spawn(move || {
                        if let Some(sig) = signals.forever().next() {
                            crate::output::remove_temporaries();
                            std::process::exit(128 + sig);
                        }
                    });
            }
        }
    });
}
