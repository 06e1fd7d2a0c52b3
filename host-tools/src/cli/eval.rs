//! `speechface eval` (feature `train`): trained runs on the prepared data's test speakers.

use std::path::PathBuf;

use super::CliError;

/// The flags of `speechface eval`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct EvalArgs {
    /// Prepared data.
    pub prepared: PathBuf,
    /// Run folders (from `train`).
    #[arg(long = "run", required = true)]
    pub runs: Vec<PathBuf>,
    /// Report path without extension.
    #[arg(long)]
    pub out: PathBuf,
}

impl EvalArgs {
    /// Evaluates the runs, writes OUT.json and OUT.md and prints the Markdown.
    pub fn run(self) -> Result<(), CliError> {
        let report = crate::train::study::evaluate_runs(&self.prepared, &self.runs)?;
        report.write(&self.out)?;
        print!("{}", report.markdown());
        println!(
            "wrote {} and {}",
            self.out.with_extension("json").display(),
            self.out.with_extension("md").display()
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Command, parse};

    #[test]
    fn flags() {
        let c = parse(&[
            "eval", "PREP", "--run", "a", "--run", "b", "--out", "REPORT",
        ])
        .unwrap();
        assert_eq!(
            c,
            Command::Eval(EvalArgs {
                prepared: "PREP".into(),
                runs: vec!["a".into(), "b".into()],
                out: "REPORT".into(),
            })
        );
        let e = parse(&["eval", "PREP", "--out", "REPORT"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::MissingRequiredArgument);
    }
}
