//! `speechface eval-speech` and `lookahead-curve`: models measured on real speech.

use std::path::PathBuf;

use super::CliError;

/// The flags of `speechface eval-speech`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct EvalSpeechArgs {
    /// The model file (.sfm).
    pub model: PathBuf,
    /// Folders of clips.
    #[arg(long = "clips", required = true)]
    pub clips: Vec<PathBuf>,
    /// Output folder: report.json, report.md, openness.png.
    #[arg(long)]
    pub out: PathBuf,
}

impl EvalSpeechArgs {
    /// Measures the model on the clips, writes the report into `--out` and prints it.
    pub fn run(self) -> Result<(), CliError> {
        let o = crate::animate::speech_eval::run(&self.model, &self.clips, &self.out, true)?;
        print!("{}", o.markdown());
        println!("\nwrote {}", self.out.display());
        Ok(())
    }
}

/// The flags of `speechface lookahead-curve`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct LookaheadCurveArgs {
    /// Model files (.sfm), one per lookahead.
    #[arg(required = true)]
    pub models: Vec<PathBuf>,
    /// Folders of clips.
    #[arg(long = "clips", required = true)]
    pub clips: Vec<PathBuf>,
    /// `speechface eval` reports (REPORT.json) of the models' runs, one per model in the
    /// same order.
    #[arg(long = "synthetic")]
    pub synthetic: Vec<PathBuf>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

impl LookaheadCurveArgs {
    /// Measures each model, writes the curve into `--out` and prints its table.
    pub fn run(self) -> Result<(), CliError> {
        let c =
            crate::animate::lookahead::run(&self.models, &self.clips, &self.synthetic, &self.out)?;
        print!("{}", c.markdown());
        println!("\nwrote {}", self.out.display());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Command, parse};
    use clap::error::ErrorKind;

    #[test]
    fn eval_speech_flags() {
        assert_eq!(
            parse(&[
                "eval-speech",
                "m.sfm",
                "--clips",
                "a",
                "--clips",
                "b",
                "--out",
                "O"
            ])
            .unwrap(),
            Command::EvalSpeech(EvalSpeechArgs {
                model: "m.sfm".into(),
                clips: vec!["a".into(), "b".into()],
                out: "O".into(),
            })
        );
        let e = parse(&["eval-speech", "m.sfm", "--out", "O"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::MissingRequiredArgument);
    }

    #[test]
    fn lookahead_curve_flags() {
        assert_eq!(
            parse(&[
                "lookahead-curve",
                "a.sfm",
                "b.sfm",
                "--clips",
                "C",
                "--out",
                "O"
            ])
            .unwrap(),
            Command::LookaheadCurve(LookaheadCurveArgs {
                models: vec!["a.sfm".into(), "b.sfm".into()],
                clips: vec!["C".into()],
                synthetic: vec![],
                out: "O".into(),
            })
        );
        let c = parse(&[
            "lookahead-curve",
            "a.sfm",
            "--clips",
            "C",
            "--synthetic",
            "r.json",
            "--out",
            "O",
        ])
        .unwrap();
        let Command::LookaheadCurve(a) = c else {
            panic!("not lookahead-curve")
        };
        assert_eq!(a.synthetic, [PathBuf::from("r.json")]);
        let e = parse(&["lookahead-curve", "--clips", "C", "--out", "O"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::MissingRequiredArgument);
    }
}
