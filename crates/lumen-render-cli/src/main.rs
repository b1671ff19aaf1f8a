//! The `lumen` command: see the library's documentation (`lumen_render_cli`) and
//! `lumen --help`.

use std::io::Write as _;

fn main() {
    // A last resort: a bug must not print a panic trace at the user. Errors
    // are reported by `main_with_args`; this hook only catches what escapes.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".to_owned());
        let place = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        // Never eprintln! here: a failing write would panic inside the hook.
        let _ = writeln!(
            std::io::stderr(),
            "lumen: internal error: {}{place}",
            msg.replace('\n', " ")
        );
    }));
    std::process::exit(lumen_render_cli::cli::main_with_args(std::env::args_os()));
}
