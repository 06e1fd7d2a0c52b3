//! `speechface study` (feature `train`): the paper's Table I on the synthetic corpora.

use std::path::PathBuf;

use super::CliError;

/// The flags of `speechface study`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct StudyArgs {
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Layer sizes: paper or tiny.
    #[arg(long, default_value = "paper")]
    pub preset: String,
    /// Most epochs per network.
    #[arg(long, default_value_t = 30)]
    pub epochs: usize,
    /// Training frames per epoch (default: all).
    #[arg(long)]
    pub samples_per_epoch: Option<usize>,
    /// A small corpus and few epochs: minutes, for checking the pipeline.
    #[arg(long)]
    pub quick: bool,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Training seeds per network (`--seed`, `--seed` + 1, …): with more than one, Table I
    /// gives mean ± sd and each model's gain over text.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub seeds: u32,
    /// `speakers`: one test and one validation speaker held out; `paper`: the paper's split
    /// within every speaker (10 % of its utterances for test, 10 % for validation).
    #[arg(long, value_enum, default_value = "speakers")]
    pub protocol: ProtocolArg,
}

/// `study --protocol` ([`crate::train::study::Protocol`]).
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProtocolArg {
    /// Speakers held out.
    #[value(help = None::<&str>)]
    Speakers,
    /// The paper's within-speaker split.
    #[value(help = None::<&str>)]
    Paper,
}

impl StudyArgs {
    /// The study's options (with a progress display).
    pub fn options(&self) -> crate::train::study::StudyOptions {
        crate::train::study::StudyOptions {
            preset: self.preset.clone(),
            epochs: self.epochs,
            samples_per_epoch: self.samples_per_epoch,
            quick: self.quick,
            seed: self.seed,
            seeds: self.seeds as usize,
            protocol: match self.protocol {
                ProtocolArg::Speakers => crate::train::study::Protocol::Speakers,
                ProtocolArg::Paper => crate::train::study::Protocol::Paper,
            },
            progress: true,
        }
    }

    /// Runs the study in `--out` and prints Table I.
    pub fn run(self) -> Result<(), CliError> {
        let table = crate::train::study::run(&self.out, &self.options())?;
        println!("{table}");
        println!("wrote {}", self.out.join("study.md").display());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Command, parse};

    #[test]
    fn flags_and_defaults() {
        let want = StudyArgs {
            out: "S".into(),
            preset: "paper".into(),
            epochs: 30,
            samples_per_epoch: None,
            quick: false,
            seed: 1,
            seeds: 1,
            protocol: ProtocolArg::Speakers,
        };
        assert_eq!(
            parse(&["study", "--out", "S"]).unwrap(),
            Command::Study(want.clone())
        );
        let c = parse(&[
            "study",
            "--out",
            "S",
            "--preset",
            "tiny",
            "--epochs",
            "2",
            "--samples-per-epoch",
            "9",
            "--quick",
            "--seed",
            "3",
            "--protocol",
            "paper",
            "--seeds",
            "3",
        ])
        .unwrap();
        let Command::Study(a) = c else {
            panic!("not study")
        };
        assert_eq!(
            a,
            StudyArgs {
                preset: "tiny".into(),
                epochs: 2,
                samples_per_epoch: Some(9),
                quick: true,
                seed: 3,
                protocol: ProtocolArg::Paper,
                seeds: 3,
                ..want
            }
        );
        let o = a.options();
        assert_eq!(
            (o.preset.as_str(), o.epochs, o.seed, o.quick),
            ("tiny", 2, 3, true)
        );
        assert!(o.progress);
        assert_eq!(o.protocol, crate::train::study::Protocol::Paper);
        assert_eq!(o.seeds, 3);
        let e = parse(&["study", "--out", "S", "--seeds", "0"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::ValueValidation);
        let e = parse(&["study", "--out", "S", "--epochs", "x"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::ValueValidation);
    }
}
