use clap::Parser;

fn main() {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = vkhr::cli::Cli::parse();
    if let Err(error) = vkhr::app::run(&cli) {
        // One line: the error and its causes joined by ": ".
        eprintln!("vkhr: error: {error:#}");
        std::process::exit(vkhr::app::exit_code(&error));
    }
}
