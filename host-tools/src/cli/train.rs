//! `speechface train` (feature `train`): a network on prepared data.

use std::path::PathBuf;

use super::CliError;
use crate::train::model::{Arch, Sizes};
use crate::train::training::{self, DeviceChoice};

/// The most `--quant-noise` takes, int8 steps.
pub const MAX_QUANT_NOISE: f64 = 16.0;
/// `--freq-warp` must stay below this (a stretch of the mel axis by 1 ± it).
pub const FREQ_WARP_LIMIT: f64 = 0.5;

/// The flags of `speechface train`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct TrainArgs {
    /// Prepared data (from `corpus prepare`).
    pub prepared: PathBuf,
    /// Which inputs the network uses.
    #[arg(long, value_enum)]
    pub arch: Arch,
    /// Layer sizes: paper or tiny.
    #[arg(long, default_value = "tiny")]
    pub preset: String,
    /// Most epochs (ours: the paper does not say how long it trained).
    #[arg(long, default_value_t = 50)]
    pub epochs: usize,
    /// Early stopping: epochs without a better validation loss (ours: the paper states no
    /// stopping rule).
    #[arg(long, default_value_t = 5)]
    pub patience: usize,
    /// Mini-batch size (the paper's: 128).
    #[arg(long, default_value_t = 128)]
    pub batch: usize,
    /// Adam learning rate (Adam's default; the paper names Adam but not a rate).
    #[arg(long, default_value_t = 1e-3)]
    pub lr: f64,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Training frames per epoch (default: all).
    #[arg(long)]
    pub samples_per_epoch: Option<usize>,
    /// Validation frames (default: all).
    #[arg(long)]
    pub val_samples: Option<usize>,
    /// Where to train: flex (CPU), wgpu or cuda (GPU builds).
    #[arg(long, value_enum, default_value = "flex")]
    pub device: DeviceChoice,
    /// Weight of the inner-lip gap's squared error added to the loss (0: plain MSE on the
    /// PCA parameters, as the paper).
    #[arg(long, default_value_t = 0.0)]
    pub gap_weight: f64,
    /// Gap errors that leave the lips more open than the face's count 1 + this times in
    /// the gap term (0: symmetric; needs --gap-weight): under doubt, closed rather than
    /// half open.
    #[arg(long, default_value_t = 0.0)]
    pub open_penalty: f64,
    /// Spectral augmentation: stretch the mel axis of each training window by a factor
    /// drawn from 1 ± this (0.1: ±10 %; vocal-tract-length perturbation).
    #[arg(long, default_value_t = 0.0)]
    pub freq_warp: f64,
    /// Spectral augmentation: this many masks of up to 8 mel bands per training window.
    #[arg(long, default_value_t = 0)]
    pub freq_masks: usize,
    /// Spectral augmentation: this many masks of up to 4 audio frames per training window.
    #[arg(long, default_value_t = 0)]
    pub time_masks: usize,
    /// int8-aware training: uniform noise of this many int8 steps at the input and at every
    /// hidden layer, so that `convert`'s int8 file stays within parity's bounds (0.5: the
    /// rounding error itself; 0: none).
    #[arg(long, default_value_t = 0.0)]
    pub quant_noise: f64,
    /// Continue the run in OUT.
    #[arg(long)]
    pub resume: bool,
    /// Run folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// The layer sizes `--preset NAME` names (paper or tiny), or the message `train` refuses it with.
pub fn sizes_of(preset: &str) -> Result<Sizes, String> {
    Sizes::preset(preset).ok_or_else(|| format!("--preset {preset:?}: use paper or tiny"))
}

/// `--quant-noise`, checked: from 0 up to [`MAX_QUANT_NOISE`] int8 steps.
pub fn check_quant_noise(quant_noise: f64) -> Result<f64, String> {
    if (0.0..=MAX_QUANT_NOISE).contains(&quant_noise) {
        Ok(quant_noise)
    } else {
        Err(format!(
            "--quant-noise {quant_noise}: use 0 (none) up to 16 int8 steps"
        ))
    }
}

/// `--freq-warp`, checked: from 0 up to, not including, [`FREQ_WARP_LIMIT`].
pub fn check_freq_warp(freq_warp: f64) -> Result<f64, String> {
    if (0.0..FREQ_WARP_LIMIT).contains(&freq_warp) {
        Ok(freq_warp)
    } else {
        Err(format!("--freq-warp {freq_warp}: use 0 (none) up to 0.5"))
    }
}

impl TrainArgs {
    /// The training options these flags ask for, or the message of the first flag out of range
    /// (`--preset`, then `--quant-noise`, then `--freq-warp`; [`training::train`] checks
    /// `--open-penalty` itself).
    pub fn options(&self) -> Result<training::TrainOptions, String> {
        let sizes = sizes_of(&self.preset)?;
        let mut opts = training::TrainOptions::new(self.arch, sizes);
        opts.epochs = self.epochs;
        opts.patience = self.patience;
        opts.batch = self.batch;
        opts.learning_rate = self.lr;
        opts.seed = self.seed;
        opts.samples_per_epoch = self.samples_per_epoch;
        opts.val_samples = self.val_samples;
        opts.device = self.device;
        opts.gap_weight = self.gap_weight;
        // `train` refuses a penalty without a gap weight, or past 100, with a message.
        opts.open_penalty = self.open_penalty;
        opts.quant_noise = check_quant_noise(self.quant_noise)?;
        opts.spec_augment = crate::train::data::SpecAugment {
            warp: check_freq_warp(self.freq_warp)?,
            freq_masks: self.freq_masks,
            time_masks: self.time_masks,
        };
        Ok(opts)
    }

    /// Trains (or resumes) the run in `--out` and prints its summary.
    pub fn run(self) -> Result<(), CliError> {
        let opts = self.options()?;
        let out = &self.out;
        let s = training::train(&self.prepared, out, &opts, self.resume, true)?;
        let params = s.info.model.parameters()?;
        let last = s.log.last();
        println!(
            "{} / {}: {} parameters, {} epochs{}, best epoch {} with validation MSE {:.4} (PCA px²){}",
            self.arch.name(),
            self.preset,
            params,
            s.log.len(),
            if s.stopped_early {
                " (stopped early)"
            } else {
                ""
            },
            s.info.best_epoch,
            s.info.best_val_mse,
            last.map_or(String::new(), |e| format!(
                "; {:.0} training samples/s",
                e.samples_per_second
            ))
        );
        println!(
            "run: {} (loss curve: {})",
            out.display(),
            out.join("loss.png").display()
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Command, parse};

    fn args(extra: &[&str]) -> Result<TrainArgs, clap::Error> {
        let mut a = vec!["train", "PREP", "--arch", "speech", "--out", "RUN"];
        a.extend_from_slice(extra);
        parse(&a).map(|c| match c {
            Command::Train(t) => t,
            _ => panic!("not train"),
        })
    }

    #[test]
    fn defaults() {
        assert_eq!(
            args(&[]).unwrap(),
            TrainArgs {
                prepared: "PREP".into(),
                arch: Arch::Speech,
                preset: "tiny".into(),
                epochs: 50,
                patience: 5,
                batch: 128,
                lr: 1e-3,
                seed: 1,
                samples_per_epoch: None,
                val_samples: None,
                device: DeviceChoice::Flex,
                gap_weight: 0.0,
                open_penalty: 0.0,
                freq_warp: 0.0,
                freq_masks: 0,
                time_masks: 0,
                quant_noise: 0.0,
                resume: false,
                out: "RUN".into(),
            }
        );
    }

    #[test]
    fn every_flag() {
        let a = args(&[
            "--preset",
            "paper",
            "--epochs",
            "3",
            "--patience",
            "2",
            "--batch",
            "16",
            "--lr",
            "0.01",
            "--seed",
            "7",
            "--samples-per-epoch",
            "100",
            "--val-samples",
            "50",
            "--gap-weight",
            "0.5",
            "--open-penalty",
            "2",
            "--freq-warp",
            "0.1",
            "--freq-masks",
            "1",
            "--time-masks",
            "2",
            "--quant-noise",
            "0.5",
            "--resume",
        ])
        .unwrap();
        assert_eq!(a.preset, "paper");
        assert_eq!((a.epochs, a.patience, a.batch, a.seed), (3, 2, 16, 7));
        assert_eq!((a.samples_per_epoch, a.val_samples), (Some(100), Some(50)));
        assert_eq!((a.lr, a.gap_weight, a.open_penalty), (0.01, 0.5, 2.0));
        assert_eq!((a.freq_warp, a.freq_masks, a.time_masks), (0.1, 1, 2));
        assert_eq!(a.quant_noise, 0.5);
        assert!(a.resume);
        let o = a.options().unwrap();
        assert_eq!((o.epochs, o.patience, o.batch, o.seed), (3, 2, 16, 7));
        assert_eq!(o.learning_rate, 0.01);
        assert_eq!(o.quant_noise, 0.5);
        assert_eq!(o.spec_augment.warp, 0.1);
        assert_eq!(
            (o.spec_augment.freq_masks, o.spec_augment.time_masks),
            (1, 2)
        );
    }

    #[test]
    fn refuses_bad_values() {
        use clap::error::ErrorKind;
        let e = parse(&["train", "P", "--arch", "audio", "--out", "R"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidValue);
        let e = parse(&["train", "P", "--out", "R"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::MissingRequiredArgument);
        assert_eq!(
            args(&["--device", "tpu"]).unwrap_err().kind(),
            ErrorKind::InvalidValue
        );
    }

    #[test]
    fn range_checks() {
        assert!(sizes_of("tiny").is_ok());
        assert!(sizes_of("paper").is_ok());
        assert_eq!(
            sizes_of("huge").unwrap_err(),
            "--preset \"huge\": use paper or tiny"
        );
        assert_eq!(check_quant_noise(0.0), Ok(0.0));
        assert_eq!(check_quant_noise(MAX_QUANT_NOISE), Ok(16.0));
        assert_eq!(
            check_quant_noise(17.0).unwrap_err(),
            "--quant-noise 17: use 0 (none) up to 16 int8 steps"
        );
        assert!(check_quant_noise(-0.1).is_err());
        assert!(check_quant_noise(f64::NAN).is_err());
        assert_eq!(check_freq_warp(0.0), Ok(0.0));
        assert_eq!(check_freq_warp(0.49), Ok(0.49));
        assert_eq!(
            check_freq_warp(FREQ_WARP_LIMIT).unwrap_err(),
            "--freq-warp 0.5: use 0 (none) up to 0.5"
        );
        assert!(check_freq_warp(-0.1).is_err());
    }

    #[test]
    fn options_check_preset_then_quant_noise_then_freq_warp() {
        let a = args(&[
            "--preset",
            "huge",
            "--quant-noise",
            "17",
            "--freq-warp",
            "0.5",
        ])
        .unwrap();
        assert_eq!(
            a.options().unwrap_err(),
            "--preset \"huge\": use paper or tiny"
        );
        let a = args(&["--quant-noise", "17", "--freq-warp", "0.5"]).unwrap();
        assert!(a.options().unwrap_err().starts_with("--quant-noise"));
        let a = args(&["--freq-warp", "0.5"]).unwrap();
        assert!(a.options().unwrap_err().starts_with("--freq-warp"));
    }
}
