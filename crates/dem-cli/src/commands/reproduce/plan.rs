//! `dem reproduce plan`: the campaign's member list (`plan.json`) and its Slurm array script
//! (`reproduce.sbatch`).

use std::path::Path;

use anyhow::{bail, Context, Result};
use dem_scenarios::reproduce::member::{write_atomic, CampaignDir};
use dem_scenarios::reproduce::plan::{Plan, PlanSizes};

/// Writes plan.json (refusing to replace a different plan) and reproduce.sbatch; returns the
/// plan. `cpus` and `mem_mb` size each Slurm task (default: 1 CPU and 500 MB in quick mode,
/// else 2 CPUs and 2000 MB).
pub(super) fn plan(
    out: &Path,
    sizes: PlanSizes,
    cpus: Option<u32>,
    mem_mb: Option<u32>,
) -> Result<Plan> {
    let quick = sizes.mode == dem_scenarios::reproduce::plan::QUICK_MODE;
    let plan = Plan::new(sizes);
    write_plan(out, &plan)?;
    let abs = std::fs::canonicalize(out).with_context(|| format!("resolving {}", out.display()))?;
    let exe = std::env::current_exe().context("locating the dem binary")?;
    let cpus = cpus.unwrap_or(if quick { 1 } else { 2 });
    let mem = mem_mb.unwrap_or(if quick { 500 } else { 2000 });
    let script = slurm_script(&plan, &abs, &exe, cpus, mem);
    dem_scenarios::files::create_folder(&abs.join("slurm"))?;
    write_atomic(&abs.join("reproduce.sbatch"), script.as_bytes())?;
    eprintln!(
        "planned {} members ({} mode) in {}; Slurm: sbatch {}",
        plan.members.len(),
        plan.sizes.mode,
        abs.display(),
        abs.join("reproduce.sbatch").display()
    );
    Ok(plan)
}

/// Writes `plan` as `DIR/plan.json` (and creates `DIR/members/`). An existing plan is kept if
/// it is the same, replaced if `plan` extends it (members added at the end), and refused
/// otherwise.
fn write_plan(out: &Path, plan: &Plan) -> Result<()> {
    let dir = CampaignDir::new(out);
    dem_scenarios::files::create_folder(&dir.members())?;
    if !dir.plan().exists() {
        write_atomic(&dir.plan(), serde_json::to_string_pretty(plan)?.as_bytes())?;
        return Ok(());
    }
    let old = dir.load_plan().context("reading the existing plan")?;
    let extends = plan.sizes.extends(&old.sizes)
        && old.members.len() < plan.members.len()
        && plan.members.starts_with(&old.members);
    if extends {
        // the same campaign with members added at the end (a new variant): keep going
        eprintln!(
            "{}: the plan grew from {} to {} members (finished members are kept)",
            out.display(),
            old.members.len(),
            plan.members.len()
        );
        write_atomic(&dir.plan(), serde_json::to_string_pretty(plan)?.as_bytes())?;
    } else if old != *plan {
        bail!(
            "{} holds a different campaign ({} mode, {} members, dt {} s, {:?}; {}): use another --out, or delete it to start over",
            out.display(),
            old.sizes.mode,
            old.members.len(),
            old.sizes.dt_s,
            old.sizes.integrator,
            plan_differences(&old, plan).join("; ")
        );
    }
    Ok(())
}

/// What differs between the plan in the folder (`old`) and the one asked for, setting by
/// setting: `law: PC04 there, Hertz–Mindlin … asked`; the members when the settings agree.
fn plan_differences(old: &Plan, new: &Plan) -> Vec<String> {
    let law = |p: &Plan| {
        p.sizes
            .law
            .as_ref()
            .map_or_else(|| "PC04's (no --law)".to_string(), |l| l.name())
    };
    let (Ok(serde_json::Value::Object(a)), Ok(serde_json::Value::Object(b))) = (
        serde_json::to_value(&old.sizes),
        serde_json::to_value(&new.sizes),
    ) else {
        return vec!["the settings differ".into()];
    };
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    let shown = |v: Option<&serde_json::Value>| {
        let text = v.map_or_else(|| "none".to_string(), |v| v.to_string());
        if text.chars().count() > 60 {
            format!("{}…", text.chars().take(60).collect::<String>())
        } else {
            text
        }
    };
    let mut out: Vec<String> = keys
        .into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| match k.as_str() {
            "law" if law(old) != law(new) => {
                format!("the law differs: {} there, {} asked", law(old), law(new))
            }
            "law" => format!(
                "the law file differs: {} there, {} asked",
                a.get(k).map_or_else(String::new, |v| v.to_string()),
                b.get(k).map_or_else(String::new, |v| v.to_string())
            ),
            _ => format!("{k}: {} there, {} asked", shown(a.get(k)), shown(b.get(k))),
        })
        .collect();
    if out.is_empty() {
        out.push("the settings agree but the members differ".into());
    }
    out
}

/// The Slurm script of `plan`: one array task per member, each `exe reproduce member` on
/// `cpus` threads with `mem_mb` MB, run in the campaign folder `dir` (an absolute path).
pub fn slurm_script(plan: &Plan, dir: &Path, exe: &Path, cpus: u32, mem_mb: u32) -> String {
    format!(
        "#!/bin/bash\n\
         # PC04 reproduction, {mode} mode: one array task per ensemble member ({n} members).\n\
         # Submit from any folder: sbatch {dir}/reproduce.sbatch ; then: dem reproduce collect --out {dir}\n\
         #SBATCH --job-name=pc04-reproduce\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --mem={mem_mb}M\n\
         #SBATCH --chdir={dir}\n\
         #SBATCH --output={dir}/slurm/%A_%a.out\n\
         set -euo pipefail\n\
         exec {exe} reproduce member --out {dir} --threads {cpus}\n",
        mode = plan.sizes.mode,
        n = plan.members.len(),
        last = plan.members.len() - 1,
        dir = dir.display(),
        exe = exe.display(),
    )
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use dem_scenarios::reproduce::plan::{Plan, PlanSizes};

    use super::slurm_script;

    #[test]
    fn the_slurm_script_runs_one_member_per_array_task() {
        let plan = Plan::new(PlanSizes::quick());
        let n = plan.members.len();
        let s = slurm_script(&plan, Path::new("/c/q"), Path::new("/bin/dem"), 3, 700);
        assert!(
            s.starts_with("#!/bin/bash\n# PC04 reproduction, quick mode: "),
            "{s}"
        );
        assert!(s.contains(&format!("({n} members)")), "{s}");
        assert!(s.contains(&format!("#SBATCH --array=0-{}\n", n - 1)), "{s}");
        assert!(
            s.contains("#SBATCH --cpus-per-task=3\n#SBATCH --mem=700M\n"),
            "{s}"
        );
        assert!(s.contains("#SBATCH --output=/c/q/slurm/%A_%a.out\n"), "{s}");
        assert!(
            s.ends_with("exec /bin/dem reproduce member --out /c/q --threads 3\n"),
            "{s}"
        );
    }
}
