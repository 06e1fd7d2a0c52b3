//! `speechface train`: Adam, mini-batches, MSE on the windowed PCA targets, validation on the
//! held-out speakers every epoch, early stopping, the best epoch checkpointed, resumable.
//!
//! A run folder holds `run.json` (model configuration and training settings), `pipeline.json`
//! (a copy of the prepared data's), `best.bpk` (burnpack weights of the best epoch), `last.bpk`,
//! `optim.bpk` and `state.json` (to resume), `log.json` (every epoch) and `loss.png`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::prelude::*;
use burn::store::ModuleRecord;
use serde::{Deserialize, Serialize};

use super::data::{SpecAugment, batch, dims};
use super::model::{Arch, ModelConfig, Net, QuantNoise, Sizes};
use crate::convert;
use crate::data::prepare::{Part, Prepared};
use crate::data::synth::rng::Rng;

/// Where tensors live.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum DeviceChoice {
    /// burn's pure-Rust CPU backend (`flex`), the default.
    Flex,
    /// wgpu (Vulkan, Metal, DX12); needs the `wgpu` cargo feature.
    Wgpu,
    /// CUDA; needs the `cuda` cargo feature.
    Cuda,
}

impl DeviceChoice {
    /// The burn device, or why it is not available in this build.
    pub fn device(self) -> Result<Device, TrainError> {
        match self {
            DeviceChoice::Flex => Ok(Device::flex()),
            #[cfg(feature = "wgpu")]
            DeviceChoice::Wgpu => Ok(Device::wgpu(Default::default())),
            #[cfg(not(feature = "wgpu"))]
            DeviceChoice::Wgpu => Err(TrainError::Device(
                "this build has no wgpu backend: rebuild with `--features wgpu`".into(),
            )),
            #[cfg(feature = "cuda")]
            DeviceChoice::Cuda => Ok(Device::cuda(0)),
            #[cfg(not(feature = "cuda"))]
            DeviceChoice::Cuda => Err(TrainError::Device(
                "this build has no CUDA backend: rebuild with `--features cuda`".into(),
            )),
        }
    }
}

/// Training settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainOptions {
    /// Inputs used.
    pub arch: Arch,
    /// Layer sizes.
    pub sizes: Sizes,
    /// Most epochs.
    pub epochs: usize,
    /// Stop after this many epochs without a better validation loss.
    pub patience: usize,
    /// Mini-batch size.
    pub batch: usize,
    /// Adam learning rate.
    pub learning_rate: f64,
    /// Seed of initialisation, dropout and shuffling.
    pub seed: u64,
    /// Training frames drawn per epoch (all when `None`).
    pub samples_per_epoch: Option<usize>,
    /// Validation frames used (all when `None`; an evenly spaced subset otherwise).
    pub val_samples: Option<usize>,
    /// Where to train.
    pub device: DeviceChoice,
    /// Weight of the inner-lip gap's squared error, added to the PCA parameters' (0: the
    /// paper's plain MSE). The gap is a linear function of the parameters (landmark 34's y minus
    /// 30's in shape space), so this weighs the errors that open or close the lips.
    #[serde(default)]
    pub gap_weight: f64,
    /// Extra weight of the gap errors that leave the lips more open than the face's: such an
    /// error counts `1 + open_penalty` times in the gap term (0: symmetric). Under doubt a
    /// squared loss predicts the mean of closed and open, a half-open mouth; this tilts the
    /// doubt towards closed. Needs `gap_weight` > 0.
    #[serde(default)]
    pub open_penalty: f64,
    /// Spectral augmentation of the training windows (none by default).
    #[serde(default)]
    pub spec_augment: SpecAugment,
    /// int8-aware training: uniform noise of this many int8 steps (half-width) at the input,
    /// every hidden pre-activation and every activation, at the steps `convert` will use
    /// ([`quant_noise`]; 0: none). 0.5 is the rounding error itself.
    #[serde(default)]
    pub quant_noise: f64,
}

/// A training default, its value and where the value comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Setting {
    /// What it sets.
    pub name: &'static str,
    /// Its value.
    pub value: &'static str,
    /// Where the value comes from: the paper (with its words), a standard default, or ours.
    pub source: &'static str,
}

/// The defaults [`TrainOptions::new`] and the presets use, each with its source. The paper
/// (Asadiabadi, Sadiq, Erzin, §III) names the optimiser, the mini-batch size, dropout and the
/// activation; it does not state the learning rate, the number of epochs, the stopping rule or
/// what an epoch is. A test checks these labels against the values the code uses.
pub const SETTINGS: [Setting; 9] = [
    Setting {
        name: "optimiser",
        value: "Adam",
        source: "the paper (\"Adam optimizer [21] for learning rate adaptation\")",
    },
    Setting {
        name: "mini-batch",
        value: "128",
        source: "the paper (\"Mini batch size was selected as 128\")",
    },
    Setting {
        name: "learning rate",
        value: "1e-3",
        source: "Adam's default (Kingma and Ba); the paper does not state one",
    },
    Setting {
        name: "dropout",
        value: "0.5 (paper preset), 0.2 (tiny preset)",
        source: "the paper (\"dropout [20] with 50% probability\"); the tiny preset's is ours",
    },
    Setting {
        name: "activation",
        value: "tanh",
        source: "the paper (\"hyperbolic tangent activation function\")",
    },
    Setting {
        name: "epochs",
        value: "at most 50",
        source: "ours; the paper does not state how long it trained",
    },
    Setting {
        name: "early stopping",
        value: "patience 5 on the validation MSE, best epoch kept",
        source: "ours; the paper does not state a stopping rule",
    },
    Setting {
        name: "epoch",
        value: "every training window once (or --samples-per-epoch drawn at random)",
        source: "ours",
    },
    Setting {
        name: "seed",
        value: "1",
        source: "ours",
    },
];

/// [`SETTINGS`] as a Markdown table.
pub fn settings_table() -> String {
    let mut t = String::from("| setting | value | from |\n|---|---|---|\n");
    for s in SETTINGS {
        t.push_str(&format!("| {} | {} | {} |\n", s.name, s.value, s.source));
    }
    t
}

impl TrainOptions {
    /// The defaults for `arch` and `sizes` ([`SETTINGS`] says where each comes from): Adam at
    /// 1e-3, batches of 128, up to 50 epochs, patience 5, seed 1.
    pub fn new(arch: Arch, sizes: Sizes) -> TrainOptions {
        TrainOptions {
            arch,
            sizes,
            epochs: 50,
            patience: 5,
            batch: 128,
            learning_rate: 1e-3,
            seed: 1,
            samples_per_epoch: None,
            val_samples: None,
            device: DeviceChoice::Flex,
            gap_weight: 0.0,
            open_penalty: 0.0,
            spec_augment: SpecAugment::default(),
            quant_noise: 0.0,
        }
    }
}

/// The lip-gap term of the loss from each output frame's gap error (predicted minus the face's,
/// px in shape space; positive: the prediction is wider): `weight` × its mean square, plus
/// `weight × open_penalty` × the mean square of its positive part.
pub fn gap_loss(gap_err: Tensor<2>, weight: f64, open_penalty: f64) -> Tensor<1> {
    let mut loss = gap_err.clone().powi_scalar(2).mean().mul_scalar(weight);
    if open_penalty > 0.0 {
        let wider = gap_err.clamp_min(0.0).powi_scalar(2).mean();
        loss = loss + wider.mul_scalar(weight * open_penalty);
    }
    loss
}

/// `run.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// Always `speechface-run`.
    pub format: String,
    /// Network.
    pub model: ModelConfig,
    /// Settings.
    pub options: TrainOptions,
    /// Prepared data trained on.
    pub prepared: PathBuf,
    /// Best epoch (1-based) so far.
    pub best_epoch: usize,
    /// Its validation MSE (PCA units, per parameter).
    pub best_val_mse: f64,
}

/// One epoch in `log.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpochLog {
    /// 1-based.
    pub epoch: usize,
    /// Mean training MSE over the epoch (PCA units, per parameter; dropout active).
    pub train_mse: f64,
    /// Validation MSE (PCA units, per parameter).
    pub val_mse: f64,
    /// Seconds the epoch took (training and validation).
    pub seconds: f64,
    /// Training samples per second.
    pub samples_per_second: f64,
}

/// `state.json`: where a resumed run continues.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct State {
    epochs_done: usize,
    best_epoch: usize,
    best_val_mse: f64,
    since_best: usize,
    log: Vec<EpochLog>,
}

/// An error of training.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrainError {
    /// The device is not available.
    #[error("{0}")]
    Device(String),
    /// The configuration does not fit the data.
    #[error("{0}")]
    Config(String),
    /// A file could not be read or written.
    #[error("{}: {message}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The prepared data could not be read.
    #[error(transparent)]
    Corpus(#[from] crate::data::corpus::CorpusError),
    /// A plot could not be drawn.
    #[error(transparent)]
    Plot(#[from] crate::animate::plot::PlotError),
}

fn file_err(path: &Path) -> impl Fn(String) -> TrainError + '_ {
    move |message| TrainError::File {
        path: path.to_owned(),
        message,
    }
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), TrainError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| file_err(path)(e.to_string()))?;
    std::fs::write(path, text).map_err(|e| file_err(path)(e.to_string()))
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, TrainError> {
    let text = std::fs::read_to_string(path).map_err(|e| file_err(path)(e.to_string()))?;
    serde_json::from_str(&text)
        .map_err(|e| file_err(path)(format!("not a speechface run file ({e})")))
}

/// The model configuration for `prepared` with `arch` and `sizes`.
pub fn model_config(
    prepared: &Prepared,
    arch: Arch,
    sizes: Sizes,
) -> Result<ModelConfig, TrainError> {
    let (phones_in, audio_channels, bands, output) = dims(prepared);
    // Scale the targets to unit RMS over the training frames; the output layer learns that scale.
    let k = prepared.pipeline.shape.k();
    let (mut s2, mut n) = (0.0f64, 0usize);
    for (u, v) in prepared.samples(Part::Train) {
        for &t in &prepared.data.utterances[u].targets[v * k..(v + 1) * k] {
            s2 += f64::from(t) * f64::from(t);
            n += 1;
        }
    }
    let target_scale = ((s2 / n.max(1) as f64).sqrt() as f32).max(1e-3);
    let config = ModelConfig {
        arch,
        sizes,
        phones_in,
        audio_channels,
        bands,
        output,
        target_scale,
    };
    config.hidden_width().map_err(TrainError::Config)?;
    Ok(config)
}

/// The noise `train --quant-noise steps` adds: `steps` int8 steps at the scales `convert` will
/// use ([`crate::convert`]): the input's, from the same 4000 calibration windows
/// ([`convert::calibration_samples`], [`convert::input_step`]); a pre-activation's at most,
/// `t_sat/127`; an activation's, `1/127`. `None` for 0.
pub fn quant_noise(prepared: &Prepared, config: &ModelConfig, steps: f64) -> Option<QuantNoise> {
    if steps <= 0.0 {
        return None;
    }
    let picked = convert::calibration_samples(prepared, convert::DEFAULT_CALIBRATION_FRAMES);
    let (_, audio) = crate::train::data::host_inputs(prepared, config.arch, &picked);
    Some(QuantNoise {
        input: steps * convert::input_step(&audio),
        pre: steps * convert::t_sat() / 127.0,
        act: steps / 127.0,
    })
}

/// Saves a network's weights.
pub fn save_weights(net: &Net, path: &Path) -> Result<(), TrainError> {
    net.clone()
        .into_record()
        .save(path)
        .map_err(|e| file_err(path)(e.to_string()))
}

/// Loads weights into a freshly built network.
pub fn load_weights(config: &ModelConfig, device: &Device, path: &Path) -> Result<Net, TrainError> {
    let net = config.init(device).map_err(TrainError::Config)?;
    let record = ModuleRecord::load(path)
        .map_err(|e| file_err(path)(format!("cannot read the checkpoint ({e})")))?;
    net.try_load_record(record).map_err(|e| {
        file_err(path)(format!(
            "checkpoint does not fit the model in run.json ({e})"
        ))
    })
}

/// Mean squared error (PCA units, per parameter) of `net` on `samples`.
pub fn mse(
    net: &Net,
    prepared: &Prepared,
    config: &ModelConfig,
    samples: &[(usize, usize)],
    device: &Device,
) -> f64 {
    let net = net.valid();
    let device = device.clone().inner();
    let (mut sum, mut n) = (0.0f64, 0usize);
    for chunk in samples.chunks(512) {
        let b = batch(prepared, config, chunk, &device, None);
        let err: f32 = net
            .forward(b.phones, b.audio)
            .sub(b.targets)
            .powi_scalar(2)
            .sum()
            .into_scalar();
        sum += f64::from(err);
        n += chunk.len() * config.output;
    }
    sum / n.max(1) as f64 * f64::from(config.target_scale).powi(2)
}

/// What a training run did.
#[derive(Debug, Clone)]
pub struct TrainSummary {
    /// `run.json`.
    pub info: RunInfo,
    /// Every epoch.
    pub log: Vec<EpochLog>,
    /// Whether training stopped early.
    pub stopped_early: bool,
}

/// Trains on the prepared folder `prepared_dir` into `run_dir`; continues a run there when
/// `resume` is set and it has one.
pub fn train(
    prepared_dir: &Path,
    run_dir: &Path,
    opts: &TrainOptions,
    resume: bool,
    progress: bool,
) -> Result<TrainSummary, TrainError> {
    let prepared = Prepared::read(prepared_dir)?;
    std::fs::create_dir_all(run_dir).map_err(|e| file_err(run_dir)(e.to_string()))?;
    let base = opts.device.device()?;
    let device = base.clone().autodiff();
    let config = model_config(&prepared, opts.arch, opts.sizes.clone())?;
    let state_path = run_dir.join("state.json");
    let resuming = resume && state_path.is_file();
    let mut state = State {
        epochs_done: 0,
        best_epoch: 0,
        best_val_mse: f64::INFINITY,
        since_best: 0,
        log: Vec::new(),
    };
    base.seed(opts.seed);
    let mut net = config.init(&device).map_err(TrainError::Config)?;
    let mut optim = AdamConfig::new().init();
    if resuming {
        let info: RunInfo = read_json(&run_dir.join("run.json"))?;
        if info.model != config || info.options.arch != opts.arch {
            return Err(TrainError::Config(format!(
                "{} holds a different run (arch {}, preset {}); resume it with the same settings or use another --out",
                run_dir.display(),
                info.options.arch.name(),
                info.options.sizes.name
            )));
        }
        state = read_json(&state_path)?;
        net = load_weights(&config, &device, &run_dir.join("last.bpk"))?;
        let op = run_dir.join("optim.bpk");
        optim = optim
            .load(&op)
            .map_err(|e| file_err(&op)(format!("cannot read the optimizer state ({e})")))?;
    }
    std::fs::copy(
        prepared_dir.join("pipeline.json"),
        run_dir.join("pipeline.json"),
    )
    .map_err(|e| file_err(run_dir)(e.to_string()))?;

    if !(0.0..=100.0).contains(&opts.open_penalty)
        || (opts.open_penalty > 0.0 && opts.gap_weight <= 0.0)
    {
        return Err(TrainError::Config(format!(
            "open penalty {}: use 0 up to 100, with a gap weight above 0 (--gap-weight W \
             --open-penalty X): it weighs the gap term's errors",
            opts.open_penalty
        )));
    }
    let mut train_samples = prepared.samples(Part::Train);
    let mut val_samples = prepared.samples(Part::Val);
    if val_samples.is_empty() {
        return Err(TrainError::Config("the prepared data has no validation speakers: prepare it with --val-speakers 1 or more".into()));
    }
    if let Some(n) = opts.val_samples {
        let step = (val_samples.len() / n.max(1)).max(1);
        val_samples = val_samples.into_iter().step_by(step).take(n).collect();
    }
    let per_epoch = opts
        .samples_per_epoch
        .unwrap_or(train_samples.len())
        .min(train_samples.len());
    let steps = per_epoch.div_ceil(opts.batch.max(1));
    let bar = crate::io::progress::bar(
        (opts.epochs.saturating_sub(state.epochs_done) * steps) as u64,
        "training",
        progress,
    );
    let root = Rng::new(opts.seed);
    let noise = quant_noise(&prepared, &config, opts.quant_noise);
    let mut stopped_early = false;
    // The inner-lip gap's row of the shape basis: d(gap)/d(parameter i).
    let k = prepared.pipeline.shape.k();
    let gap = (opts.gap_weight > 0.0).then(|| {
        let (top, bottom) = (
            2 * speechface::landmarks::INNER_LIP_TOP + 1,
            2 * speechface::landmarks::INNER_LIP_BOTTOM + 1,
        );
        let g: Vec<f32> = prepared
            .pipeline
            .shape
            .basis
            .iter()
            .map(|row| (row[bottom] - row[top]) as f32)
            .collect();
        Tensor::from_data(TensorData::new(g, [k, 1]), &device)
    });
    let mut info = RunInfo {
        format: "speechface-run".into(),
        model: config.clone(),
        options: opts.clone(),
        prepared: std::path::absolute(prepared_dir).unwrap_or_else(|_| prepared_dir.to_owned()),
        best_epoch: state.best_epoch,
        best_val_mse: state.best_val_mse,
    };
    for epoch in state.epochs_done..opts.epochs {
        if state.since_best >= opts.patience && epoch > 0 {
            stopped_early = true;
            break;
        }
        let start = Instant::now();
        // Reseeding per epoch makes a resumed run continue exactly as an uninterrupted one.
        base.seed(opts.seed.wrapping_add(1 + epoch as u64));
        let mut rng = root.fork(epoch as u64);
        // Its own stream, so a run without augmentation draws exactly what it drew before.
        let mut aug_rng = root.fork((1u64 << 32) | epoch as u64);
        train_samples.sort_unstable();
        for i in (1..train_samples.len()).rev() {
            train_samples.swap(i, rng.below(i + 1));
        }
        let (mut sum, mut count) = (0.0f64, 0usize);
        for (s, chunk) in train_samples[..per_epoch]
            .chunks(opts.batch.max(1))
            .enumerate()
        {
            let b = batch(
                &prepared,
                &config,
                chunk,
                &device,
                Some((&opts.spec_augment, &mut aug_rng)),
            );
            let err = net.forward_noisy(b.phones, b.audio, noise).sub(b.targets);
            let mut loss = err.clone().powi_scalar(2).mean();
            if let Some(g) = &gap {
                // [batch·Kv, k] × [k, 1]: each output frame's gap error.
                let rows = chunk.len() * config.output / k;
                let gap_err = err.reshape([rows, k]).matmul(g.clone());
                loss = loss + gap_loss(gap_err, opts.gap_weight, opts.open_penalty);
            }
            let value: f32 = loss.clone().into_scalar();
            let grads = GradientsParams::from_grads(loss.backward(), &net);
            net = optim.step(opts.learning_rate, net, grads);
            sum += f64::from(value) * chunk.len() as f64;
            count += chunk.len();
            bar.inc(1);
            if s % 8 == 0 {
                let scale = f64::from(config.target_scale).powi(2);
                bar.set_message(format!(
                    "epoch {} mse {:.3}",
                    epoch + 1,
                    sum / count as f64 * scale
                ));
            }
        }
        let train_mse = sum / count.max(1) as f64 * f64::from(config.target_scale).powi(2);
        let val_mse = mse(&net, &prepared, &config, &val_samples, &base);
        let seconds = start.elapsed().as_secs_f64();
        state.log.push(EpochLog {
            epoch: epoch + 1,
            train_mse,
            val_mse,
            seconds,
            samples_per_second: count as f64 / seconds.max(1e-9),
        });
        state.epochs_done = epoch + 1;
        if val_mse < state.best_val_mse {
            state.best_val_mse = val_mse;
            state.best_epoch = epoch + 1;
            state.since_best = 0;
            save_weights(&net, &run_dir.join("best.bpk"))?;
        } else {
            state.since_best += 1;
        }
        save_weights(&net, &run_dir.join("last.bpk"))?;
        let op = run_dir.join("optim.bpk");
        optim.save(&op).map_err(|e| file_err(&op)(e.to_string()))?;
        info.best_epoch = state.best_epoch;
        info.best_val_mse = state.best_val_mse;
        write_json(&run_dir.join("run.json"), &info)?;
        write_json(&run_dir.join("log.json"), &state.log)?;
        write_json(&state_path, &state)?;
        crate::animate::plot::loss_curve(
            &state
                .log
                .iter()
                .map(|e| (e.epoch, e.train_mse, e.val_mse))
                .collect::<Vec<_>>(),
            &format!("{} / {}", opts.arch.name(), opts.sizes.name),
            &run_dir.join("loss.png"),
        )?;
    }
    bar.finish_and_clear();
    Ok(TrainSummary {
        info,
        log: state.log,
        stopped_early,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The labels say the values the code uses.
    #[test]
    fn the_settings_table_states_the_defaults_the_code_uses() {
        let value = |name: &str| {
            SETTINGS
                .iter()
                .find(|s| s.name == name)
                .map(|s| s.value)
                .unwrap_or_else(|| panic!("no setting {name}"))
        };
        let sizes = Sizes::preset("tiny").unwrap();
        let o = TrainOptions::new(Arch::Multimodal, sizes);
        assert_eq!(value("mini-batch"), o.batch.to_string());
        assert_eq!(value("learning rate"), format!("{:e}", o.learning_rate));
        assert_eq!(value("epochs"), format!("at most {}", o.epochs));
        assert!(value("early stopping").starts_with(&format!("patience {} ", o.patience)));
        assert_eq!(value("seed"), o.seed.to_string());
        let (paper, tiny) = (
            Sizes::preset("paper").unwrap().dropout,
            Sizes::preset("tiny").unwrap().dropout,
        );
        assert_eq!(
            value("dropout"),
            format!("{paper} (paper preset), {tiny} (tiny preset)")
        );
        for s in SETTINGS {
            assert!(!s.source.is_empty(), "{}", s.name);
        }
        // docs/training.md shows the same table.
        let doc = include_str!("../../../docs/training.md");
        assert!(
            doc.contains(&settings_table()),
            "docs/training.md's settings table is stale"
        );
    }
}
