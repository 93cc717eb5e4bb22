use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    // Behave like other command-line tools when the reader of stdout goes
    // away (`emvib modal … | head`): end quietly instead of failing on write.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // Built for x86-64-v3 (.cargo/config.toml): say so on an older CPU instead
    // of dying on an illegal instruction somewhere in a run.
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    if !(std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")) {
        eprintln!(
            "error: this emvib build needs an x86-64-v3 CPU (AVX2 and FMA), which this one is not; \
             rebuild it for the x86-64 baseline with RUSTFLAGS=\"\" cargo build --release"
        );
        return ExitCode::from(2);
    }
    let cli = emvib::cli::Cli::parse();
    ExitCode::from(emvib::cli::main_with(cli))
}
