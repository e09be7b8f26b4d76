//! `derail` command-line entry: parse, dispatch, map errors to exit codes.
//! Every subcommand lives in `derail::cli`; this file only routes.

use clap::Parser;

fn main() {
    let cli = derail::cli::Cli::parse_from(derail::cli::join_negative_values(std::env::args_os()));
    match derail::cli::dispatch(cli.command) {
        Ok(()) => {}
        Err(e) => {
            // Library errors carry their own exit code (2 bad input, 1 failed run).
            let code = e
                .chain()
                .find_map(|c| c.downcast_ref::<derail::Error>())
                .map(|d| d.exit_code())
                .unwrap_or(1);
            eprintln!("error: {e:#}");
            std::process::exit(code);
        }
    }
}
