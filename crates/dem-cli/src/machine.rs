//! What a result needs beside it: the machine and the CPU it ran on, the instruction-set path
//! the hot loops take, how the binary was built, and the date.

use std::time::{SystemTime, UNIX_EPOCH};

/// This machine in one line: host name, CPU count and architecture (`node7, 16 CPUs, x86_64`).
/// The host name is the one the campaign's lock files carry
/// ([`dem_scenarios::reproduce::member::host_name`]).
pub fn machine() -> String {
    let host = dem_scenarios::reproduce::member::host_name();
    let cpus = std::thread::available_parallelism().map_or(0, |n| n.get());
    format!("{host}, {cpus} CPUs, {}", std::env::consts::ARCH)
}

/// `t` as an ISO 8601 UTC time to the second, `YYYY-MM-DDTHH:MM:SSZ` (the epoch for a time
/// before it).
pub fn iso_date(t: SystemTime) -> String {
    let secs = t.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // civil from days (Howard Hinnant's algorithm)
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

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

#[cfg(test)]
mod tests {
    use std::time::{Duration, UNIX_EPOCH};

    use super::iso_date;

    #[test]
    fn iso_dates_match_the_calendar() {
        assert_eq!(iso_date(UNIX_EPOCH), "1970-01-01T00:00:00Z");
        // a leap day, and the last second of a century year that is a leap year
        let at = |s: u64| iso_date(UNIX_EPOCH + Duration::from_secs(s));
        assert_eq!(at(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(at(978_307_199), "2000-12-31T23:59:59Z");
        assert_eq!(at(1_798_761_600), "2027-01-01T00:00:00Z");
        assert_eq!(
            iso_date(UNIX_EPOCH - Duration::from_secs(5)),
            "1970-01-01T00:00:00Z"
        );
    }
}
