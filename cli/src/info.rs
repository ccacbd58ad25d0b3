//! `mps info`: what this binary can do on this machine.

use mps_kernels::formats::format_descriptions;
use mps_kernels::{backend::cpu_features, Backend, Precision, SolverKind};

pub fn info(backend: Backend) {
    println!("mps {}", env!("CARGO_PKG_VERSION"));
    let features: Vec<String> = cpu_features()
        .into_iter()
        .map(|(name, found)| format!("{name}{}", if found { "+" } else { "-" }))
        .collect();
    println!("CPU features:  {}", features.join(" "));
    println!("SIMD backend:  {backend}");
    println!("precisions:    {}", Precision::NAMES.join(", "));
    println!("solvers:       {}", SolverKind::NAMES.join(", "));
    println!("formats:");
    for (name, description) in format_descriptions() {
        println!("  {name:<9} {description}");
    }
}
