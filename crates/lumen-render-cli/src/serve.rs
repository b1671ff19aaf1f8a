//! `lumen serve`: the lecture as a live page (the `lumen-serve` crate).

use std::net::IpAddr;
use std::path::PathBuf;

use clap::Args;

use crate::cli::CliError;

/// Arguments of `lumen serve`.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// A .toml scene file or .gltf/.glb model to open first.
    pub scene: Option<PathBuf>,
    /// The folder whose scene files and models the page may open (default:
    /// the current directory).
    #[arg(long, default_value = ".")]
    pub root: PathBuf,
    /// The address to listen on. Anything but loopback makes the page (and
    /// the files under --root) reachable by others: it has to be asked for.
    #[arg(long, default_value = "127.0.0.1")]
    pub host: IpAddr,
    /// The port (0: any free port).
    #[arg(long, default_value_t = 8765)]
    pub port: u16,
}

/// Runs the server until Ctrl-C, printing its URL.
///
/// # Errors
/// The root or the file cannot be used, or the address cannot be bound.
pub fn run(args: &ServeArgs) -> Result<(), CliError> {
    if !args.host.is_loopback() {
        eprintln!(
            "lumen: serving on {} (not loopback): anyone who can reach it can use the page \
             and open the files under {}",
            args.host,
            args.root.display()
        );
    }
    let config = lumen_serve::Config {
        root: args.root.clone(),
        argument: args.scene.clone(),
        host: args.host,
        port: args.port,
    };
    lumen_serve::run_blocking(&config, |url| {
        println!("lumen serve: open {url} (Ctrl-C stops)");
        use std::io::Write as _;
        let _ = std::io::stdout().flush();
    })
    .map_err(|e| CliError::File {
        path: args.scene.clone().unwrap_or_else(|| args.root.clone()),
        message: e.to_string(),
    })
}
