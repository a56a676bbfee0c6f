use clap::error::ErrorKind;
use clap::Parser;

fn main() {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = match vkhr::cli::Cli::try_parse() {
        Ok(cli) => cli,
        // clap's own help and version text, exit 0.
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => e.exit(),
        Err(e) => {
            // A usage error: one line, exit code 2.
            eprintln!("{}", vkhr::cli::usage_error_line(&e));
            std::process::exit(2);
        }
    };
    if let Err(error) = vkhr::app::run(&cli) {
        // One line: the error and its causes joined by ": ".
        eprintln!("vkhr: error: {error:#}");
        std::process::exit(vkhr::app::exit_code(&error));
    }
}
