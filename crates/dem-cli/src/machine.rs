//! What a speed figure needs beside it: the CPU, the instruction-set path the hot loops take,
//! and how the binary was built.

/// The CPU's model name from /proc/cpuinfo ("unknown" elsewhere).
pub fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

/// How this binary was built: profile, opt-level, target and extra rustflags.
pub fn build() -> &'static str {
    env!("DEM_BUILD")
}

/// Pins the hot loops' instruction set from `DEM_SIMD` (`generic`, `avx2`, `avx512`; unset or
/// `auto`: the best this CPU has), for any command.
pub fn apply_simd_env() -> anyhow::Result<()> {
    match std::env::var("DEM_SIMD") {
        Ok(v) => set_simd(&v).map_err(|e| anyhow::anyhow!("DEM_SIMD: {e}")),
        Err(_) => Ok(()),
    }
}

/// Pins the path named `name` (`auto` unpins).
pub fn set_simd(name: &str) -> Result<(), String> {
    use dem_core::simd::{force, SimdPath};
    let path = match name {
        "auto" => None,
        _ => Some(
            SimdPath::ALL
                .into_iter()
                .find(|p| p.name() == name)
                .ok_or_else(|| format!("unknown path {name:?}: auto, generic, avx2 or avx512"))?,
        ),
    };
    force(path).map_err(|_| {
        format!(
            "this CPU cannot run the {name} path (it has: {})",
            SimdPath::ALL
                .iter()
                .filter(|p| p.supported())
                .map(|p| p.name())
                .collect::<Vec<_>>()
                .join(", ")
        )
    })
}
