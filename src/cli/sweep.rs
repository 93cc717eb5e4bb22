//! `emvib sweep`: run a parameter sweep locally on every core, as one case
//! or chunk of a Slurm job array, write the array script, or merge results.
use crate::error::{Error, Result};
use crate::sweep;
use std::path::PathBuf;

/// Run a parameter sweep (TOML sweep file) and write one results table.
#[derive(clap::Args, Debug)]
pub struct SweepCmd {
    /// Sweep file (TOML).
    pub file: PathBuf,
    /// Results folder (default results/<sweep>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Parallel cases (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Re-run cases that already have a current result.
    #[arg(long)]
    pub force: bool,
    /// Run only this task (a case, or a chunk of cases with --chunk): `--case $SLURM_ARRAY_TASK_ID`.
    #[arg(long, value_name = "K")]
    pub case: Option<usize>,
    /// Cases per task for --case and --slurm (default 1).
    #[arg(long, default_value_t = 1)]
    pub chunk: usize,
    /// Write the Slurm job-array script (<out>/<sweep>.sbatch) instead of running.
    #[arg(long)]
    pub slurm: bool,
    /// Merge the per-case results into the table (after a job array).
    #[arg(long)]
    pub collect: bool,
    /// List the cases and their overrides, run nothing.
    #[arg(long)]
    pub list: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl SweepCmd {
    pub fn exec(self) -> Result<u8> {
        let modes = [self.case.is_some(), self.slurm, self.collect, self.list]
            .iter()
            .filter(|b| **b)
            .count();
        if modes > 1 {
            return Err(Error::input(
                "emvib sweep",
                "--case, --slurm, --collect and --list exclude each other",
            ));
        }
        if self.chunk == 0 {
            return Err(Error::input("--chunk", "must be at least 1"));
        }
        let plan = sweep::plan(&self.file, self.out.as_deref())?;
        if self.list {
            println!(
                "sweep '{}': {} cases; results in {}",
                plan.name,
                plan.cases.len(),
                plan.out.display()
            );
            for c in &plan.cases {
                let done = if sweep::is_done(&plan, c) {
                    " (done)"
                } else {
                    ""
                };
                println!(
                    "  {:>5} {:<16} {} {}{done}",
                    c.index,
                    c.name,
                    c.description.display(),
                    c.sets.join(" ")
                );
            }
            return Ok(0);
        }
        if self.slurm {
            let exe = std::env::current_exe().map_err(|e| Error::output("emvib", e))?;
            let (p, tasks) = sweep::slurm::write_script(&plan, self.chunk, &exe)?;
            println!(
                "wrote {} ({} array tasks for {} cases)\nsubmit: sbatch {}\nthen:   emvib sweep {} --out {} --collect",
                p.display(),
                tasks,
                plan.cases.len(),
                p.display(),
                self.file.display(),
                plan.out.display()
            );
            return Ok(0);
        }
        if self.collect {
            let results = sweep::table::gather(&plan);
            let failed = results
                .iter()
                .flatten()
                .filter(|r| r.error.is_some())
                .count();
            let (csv, arrow) = sweep::table::write(&plan, &results)?;
            println!(
                "{} cases ({failed} failed)\nwrote {}\nwrote {}",
                plan.cases.len(),
                csv.display(),
                arrow.display()
            );
            return Ok(0);
        }
        let stop = crate::sim::interrupt::install();
        if let Some(task) = self.case {
            let which = sweep::task_cases(&plan, task, self.chunk)?;
            let r = sweep::run_cases(&plan, &which, 1, self.force, false, stop)?;
            for (n, e) in &r.failed {
                eprintln!("case {n} failed: {e}");
            }
            if r.interrupted {
                eprintln!(
                    "interrupted by {}: unfinished cases are not recorded",
                    crate::sim::interrupt::received().unwrap_or("a signal")
                );
                return Ok(crate::sim::interrupt::EXIT_INTERRUPTED);
            }
            if !self.quiet {
                println!(
                    "task {task}: {} case(s) run, {} already done, {} failed; results in {}",
                    r.ran,
                    r.skipped,
                    r.failed.len(),
                    plan.out.join("cases").display()
                );
            }
            return Ok(0);
        }
        let jobs = self.jobs.unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        });
        let all: Vec<usize> = (0..plan.cases.len()).collect();
        let r = sweep::run_cases(&plan, &all, jobs, self.force, !self.quiet, stop)?;
        for (n, e) in &r.failed {
            eprintln!("case {n} failed: {e}");
        }
        if r.interrupted {
            eprintln!(
                "interrupted by {}: {} case(s) finished are kept; run the sweep again to continue",
                crate::sim::interrupt::received().unwrap_or("a signal"),
                r.ran
            );
            return Ok(crate::sim::interrupt::EXIT_INTERRUPTED);
        }
        let results = sweep::table::gather(&plan);
        let (csv, arrow) = sweep::table::write(&plan, &results)?;
        if !self.quiet {
            println!(
                "sweep '{}': {} cases ({} run on {jobs} threads in {:.2} s, {} already done, {} failed)\nwrote {}\nwrote {}",
                plan.name,
                plan.cases.len(),
                r.ran,
                r.wall_s,
                r.skipped,
                r.failed.len(),
                csv.display(),
                arrow.display()
            );
        }
        Ok(0)
    }
}
