//! The study's cases: the paper's five expert-knowledge cases of Table 11 with its published
//! rows, and the cases a user adds from expert files.

use crate::config::Profile;
use crate::error::HostError;
use crate::expert::ExpertFile;
use std::path::Path;

/// The expert-knowledge cases of the paper's Table 11.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Case {
    /// Corner rules only (Table 1).
    Empty,
    /// Table 2's 17 proper rules (Table 5).
    Proper,
    /// 10 of the proper rules (Table 6).
    Fragment,
    /// Table 7's partially incorrect rules (Table 8).
    PartiallyIncorrect,
    /// Table 9's random rules (Table 10).
    Random,
}

/// The five cases in the order of Table 11.
pub const CASES: [Case; 5] = [
    Case::Empty,
    Case::Proper,
    Case::Fragment,
    Case::PartiallyIncorrect,
    Case::Random,
];

/// η of the five cases (the paper: 0.75–1 is best).
pub const CASE_ETA: f64 = 0.75;

/// The η values of Table 4, with the paper's convergence rate (episodes).
pub const PAPER_TABLE_4: [(f64, f64); 6] = [
    (1.0, 23.0),
    (0.75, 23.0),
    (0.6, 30.0),
    (0.37, 29.0),
    (0.075, 25.0),
    (0.00015, 27.0),
];

/// The paper's per-run rows (convergence rate, rule-base size) and its stated averages.
#[derive(Clone, Copy, Debug)]
pub struct PaperCase {
    /// Table number.
    pub table: u8,
    /// Convergence rate of runs 1–10.
    pub convergence: [f64; 10],
    /// Rule-base size of runs 1–10.
    pub rules: [f64; 10],
    /// The average the paper states for the convergence rate.
    pub stated_convergence: f64,
    /// The average the paper states for the rule-base size.
    pub stated_rules: f64,
}

impl Case {
    /// Name in files (`runs.csv`'s `case` column).
    pub fn name(self) -> &'static str {
        match self {
            Case::Empty => "empty",
            Case::Proper => "proper",
            Case::Fragment => "fragment",
            Case::PartiallyIncorrect => "partially_incorrect",
            Case::Random => "random",
        }
    }

    /// The expert file compiled into the binary (`fixtures/expert/NAME.toml`).
    pub fn expert_text(self) -> Option<&'static str> {
        match self {
            Case::Empty => None,
            Case::Proper => Some(include_str!("../../../fixtures/expert/proper.toml")),
            Case::Fragment => Some(include_str!("../../../fixtures/expert/fragment.toml")),
            Case::PartiallyIncorrect => Some(include_str!(
                "../../../fixtures/expert/partially_incorrect.toml"
            )),
            Case::Random => Some(include_str!("../../../fixtures/expert/random.toml")),
        }
    }

    /// The paper's results for this case (Tables 1, 5, 6, 8, 10).
    pub fn paper(self) -> PaperCase {
        match self {
            Case::Empty => PaperCase {
                table: 1,
                convergence: [23., 36., 34., 35., 20., 34., 25., 26., 29., 21.],
                rules: [80., 85., 82., 96., 105., 90., 89., 98., 99., 93.],
                stated_convergence: 28.3,
                stated_rules: 91.7,
            },
            Case::Proper => PaperCase {
                table: 5,
                convergence: [10., 20., 17., 7., 11., 10., 6., 5., 6., 8.],
                rules: [108., 125., 139., 109., 135., 129., 107., 124., 133., 134.],
                stated_convergence: 10.0,
                stated_rules: 124.3,
            },
            Case::Fragment => PaperCase {
                table: 6,
                convergence: [20., 13., 10., 7., 7., 15., 29., 15., 22., 6.],
                rules: [107., 85., 102., 85., 98., 96., 111., 107., 110., 98.],
                stated_convergence: 14.4,
                stated_rules: 114.3,
            },
            Case::PartiallyIncorrect => PaperCase {
                table: 8,
                convergence: [8., 16., 8., 13., 7., 16., 10., 15., 16., 7.],
                rules: [115., 134., 126., 133., 135., 126., 123., 135., 147., 127.],
                stated_convergence: 11.7,
                stated_rules: 120.1,
            },
            Case::Random => PaperCase {
                table: 10,
                convergence: [29., 56., 19., 16., 24., 18., 37., 29., 20., 17.],
                rules: [122., 127., 118., 124., 131., 120., 130., 124., 127., 121.],
                stated_convergence: 26.6,
                stated_rules: 124.4,
            },
        }
    }
}

impl Case {
    /// The built-in case named `name` (as in `runs.csv`).
    pub fn named(name: &str) -> Option<Case> {
        CASES.into_iter().find(|c| c.name() == name)
    }
}

/// One case of a study: a name (`runs.csv`'s `case` column, a model file's prefix), the
/// expert rules merged into its initial rule base (none: the corner rules alone) and, for the
/// paper's cases, which one it is.
#[derive(Clone, Debug)]
pub struct StudyCase {
    /// Name in files.
    pub name: String,
    /// The paper's case, for its published rows; `None` for a case from `--expert`.
    pub builtin: Option<Case>,
    /// The expert rules, parsed and checked against the study's profile.
    pub expert: Option<ExpertFile>,
}

impl StudyCase {
    /// The paper's case `case`, its expert file (compiled into the binary) checked against
    /// `profile`.
    ///
    /// # Errors
    /// As [`ExpertFile::parse`].
    pub fn builtin(case: Case, profile: &Profile) -> Result<Self, HostError> {
        let expert = case
            .expert_text()
            .map(|t| ExpertFile::parse(t, &format!("builtin:expert/{}.toml", case.name()), profile))
            .transpose()?;
        Ok(Self {
            name: case.name().into(),
            builtin: Some(case),
            expert,
        })
    }

    /// A case of the expert rules in `path`, named after the file's stem (`distilled.toml` →
    /// `distilled`).
    ///
    /// # Errors
    /// [`HostError::Usage`] for a stem that is empty or holds other characters than ASCII
    /// letters, digits, `_`, `-` and `.` (it names files and a CSV column), or that a built-in
    /// case has; otherwise as [`ExpertFile::load`].
    pub fn from_file(path: &Path, profile: &Profile) -> Result<Self, HostError> {
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.');
        if stem.is_empty() || !stem.chars().all(allowed) {
            return Err(HostError::Usage(format!(
                "--expert {}: the case is named after the file name, which must consist of ASCII letters, digits, '_', '-' and '.'",
                path.display()
            )));
        }
        if Case::named(stem).is_some() {
            return Err(HostError::Usage(format!(
                "--expert {}: a built-in case is named `{stem}`; rename the file",
                path.display()
            )));
        }
        Ok(Self {
            name: stem.into(),
            builtin: None,
            expert: Some(ExpertFile::load(path, profile)?),
        })
    }

    /// η of this case in Table 11 (`None` without expert rules).
    pub fn table_eta(&self) -> Option<f64> {
        self.expert.is_some().then_some(CASE_ETA)
    }
}
