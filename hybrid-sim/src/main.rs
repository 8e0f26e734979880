//! `hybrid-sim`: argument parsing only; the commands are in [`hybrid_sim::cli`] (exit
//! status documented there).
//!
//! * `hybrid-sim run [--scenario FILE] [--controller pd|fuzzy|fuzzy_no_inv_ke] [--force exp|step] [--out DIR]`
//! * `hybrid-sim compare [--scenario FILE]... [--force F]... [--controller C]... [--out DIR] [--duration S]`
//! * `hybrid-sim sweep [--runs N] [--seed S] [--scenario FILE] [--out DIR] [range options]`
//! * `hybrid-sim tune [--train-draws N] [--test-draws N] [--seed S] [--scenario FILE] [--out DIR] [--max-iters N] ...`

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use hybrid_sim::cli::{self, CompareArgs, RunArgs, SweepArgs, TuneArgs};

#[derive(Parser)]
#[command(name = "hybrid-sim", version, about = "Hybrid force/position control simulator")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one scenario with one controller and one force profile.
    Run(RunArgs),
    /// Run every scenario × force profile × controller; write CSVs, figures and metrics.
    Compare(CompareArgs),
    /// Monte-Carlo robustness sweep: draw plants/environments from ranges, run every
    /// controller and force profile on each draw (in parallel); write runs.csv,
    /// summary.md and figures.
    Sweep(SweepArgs),
    /// Tune the fuzzy controller's scaling factors (Nelder–Mead) on training draws of the
    /// sweep; report on held-out draws against PD and the paper's factors; write the tuned
    /// scenario file.
    Tune(TuneArgs),
}

fn main() -> miette::Result<ExitCode> {
    match Cli::parse().command {
        Command::Run(a) => cli::run(a),
        Command::Compare(a) => cli::compare(a),
        Command::Sweep(a) => cli::sweep(a),
        Command::Tune(a) => cli::tune(a),
    }
}
