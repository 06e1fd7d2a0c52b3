//! `speechface card`: a model card from a model file and the reports that made it.

use std::path::{Path, PathBuf};

use super::{CliError, write_file};
use crate::animate::card;

/// The flags of `speechface card`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct CardArgs {
    /// The model file (.sfm).
    pub model: PathBuf,
    /// The training run folder (run.json, pipeline.json).
    #[arg(long)]
    pub run: PathBuf,
    /// The evaluation report (report.json from `eval` or `study`).
    #[arg(long)]
    pub eval: PathBuf,
    /// The parity report (`parity --report`).
    #[arg(long)]
    pub parity: PathBuf,
    /// The conversion report (`convert --report`), for the calibration it used.
    #[arg(long)]
    pub convert: Option<PathBuf>,
    /// The command that regenerates the model, quoted in the card.
    #[arg(long)]
    pub command: String,
    /// Output Markdown file.
    #[arg(long)]
    pub out: PathBuf,
}

/// The model's file name as the card shows it (empty when the path has none).
pub fn file_name_of(model: &Path) -> String {
    model
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

impl CardArgs {
    /// Reads the model and the reports, writes the card and prints where.
    pub fn run(self) -> Result<(), CliError> {
        let convert = self
            .convert
            .as_ref()
            .map(|c| card::read_json(c))
            .transpose()?;
        let bytes = crate::convert::runtime::read_model(&self.model)?;
        let file_name = file_name_of(&self.model);
        let text = card::write(&card::Sources {
            file_name: &file_name,
            bytes: &bytes,
            run: &card::read_json(&self.run.join("run.json"))?,
            pipeline: &card::read_json(&self.run.join("pipeline.json"))?,
            eval: &card::read_json(&self.eval)?,
            parity: &card::read_json(&self.parity)?,
            convert: convert.as_ref(),
            command: &self.command,
        })
        .map_err(|e| format!("{}: {e}", self.model.display()))?;
        write_file(&self.out, text)?;
        println!("wrote {}", self.out.display());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Command, parse};

    #[test]
    fn flags() {
        let base = [
            "card",
            "m.sfm",
            "--run",
            "RUN",
            "--eval",
            "e.json",
            "--parity",
            "p.json",
            "--command",
            "make it",
            "--out",
            "m.md",
        ];
        let want = CardArgs {
            model: "m.sfm".into(),
            run: "RUN".into(),
            eval: "e.json".into(),
            parity: "p.json".into(),
            convert: None,
            command: "make it".into(),
            out: "m.md".into(),
        };
        assert_eq!(parse(&base).unwrap(), Command::Card(want.clone()));
        let mut with = base.to_vec();
        with.extend(["--convert", "c.json"]);
        assert_eq!(
            parse(&with).unwrap(),
            Command::Card(CardArgs {
                convert: Some("c.json".into()),
                ..want
            })
        );
        let e = parse(&base[..base.len() - 2]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::MissingRequiredArgument);
    }

    #[test]
    fn the_file_name_is_the_last_component() {
        assert_eq!(
            file_name_of(Path::new("models/tiny-audio.sfm")),
            "tiny-audio.sfm"
        );
        assert_eq!(file_name_of(Path::new("m.sfm")), "m.sfm");
        assert_eq!(file_name_of(Path::new("/")), "");
        assert_eq!(file_name_of(Path::new("models/..")), "");
    }
}
