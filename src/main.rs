use clap::Parser;
use clap::error::ErrorKind;
use rotacc::cli::{Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // One line: clap's first, without its usage and tip paragraphs.
            let text = e.render().to_string();
            let line = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("invalid arguments");
            eprintln!("rotacc: {}", line.trim_start_matches("error: "));
            return ExitCode::from(2);
        }
    };
    // Ctrl-C: drop the partial outputs (earlier results are never touched), exit 130.
    let _ = ctrlc::set_handler(|| {
        rotacc::run::remove_partial_files();
        eprintln!("rotacc: interrupted; no output written");
        std::process::exit(130);
    });
    let result = match &cli.command {
        Some(Command::Pose(args)) => rotacc::run::pose(args),
        Some(Command::Sweep(args)) => rotacc::run::sweep(args),
        None => rotacc::run::sweep(&cli.sweep),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rotacc: {e:#}");
            ExitCode::FAILURE
        }
    }
}
