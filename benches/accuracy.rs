//! Speed against accuracy: `vkhr bench` from cargo. `VKHR_BENCH_PRESET` picks the preset
//! (default `standard`: the ponytail, the bear and builtin:straight at 640x360 against the
//! reference renderer, about an hour on a 2-core CPU driver, minutes on a GPU); results go to
//! `target/vkhr-bench/` (`index.html`, `results.csv`, the charts).

fn main() -> anyhow::Result<()> {
    let preset = std::env::var("VKHR_BENCH_PRESET").unwrap_or_else(|_| "standard".into());
    let args = vkhr::bench::command::BenchArgs {
        preset,
        out: std::path::PathBuf::from("target/vkhr-bench"),
        frames: None,
        samples: None,
        scenes: Vec::new(),
        validate: false,
        charts_only: false,
        gpu: None,
    };
    let outcome = vkhr::bench::command::run(&args)?;
    println!("{} scenarios -> {}", outcome.rows.len(), outcome.out.join("index.html").display());
    Ok(())
}
