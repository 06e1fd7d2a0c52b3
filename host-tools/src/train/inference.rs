//! Running a trained network on prepared data.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::prelude::*;

use super::data::batch;
use super::model::{ModelConfig, Net};
use super::training::{DeviceChoice, RunInfo, TrainError, load_weights};
use crate::data::prepare::Prepared;

/// A trained network, loaded for inference.
#[derive(Debug)]
pub struct Run {
    /// Its folder.
    pub dir: PathBuf,
    /// `run.json`.
    pub info: RunInfo,
    /// The network (best epoch), in validation mode.
    pub net: Net,
    /// Where it runs.
    pub device: Device,
}

impl Run {
    /// Loads `dir/run.json` and the best epoch's weights onto `device`.
    pub fn load(dir: &Path, device: DeviceChoice) -> Result<Run, TrainError> {
        let path = dir.join("run.json");
        let text = std::fs::read_to_string(&path).map_err(|e| TrainError::File {
            path: path.clone(),
            message: format!("{e}; is this a folder written by `speechface train`?"),
        })?;
        let info: RunInfo = serde_json::from_str(&text).map_err(|e| TrainError::File {
            path: path.clone(),
            message: format!("not a run file ({e})"),
        })?;
        let device = device.device()?;
        let net = load_weights(&info.model, &device, &dir.join("best.bpk"))?.valid();
        Ok(Run {
            dir: dir.to_owned(),
            info,
            net,
            device,
        })
    }

    /// The model configuration.
    pub fn config(&self) -> &ModelConfig {
        &self.info.model
    }

    /// PCA windows `[Kv, k]` (unscaled) predicted at each sample, row-major.
    pub fn predict(&self, prepared: &Prepared, samples: &[(usize, usize)]) -> Vec<f32> {
        let config = &self.info.model;
        let mut out = Vec::with_capacity(samples.len() * config.output);
        for chunk in samples.chunks(512) {
            let b = batch(prepared, config, chunk, &self.device, None);
            let y = self
                .net
                .forward(b.phones, b.audio)
                .mul_scalar(config.target_scale);
            out.extend(y.into_data().try_to_vec::<f32>().unwrap_or_default());
        }
        out
    }
}
