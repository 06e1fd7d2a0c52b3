//! `speechface convert`: trained weights into a runtime model file.

use std::path::{Path, PathBuf};

use super::{CliError, write_file, write_json};
use crate::convert::{self, ConvertJob, Quant};

/// The model name `convert` writes when neither `--name` nor the output file's stem gives one.
pub const FALLBACK_MODEL_NAME: &str = "speechface model";

/// The flags of `speechface convert`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct ConvertArgs {
    /// A run folder (run.json + best.bpk; needs feature `train`).
    pub input: PathBuf,
    /// The pipeline the model was trained with (pipeline.json, or its prepared folder).
    #[arg(long)]
    pub pipeline: PathBuf,
    /// Output model file (.sfm).
    #[arg(long)]
    pub out: PathBuf,
    /// Storage precision.
    #[arg(long, value_enum, default_value = "int8")]
    pub quant: Quant,
    /// Prepared data for the int8 activation scales (default: the pipeline's folder).
    #[arg(long)]
    pub calibrate: Option<PathBuf>,
    /// At most this many calibration frames (spread over the training split).
    #[arg(long, default_value_t = convert::DEFAULT_CALIBRATION_FRAMES)]
    pub calibration_frames: usize,
    /// Name written into the model (default: the output file's stem).
    #[arg(long)]
    pub name: Option<String>,
    /// Store the training speech's long-term spectrum in the model (format version 3), so
    /// that the animator moves a microphone's or a line's colour towards it as it streams
    /// (audio models; read from the prepared data, as calibration is).
    #[arg(long)]
    pub colour: bool,
    /// Also write the report as JSON here.
    #[arg(long)]
    pub report: Option<PathBuf>,
}

/// The name `convert` writes into a model written to `out` without `--name`: the file's stem,
/// or [`FALLBACK_MODEL_NAME`] when it has none.
pub fn default_model_name(out: &Path) -> String {
    out.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| FALLBACK_MODEL_NAME.into())
}

impl ConvertArgs {
    /// The conversion these flags ask for ([`convert::run`]'s job; `--out` and `--report` are
    /// where [`ConvertArgs::run`] writes its results).
    pub fn job(&self) -> ConvertJob {
        ConvertJob {
            input: self.input.clone(),
            pipeline: self.pipeline.clone(),
            quant: self.quant,
            calibrate: self.calibrate.clone(),
            calibration_frames: self.calibration_frames,
            name: self
                .name
                .clone()
                .unwrap_or_else(|| default_model_name(&self.out)),
            colour: self.colour,
        }
    }

    /// Converts, writes the model file (and the JSON report) and prints the report.
    pub fn run(self) -> Result<(), CliError> {
        let converted = convert::run(&self.job())?;
        write_file(&self.out, &converted.bytes)?;
        println!("{}\nwrote {}", converted.report, self.out.display());
        if let Some(r) = &self.report {
            write_json(r, &converted.report)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Command, parse};

    fn args(extra: &[&str]) -> ConvertArgs {
        let mut a = vec![
            "convert",
            "RUN",
            "--pipeline",
            "P/pipeline.json",
            "--out",
            "m.sfm",
        ];
        a.extend_from_slice(extra);
        match parse(&a).unwrap() {
            Command::Convert(c) => c,
            _ => panic!("not convert"),
        }
    }

    #[test]
    fn defaults() {
        assert_eq!(
            args(&[]),
            ConvertArgs {
                input: "RUN".into(),
                pipeline: "P/pipeline.json".into(),
                out: "m.sfm".into(),
                quant: Quant::Int8,
                calibrate: None,
                calibration_frames: convert::DEFAULT_CALIBRATION_FRAMES,
                name: None,
                colour: false,
                report: None,
            }
        );
    }

    #[test]
    fn every_flag() {
        let a = args(&[
            "--quant",
            "f32",
            "--calibrate",
            "PREP",
            "--calibration-frames",
            "12",
            "--name",
            "tiny",
            "--colour",
            "--report",
            "r.json",
        ]);
        assert_eq!(a.quant, Quant::F32);
        assert_eq!(a.calibrate, Some("PREP".into()));
        assert_eq!(a.calibration_frames, 12);
        assert_eq!(a.name.as_deref(), Some("tiny"));
        assert!(a.colour);
        assert_eq!(a.report, Some("r.json".into()));
        let job = a.job();
        assert_eq!(job.name, "tiny");
        assert_eq!(job.quant, Quant::F32);
        assert_eq!(job.calibration_frames, 12);
        assert!(job.colour);
    }

    #[test]
    fn refuses_bad_values() {
        use clap::error::ErrorKind;
        let e = parse(&[
            "convert",
            "R",
            "--pipeline",
            "P",
            "--out",
            "o",
            "--quant",
            "int4",
        ]);
        assert_eq!(e.unwrap_err().kind(), ErrorKind::InvalidValue);
        let e = parse(&["convert", "R", "--out", "o"]);
        assert_eq!(e.unwrap_err().kind(), ErrorKind::MissingRequiredArgument);
        let e = parse(&[
            "convert",
            "R",
            "--pipeline",
            "P",
            "--out",
            "o",
            "--calibration-frames",
            "many",
        ]);
        assert_eq!(e.unwrap_err().kind(), ErrorKind::ValueValidation);
    }

    #[test]
    fn the_model_name_defaults_to_the_output_stem() {
        assert_eq!(
            default_model_name(Path::new("models/tiny-audio.sfm")),
            "tiny-audio"
        );
        assert_eq!(default_model_name(Path::new("a.b.sfm")), "a.b");
        assert_eq!(default_model_name(Path::new("noext")), "noext");
        assert_eq!(default_model_name(Path::new("")), FALLBACK_MODEL_NAME);
        assert_eq!(default_model_name(Path::new("/")), FALLBACK_MODEL_NAME);
        assert_eq!(args(&[]).job().name, "m");
    }
}
