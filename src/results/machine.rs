//! What every result file records about where it was measured.

use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct Machine {
    pub cpu: String,
    pub logical_cpus: usize,
    pub backend: String,
    pub commit: String,
    pub date_unix: u64,
}

impl Machine {
    pub fn describe(backend: &str) -> Self {
        let cpu = mps_kernels::backend::cpu_model();
        let commit = std::process::Command::new("git")
            .args(["rev-parse", "--short", "HEAD"])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
            .unwrap_or_else(|| "unknown".to_string());
        Machine {
            cpu,
            logical_cpus: std::thread::available_parallelism().map_or(1, |n| n.get()),
            backend: backend.to_string(),
            commit,
            date_unix: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
        }
    }

    /// One Markdown line for the head of a result page.
    pub fn markdown(&self) -> String {
        format!(
            "Measured on {} ({} logical CPUs), best SIMD backend {}, commit {}.",
            self.cpu, self.logical_cpus, self.backend, self.commit
        )
    }
}
