//! `dekf`: replay MCAP logs through the Dual EKF, simulate logs, inspect them.
//!
//! Exit codes are decided here and only here: 0 success, 1 error, 2 usage.

use clap::Parser;
use dekf_cli::{cli, commands, config};
use std::io::Write;
use std::process::ExitCode;

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

fn run(cli: &cli::Cli) -> anyhow::Result<()> {
    match &cli.command {
        cli::Command::Replay(a) => commands::replay::run_command(a, cli.quiet).map(|_| ()),
        cli::Command::Simulate(a) => commands::simulate::run(a, cli.quiet),
        cli::Command::Config => {
            let mut out = std::io::stdout().lock();
            out.write_all(config::default_toml().as_bytes())?;
            out.flush()?;
            Ok(())
        }
        cli::Command::Info(a) => commands::info::run(a),
        cli::Command::CalibrateImu(a) => commands::calibrate::run(a, cli.quiet),
    }
}

fn main() -> ExitCode {
    let cli = match cli::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
