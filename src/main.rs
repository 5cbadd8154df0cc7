use rotacc::cli::Cli;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::parse_or_exit() {
        Ok(cli) => cli,
        Err(code) => return code,
    };
    // SIGINT, SIGTERM, SIGHUP: see rotacc::run::interrupt (earlier results are never touched).
    let _ = ctrlc::set_handler(rotacc::run::on_signal);
    match rotacc::run::run(&cli) {
        Ok(()) => {
            rotacc::run::end(|| ());
            ExitCode::SUCCESS
        }
        Err(e) => {
            rotacc::run::end(|| rotacc::run::say(&format!("rotacc: {}", rotacc::run::describe(&e))));
            ExitCode::from(rotacc::run::exit_status(&e))
        }
    }
}
