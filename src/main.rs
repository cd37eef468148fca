//! The `islands` binary: parse, run, and on any error print one line and exit with 2.

mod cli;

use clap::Parser;
use islands::commands::{message, one_line};
use std::io::Write;
use std::process::ExitCode;

/// The exit code of every failure: bad arguments, bad files, failed writes.
const FAILURE: u8 = 2;

fn main() -> ExitCode {
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "{}", one_line(&e.to_string()));
            return ExitCode::from(FAILURE);
        }
    };
    #[cfg(feature = "mpi")]
    {
        use islands::experiment::cluster::Cluster;
        match Cluster::start() {
            Err(e) => {
                let _ = writeln!(std::io::stderr(), "error: {e}");
                return ExitCode::from(FAILURE);
            }
            Ok(None) => {}
            Ok(Some(cluster)) if !cluster.is_root() => {
                // A worker: it computes what rank 0 hands out, on its own threads.
                return match cluster.serve(cli.threads()) {
                    Ok(()) => ExitCode::SUCCESS,
                    Err(e) => {
                        let _ = writeln!(std::io::stderr(), "error: {e}");
                        cluster.abort(i32::from(FAILURE))
                    }
                };
            }
            Ok(Some(cluster)) => {
                let code = finish(cli.run(&cluster));
                if code == ExitCode::from(FAILURE) {
                    // The workers wait for runs: end them with the job.
                    cluster.abort(i32::from(FAILURE));
                }
                cluster.finish();
                return code;
            }
        }
    }
    finish(cli.run(&islands::experiment::Local))
}

/// The exit code of a command's result, its error printed on one line.
fn finish(result: anyhow::Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is::<cli::ClosedPipe>() => ExitCode::SUCCESS,
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "error: {}", message(e.as_ref()));
            ExitCode::from(FAILURE)
        }
    }
}
