//! What every result file records about where and from what it was measured.

use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct Machine {
    pub cpu: String,
    pub logical_cpus: usize,
    pub backend: String,
    /// `git rev-parse --short HEAD` of the working directory's checkout, or "unknown".
    pub commit: String,
    /// Whether tracked files differed from that commit when the page was made; the pages
    /// under docs/results/ do not count (one `mps results` run rewrites them in turn).
    pub dirty: Option<bool>,
    pub date_unix: u64,
}

/// `git <args>` in the working directory, if git answers.
fn git(args: &[&str]) -> Option<String> {
    std::process::Command::new("git")
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

impl Machine {
    pub fn describe(backend: &str) -> Self {
        let commit = git(&["rev-parse", "--short", "HEAD"]);
        let dirty = commit
            .as_ref()
            .and_then(|_| {
                git(&[
                    "status",
                    "--porcelain",
                    "--untracked-files=no",
                    "--",
                    ":(top,exclude)docs/results",
                ])
            })
            .map(|changes| !changes.is_empty());
        Machine {
            cpu: mps_kernels::backend::cpu_model(),
            logical_cpus: std::thread::available_parallelism().map_or(1, |n| n.get()),
            backend: backend.to_string(),
            commit: commit.unwrap_or_else(|| "unknown".to_string()),
            dirty,
            date_unix: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
        }
    }

    /// The head of a result page: the command that made it, the commit and whether the tree
    /// was dirty, and the machine.
    pub fn stamp(&self, command: &str) -> String {
        let dirty = match self.dirty {
            Some(true) => "dirty tree: yes (uncommitted changes were measured)",
            Some(false) => "dirty tree: no",
            None => "dirty tree: unknown",
        };
        format!(
            "Produced by `{command}` at commit {} ({dirty}) on {} ({} logical CPUs), best SIMD \
             backend {}.",
            self.commit, self.cpu, self.logical_cpus, self.backend
        )
    }
}
