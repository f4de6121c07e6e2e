//! A campaign folder: `plan.json`, `members/`, `beds/`, `runs.jsonl`; reading its plan and
//! its finished results.

use std::io::Read as _;
use std::path::{Path, PathBuf};

use crate::error::ScenarioError;
use crate::reproduce::plan::{Member, Plan};
use crate::reproduce::result::MemberResult;

/// Paths of a campaign folder.
#[derive(Clone, Debug)]
pub struct CampaignDir {
    /// The folder.
    pub root: PathBuf,
}

impl CampaignDir {
    /// A campaign folder at `root`.
    pub fn new(root: &Path) -> Self {
        Self {
            root: root.to_path_buf(),
        }
    }
    /// Refuses to run a member when `members/` or `beds/` is a symbolic link (or not a
    /// folder): the member's bed and result would be written wherever the link points.
    /// Reading through links (`dem collect` on linked members) stays allowed.
    pub fn check_writable(&self) -> Result<(), ScenarioError> {
        crate::files::check_folder(&self.members())?;
        crate::files::check_folder(&self.beds())
    }
    /// `plan.json`.
    pub fn plan(&self) -> PathBuf {
        self.root.join("plan.json")
    }
    /// Member results.
    pub fn members(&self) -> PathBuf {
        self.root.join("members")
    }
    /// Bed snapshots shared by the members.
    pub fn beds(&self) -> PathBuf {
        self.root.join("beds")
    }
    /// One JSON line per local run of the campaign (`dem reproduce`): what it cost in wall
    /// time, for the provenance.
    pub fn runs_log(&self) -> PathBuf {
        self.root.join("runs.jsonl")
    }
    /// Result file of `member`: `ID.json`, or `ID.json.gz` for the figure run, whose
    /// Fig. 1/3/4 data make it 7.5 MB of JSON (1.4 MB compressed), small enough to commit.
    pub fn result(&self, member: &Member) -> PathBuf {
        let ext = if member.figure_run { "json.gz" } else { "json" };
        self.members().join(format!("{}.{ext}", member.id))
    }

    /// The bed snapshot `member` drops on: `beds/KEY.snap`, or under a law file's law its own
    /// `beds/KEY_law-CRC.snap` (CRC-32 of the law's JSON), prepared under that law. The one
    /// name the preparation, the bed lock and the pool all look for.
    pub fn bed_file(&self, member: &Member) -> Result<PathBuf, ScenarioError> {
        let key = member.bed.key();
        let Some(spec) = &member.law else {
            return Ok(self.beds().join(format!("{key}.snap")));
        };
        let json = serde_json::to_vec(spec)
            .map_err(|e| ScenarioError::Analysis(format!("serialising the law: {e}")))?;
        Ok(self
            .beds()
            .join(format!("{key}_law-{:08x}.snap", crc32fast::hash(&json))))
    }

    /// Reads a result file, decompressing a `.gz` one.
    fn read_result(path: &Path) -> Option<Vec<u8>> {
        let bytes = std::fs::read(path).ok()?;
        if path.extension().is_some_and(|e| e == "gz") {
            let mut out = Vec::new();
            flate2::read::GzDecoder::new(bytes.as_slice())
                .read_to_end(&mut out)
                .ok()?;
            Some(out)
        } else {
            Some(bytes)
        }
    }
    /// Loads `plan.json`.
    pub fn load_plan(&self) -> Result<Plan, ScenarioError> {
        let path = self.plan();
        let text = std::fs::read_to_string(&path).map_err(|e| ScenarioError::io(&path, e))?;
        let plan: Plan = serde_json::from_str(&text).map_err(|e| ScenarioError::Parse {
            path: path.display().to_string(),
            line: e.line(),
            reason: dem_core::error::report(&e),
        })?;
        // every use of a plan may count on a first and a last member
        if plan.members.is_empty() {
            return Err(ScenarioError::Parse {
                path: path.display().to_string(),
                line: 0,
                reason: "the plan has no members (make it again with `dem reproduce plan`)".into(),
            });
        }
        check_members(&plan).map_err(|reason| ScenarioError::Parse {
            path: path.display().to_string(),
            line: 0,
            reason,
        })?;
        Ok(plan)
    }
    /// The finished result of `member`, if its file is complete and belongs to this member
    /// (a half-written or foreign file counts as not done; so does a malformed one, which
    /// [`CampaignDir::load_finished`] reports).
    pub fn finished(&self, member: &Member) -> Option<MemberResult> {
        self.load_finished(member).ok().flatten()
    }
    /// The finished result of `member` as [`CampaignDir::finished`] finds it, or the error
    /// naming the file and the field when its arrays that go together differ in length.
    pub fn load_finished(&self, member: &Member) -> Result<Option<MemberResult>, ScenarioError> {
        // a figure run written before it was compressed is still found
        let plain = self.members().join(format!("{}.json", member.id));
        let (path, bytes) = match Self::read_result(&self.result(member)) {
            Some(b) => (self.result(member), b),
            None => match Self::read_result(&plain) {
                Some(b) => (plain, b),
                None => return Ok(None),
            },
        };
        let Ok(r) = serde_json::from_slice::<MemberResult>(&bytes) else {
            return Ok(None);
        };
        if r.member != *member {
            return Ok(None);
        }
        r.check_lengths().map_err(|reason| ScenarioError::Parse {
            path: path.display().to_string(),
            line: 0,
            reason,
        })?;
        Ok(Some(r))
    }
}

/// The plan's members are what its mode plans: every id a file name (it is joined to
/// `members/`: no `..`, no separator, no absolute path, see
/// [`crate::files::check_file_name`]) and no id twice, `members[i].index == i`, the mode one
/// of the seven, the sensitivity study's members (and only its) changing the model, the
/// calibration's and a calibrated set's (and only theirs) carrying a parameter set, and the
/// factorial map's (and only its) a cell.
fn check_members(plan: &Plan) -> Result<(), String> {
    use crate::reproduce::plan::{FULL_MODE, QUICK_MODE, STRENGTH_MODE};
    let again = "make the plan again with `dem reproduce plan`";
    let mode = plan.sizes.mode.as_str();
    let modes = [
        FULL_MODE,
        STRENGTH_MODE,
        QUICK_MODE,
        crate::reproduce::knob::MODE,
        crate::reproduce::parameter::MODE,
        crate::reproduce::parameter::CALIBRATED_MODE,
        crate::reproduce::factorial::MODE,
    ];
    if !modes.contains(&mode) {
        return Err(format!(
            "sizes.mode {mode:?} is not a campaign mode (one of {}; {again})",
            modes.join(", ")
        ));
    }
    let sensitivity = mode == crate::reproduce::knob::MODE;
    let calibration = mode == crate::reproduce::parameter::MODE
        || mode == crate::reproduce::parameter::CALIBRATED_MODE;
    let factorial = mode == crate::reproduce::factorial::MODE;
    let mut ids = std::collections::HashMap::new();
    for (k, m) in plan.members.iter().enumerate() {
        crate::files::check_file_name(&m.id).map_err(|why| {
            format!(
                "members[{k}].id {:?} {why}: a member id names its result file in members/ ({again})",
                m.id
            )
        })?;
        if let Some(first) = ids.insert(m.id.as_str(), k) {
            return Err(format!(
                "members[{first}] and members[{k}] have one id {:?}: their results would overwrite each other ({again})",
                m.id
            ));
        }
        if m.index != k {
            return Err(format!(
                "members[{k}].index = {}: a member's index is its place in the plan ({again})",
                m.index
            ));
        }
        if m.change.is_some() != sensitivity {
            return Err(format!(
                "members[{k}] ({}) {} the model but sizes.mode is {mode:?} ({again})",
                m.id,
                if sensitivity {
                    "does not change"
                } else {
                    "changes"
                }
            ));
        }
        if m.cell.is_some() != factorial {
            return Err(format!(
                "members[{k}] ({}) {} but sizes.mode is {mode:?} ({again})",
                m.id,
                if factorial {
                    "has no factorial cell"
                } else {
                    "is a factorial cell's run"
                }
            ));
        }
        if m.calibration.is_some() != calibration {
            return Err(format!(
                "members[{k}] ({}) {} but sizes.mode is {mode:?} ({again})",
                m.id,
                if calibration {
                    "has no calibration point"
                } else {
                    "is a calibration point"
                }
            ));
        }
    }
    Ok(())
}

/// The ids of `plan`'s members without a result among `finished`, in plan order.
pub fn missing_ids(plan: &Plan, finished: &[MemberResult]) -> Vec<String> {
    let done: Vec<&str> = finished.iter().map(|r| r.member.id.as_str()).collect();
    plan.members
        .iter()
        .filter(|m| !done.contains(&m.id.as_str()))
        .map(|m| m.id.clone())
        .collect()
}
