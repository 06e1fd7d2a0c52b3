//! `speechface animate`: a WAV file through a model, as the device runs it.

use std::path::PathBuf;

use super::{CliError, parse_frame};
use crate::animate::visemes::Source;
use crate::convert::runtime::FrontEnd;

/// The flags of `speechface animate`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct AnimateArgs {
    /// The model file (.sfm), e.g. models/tiny-multimodal.sfm.
    pub model: PathBuf,
    /// Mono WAV at the model's sample rate.
    pub input: PathBuf,
    /// Phone alignment: .TextGrid (MFA), .lab (HTK/HTS), .tsv (`start end PHONE`, seconds)
    /// or .segs (Festival). Needed by models that read phones.
    #[arg(long)]
    pub phones: Option<PathBuf>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// The runtime's float path (an int8 model's weights dequantised) instead of int8.
    #[arg(long)]
    pub f32: bool,
    /// The MFSC front-end: f32 (cores with an FPU, hosts) or fixed (the integer one of cores
    /// without an FPU: what a Cortex-M0+ or M3 computes).
    #[arg(long, value_enum, default_value = "f32")]
    pub front_end: FrontEnd,
    /// Also write visemes.csv (15 OVR visemes per frame) from the phones or the landmarks.
    #[arg(long, value_enum)]
    pub visemes: Option<Source>,
    /// Frame of the landmarks in the outputs, WIDTHxHEIGHT px (the model's is 150x150).
    #[arg(long, default_value = "150x150", value_parser = parse_frame)]
    pub frame: (f32, f32),
    /// Samples per push into the animator (default: 10 ms).
    #[arg(long)]
    pub chunk: Option<usize>,
    /// Width of the animation in px.
    #[arg(long, default_value_t = 320)]
    pub video_width: u32,
    /// No GIF or MP4.
    #[arg(long)]
    pub no_video: bool,
    /// The ffmpeg to use for the MP4 (default: ffmpeg on PATH, if any).
    #[arg(long)]
    pub ffmpeg: Option<PathBuf>,
}

impl AnimateArgs {
    /// The animation options these flags ask for: with a progress display, and streamed, so
    /// that memory does not grow with the recording.
    pub fn options(&self) -> crate::animate::Options {
        crate::animate::Options {
            phones: self.phones.clone(),
            f32: self.f32,
            front_end: self.front_end,
            visemes: self.visemes,
            frame: self.frame,
            chunk: self.chunk,
            no_video: self.no_video,
            ffmpeg: self.ffmpeg.clone(),
            video_width: self.video_width,
            progress: true,
            // Streamed: memory does not grow with the recording.
            keep_frames: false,
        }
    }

    /// Animates the WAV file into `--out` and prints the summary.
    pub fn run(self) -> Result<(), CliError> {
        let bytes = crate::convert::runtime::read_model(&self.model)?;
        let o = crate::animate::run(&bytes, &self.model, &self.input, &self.options(), &self.out)?;
        print!("{}", o.summary());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Command, parse};

    fn args(extra: &[&str]) -> Result<AnimateArgs, clap::Error> {
        let mut a = vec!["animate", "m.sfm", "in.wav", "--out", "O"];
        a.extend_from_slice(extra);
        parse(&a).map(|c| match c {
            Command::Animate(a) => a,
            _ => panic!("not animate"),
        })
    }

    #[test]
    fn defaults() {
        assert_eq!(
            args(&[]).unwrap(),
            AnimateArgs {
                model: "m.sfm".into(),
                input: "in.wav".into(),
                phones: None,
                out: "O".into(),
                f32: false,
                front_end: FrontEnd::F32,
                visemes: None,
                frame: (150.0, 150.0),
                chunk: None,
                video_width: 320,
                no_video: false,
                ffmpeg: None,
            }
        );
        let o = args(&[]).unwrap().options();
        assert!(o.progress && !o.keep_frames);
    }

    #[test]
    fn every_flag() {
        let a = args(&[
            "--phones",
            "in.TextGrid",
            "--f32",
            "--front-end",
            "fixed",
            "--visemes",
            "phones",
            "--frame",
            "640x480",
            "--chunk",
            "160",
            "--video-width",
            "200",
            "--no-video",
            "--ffmpeg",
            "/usr/bin/ffmpeg",
        ])
        .unwrap();
        assert_eq!(a.phones, Some("in.TextGrid".into()));
        assert!(a.f32 && a.no_video);
        assert_eq!(a.front_end, FrontEnd::Fixed);
        assert_eq!(a.visemes, Some(Source::Phones));
        assert_eq!(a.frame, (640.0, 480.0));
        assert_eq!((a.chunk, a.video_width), (Some(160), 200));
        let o = a.options();
        assert_eq!(o.frame, (640.0, 480.0));
        assert_eq!(o.ffmpeg, Some("/usr/bin/ffmpeg".into()));
        assert!(o.f32 && o.no_video);
    }

    #[test]
    fn refuses_a_bad_frame_with_parse_frames_message() {
        let e = args(&["--frame", "0x3"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::ValueValidation);
        assert!(
            e.to_string().contains("`0x3`: expected WIDTHxHEIGHT in px"),
            "{e}"
        );
        let e = args(&["--front-end", "float"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::InvalidValue);
    }
}
