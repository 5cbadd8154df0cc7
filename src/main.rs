use rotacc::cli::Cli;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::parse_or_exit() {
        Ok(cli) => cli,
        Err(code) => return code,
    };
    // Ctrl-C: drop the partial outputs (earlier results are never touched), exit 130.
    let _ = ctrlc::set_handler(|| {
        rotacc::run::remove_partial_files();
        eprintln!("rotacc: interrupted; no output written");
        std::process::exit(130);
    });
    match rotacc::run::run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rotacc: {e:#}");
            ExitCode::FAILURE
        }
    }
}
