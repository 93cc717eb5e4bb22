//! The Slurm job-array script of a sweep (`emvib sweep FILE --slurm`).
//!
//! One array task per chunk of cases (`--chunk M`, default one case per
//! task) runs `emvib sweep FILE --case $SLURM_ARRAY_TASK_ID [--chunk M]`,
//! which writes the per-case result files; `emvib sweep FILE --collect`
//! merges them into the table. Paths in the script are absolute, so it can
//! be submitted from anywhere (`sbatch <script>`).

use super::Plan;
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

fn abs(p: &Path) -> Result<PathBuf> {
    if p.is_absolute() {
        return Ok(p.to_path_buf());
    }
    let cwd = std::env::current_dir().map_err(|e| Error::output(".", e))?;
    Ok(cwd.join(p))
}

fn quote(p: &Path) -> String {
    let s = p.display().to_string();
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// Writes `<out>/<sweep>.sbatch` and the folder for the task logs; returns
/// the script path and the number of array tasks.
pub fn write_script(plan: &Plan, chunk: usize, exe: &Path) -> Result<(PathBuf, usize)> {
    let chunk = chunk.max(1);
    let tasks = plan.cases.len().div_ceil(chunk);
    let out = abs(&plan.out)?;
    let logs = out.join("slurm");
    std::fs::create_dir_all(&logs).map_err(|e| Error::output(&logs, e))?;
    let cwd = std::env::current_dir().map_err(|e| Error::output(".", e))?;
    let chunk_arg = if chunk > 1 {
        format!(" --chunk {chunk}")
    } else {
        String::new()
    };
    let text = format!(
        "#!/bin/bash\n\
         # Slurm job array of the emvib sweep '{name}': {n} cases, {tasks} tasks of up to {chunk} case(s).\n\
         # Submit: sbatch {script}; then merge: emvib sweep {file} --out {out_q} --collect\n\
         #SBATCH --job-name=emvib-{name}\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={logs}/%A_%a.out\n\
         #SBATCH --chdir={cwd}\n\
         set -euo pipefail\n\
         exec {exe} sweep {file} --out {out_q} --case \"$SLURM_ARRAY_TASK_ID\"{chunk_arg}\n",
        name = plan.name,
        n = plan.cases.len(),
        script = quote(&out.join(format!("{}.sbatch", plan.name))),
        file = quote(&abs(&plan.path)?),
        out_q = quote(&out),
        last = tasks - 1,
        logs = logs.display(),
        cwd = cwd.display(),
        exe = quote(exe),
    );
    let path = out.join(format!("{}.sbatch", plan.name));
    crate::cli::write_file(&path, &text)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755));
    }
    Ok((path, tasks))
}
