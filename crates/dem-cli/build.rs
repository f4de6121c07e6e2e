//! Records how the binary was built (for `dem bench --json`'s `build`): the profile, the
//! optimisation level, the target and the extra rustc flags (none by default: the repository
//! builds for the toolchain's generic target and picks instruction sets at run time).

fn main() {
    let flags = std::env::var("CARGO_ENCODED_RUSTFLAGS")
        .unwrap_or_default()
        .replace('\u{1f}', " ");
    let get = |k: &str| std::env::var(k).unwrap_or_else(|_| "unknown".into());
    println!(
        "cargo:rustc-env=DEM_BUILD=profile {}, opt-level {}, target {}, rustflags [{}]",
        get("PROFILE"),
        get("OPT_LEVEL"),
        get("TARGET"),
        flags.trim()
    );
    println!("cargo:rerun-if-env-changed=CARGO_ENCODED_RUSTFLAGS");
    println!("cargo:rerun-if-env-changed=RUSTFLAGS");
}
