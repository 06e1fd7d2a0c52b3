//! `speechface parity`: the runtime against the float reference a model was converted from.

use std::path::PathBuf;

use super::{CliError, write_json};

/// The error `parity` exits with when a bound is exceeded (after printing the report, whose
/// FAIL lines say which).
pub const BOUNDS_EXCEEDED: &str = "parity bounds exceeded (see the FAIL lines above)";

/// The flags of `speechface parity`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct ParityArgs {
    /// The model file (.sfm).
    pub model: PathBuf,
    /// The float reference: the run folder (feature `train`) or ONNX file (feature `onnx`)
    /// it was converted from.
    #[arg(long)]
    pub reference: PathBuf,
    /// Prepared data (its test split, or all of it when it has none), or WAV files (phones
    /// from STEM.lab / STEM.TextGrid / STEM.tsv beside each; no truth, so no MSE).
    #[arg(long, num_args = 1.., required = true)]
    pub data: Vec<PathBuf>,
    /// Also write the report as JSON here.
    #[arg(long)]
    pub report: Option<PathBuf>,
}

/// What `parity` returns for a report that `passed` its bounds or not: nothing, or
/// [`BOUNDS_EXCEEDED`].
pub fn verdict(passed: bool) -> Result<(), CliError> {
    if passed {
        Ok(())
    } else {
        Err(BOUNDS_EXCEEDED.into())
    }
}

impl ParityArgs {
    /// Compares, prints the report (and writes it as JSON) and fails when a bound is exceeded.
    pub fn run(self) -> Result<(), CliError> {
        let r = crate::parity::run(&self.model, &self.reference, &self.data)?;
        println!("{r}");
        if let Some(path) = &self.report {
            write_json(path, &r)?;
        }
        verdict(r.passed())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Command, parse};

    fn args(a: &[&str]) -> Result<ParityArgs, clap::Error> {
        parse(a).map(|c| match c {
            Command::Parity(p) => p,
            _ => panic!("not parity"),
        })
    }

    #[test]
    fn flags() {
        assert_eq!(
            args(&["parity", "m.sfm", "--reference", "RUN", "--data", "PREP"]).unwrap(),
            ParityArgs {
                model: "m.sfm".into(),
                reference: "RUN".into(),
                data: vec!["PREP".into()],
                report: None,
            }
        );
        let a = args(&[
            "parity",
            "m.sfm",
            "--reference",
            "m.onnx",
            "--data",
            "a.wav",
            "b.wav",
            "--report",
            "r.json",
        ])
        .unwrap();
        assert_eq!(a.data, [PathBuf::from("a.wav"), "b.wav".into()]);
        assert_eq!(a.report, Some("r.json".into()));
    }

    #[test]
    fn data_is_required() {
        use clap::error::ErrorKind;
        let e = args(&["parity", "m.sfm", "--reference", "RUN"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::MissingRequiredArgument);
        let e = args(&["parity", "m.sfm", "--reference", "RUN", "--data"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidValue);
    }

    #[test]
    fn the_verdict_fails_with_the_bounds_message() {
        assert!(verdict(true).is_ok());
        assert_eq!(verdict(false).unwrap_err().to_string(), BOUNDS_EXCEEDED);
    }
}
