//! The first lines every generated campaign README shares: how many members are done, and
//! the wall time the campaign took where it ran.

use dem_scenarios::reproduce::provenance::Provenance;

/// "D of P members done" and, with members missing, how many and where they are listed.
pub fn members_done(done: usize, planned: usize, missing: usize) -> String {
    let missing = if missing == 0 {
        String::new()
    } else {
        format!(" ({missing} missing, listed in summary.json)")
    };
    format!("{done} of {planned} members done{missing}")
}

/// "Wall time: … over N local run(s) on MACHINE (CPU); the drops alone … summed over their
/// processes."
pub fn wall_time(p: &Provenance) -> String {
    format!(
        "Wall time: {:.0} s over {} local run(s) on {} ({}); the drops alone {:.0} s summed over their processes.",
        p.runs_wall_time_s,
        p.runs.len(),
        p.machine,
        p.cpu_model,
        p.members_wall_time_s,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_says_what_is_missing_and_where_it_ran() {
        assert_eq!(members_done(3, 3, 0), "3 of 3 members done");
        assert_eq!(
            members_done(2, 3, 1),
            "2 of 3 members done (1 missing, listed in summary.json)"
        );
        let p = Provenance {
            runs_wall_time_s: 12.4,
            members_wall_time_s: 20.6,
            machine: "vm".into(),
            cpu_model: "AMD EPYC".into(),
            ..Provenance::default()
        };
        assert_eq!(
            wall_time(&p),
            "Wall time: 12 s over 0 local run(s) on vm (AMD EPYC); the drops alone 21 s summed over their processes."
        );
    }
}
