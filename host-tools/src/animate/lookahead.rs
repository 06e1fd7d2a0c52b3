//! `lookahead-curve`: how good models with different lookaheads are, side by side.
//!
//! Each model (one per lookahead, e.g. from `corpus prepare --lookahead-ms L`) is measured on
//! real clips with [`speech_eval`]'s five figures and, where given, by the
//! synthetic test MSE `speechface eval` wrote for its run. The result is a table
//! (`curve.md`), the numbers (`curve.json`) and a plot (`curve.png`), ordered by the lookahead
//! each model's animator actually waits for.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::Error;
use crate::animate::speech_eval::{self, Figure};

/// One model's point of the curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Point {
    /// The model file.
    pub model: String,
    /// Its lookahead, ms (the runtime's `Requirements::lookahead_ms`).
    pub lookahead_ms: f64,
    /// p/b/m closed on the real clips.
    pub pbm_closed: Figure,
    /// Pauses closed.
    pub pauses_closed: Figure,
    /// Viseme class agreement.
    pub class_agreement: Figure,
    /// AUC open vowel > p/b/m.
    pub auc: Figure,
    /// Synthetic test PCA-space MSE (px²), from the run's `speechface eval` report.
    pub synthetic_pca_mse: Option<f64>,
    /// Synthetic test shape-space MSE per landmark (px²).
    pub synthetic_shape_mse: Option<f64>,
}

/// The curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Curve {
    /// Always `speechface-lookahead-curve`.
    pub format: &'static str,
    /// Real clips measured, and their seconds.
    pub clips: usize,
    /// Seconds of real speech.
    pub seconds: f64,
    /// By lookahead.
    pub points: Vec<Point>,
}

/// The test MSEs of a `speechface eval` report (its first row).
fn synthetic(path: &Path) -> Result<(f64, f64), Error> {
    let bad = |message: String| Error::Output {
        path: path.to_owned(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        bad(format!(
            "not JSON ({e}): pass the REPORT.json of `speechface eval`"
        ))
    })?;
    let f = &v["rows"][0]["figures"];
    match (f["pca_mse"].as_f64(), f["shape_mse"].as_f64()) {
        (Some(p), Some(s)) => Ok((p, s)),
        _ => Err(bad(
            "no rows[0].figures.pca_mse / shape_mse: pass the REPORT.json of `speechface eval`"
                .into(),
        )),
    }
}

/// Measures each of `models` on the clips in `dirs`; `synthetic[i]`, where given, is the
/// `speechface eval` report of `models[i]`'s run.
pub fn curve(
    models: &[PathBuf],
    dirs: &[PathBuf],
    synthetic_reports: &[PathBuf],
) -> Result<Curve, Error> {
    if !synthetic_reports.is_empty() && synthetic_reports.len() != models.len() {
        return Err(Error::Output {
            path: synthetic_reports[0].clone(),
            message: format!(
                "{} synthetic reports for {} models: give one per model, in the same order, or none",
                synthetic_reports.len(),
                models.len()
            ),
        });
    }
    let mut clips = Vec::new();
    for d in dirs {
        clips.extend(speech_eval::clips_in(d)?);
    }
    if clips.is_empty() {
        return Err(Error::Output {
            path: dirs.first().cloned().unwrap_or_default(),
            message: "no clips: each needs NAME.wav and an alignment beside it".into(),
        });
    }
    let mut points = Vec::new();
    let mut seconds = 0.0;
    for (i, path) in models.iter().enumerate() {
        let bytes = crate::convert::runtime::read_model(path)?;
        let report = speech_eval::evaluate(&bytes, path, &clips, false)?;
        seconds = report.clips.iter().map(|c| c.seconds).sum();
        let syn = synthetic_reports.get(i).map(|p| synthetic(p)).transpose()?;
        let p = &report.pooled;
        points.push(Point {
            model: path.display().to_string(),
            lookahead_ms: f64::from(report.lookahead_ms),
            pbm_closed: p.pbm_closed,
            pauses_closed: p.pauses_closed,
            class_agreement: p.class_agreement,
            auc: p.auc,
            synthetic_pca_mse: syn.map(|s| s.0),
            synthetic_shape_mse: syn.map(|s| s.1),
        });
    }
    points.sort_by(|a, b| a.lookahead_ms.total_cmp(&b.lookahead_ms));
    Ok(Curve {
        format: "speechface-lookahead-curve",
        clips: clips.len(),
        seconds,
        points,
    })
}

impl Curve {
    /// The table.
    pub fn markdown(&self) -> String {
        use std::fmt::Write as _;
        let cell = |f: &Figure| match (f.value, f.ci) {
            (Some(v), Some([lo, hi])) => format!("{v:.2} [{lo:.2}, {hi:.2}]"),
            (Some(v), None) => format!("{v:.2}"),
            _ => "–".to_owned(),
        };
        let num = |x: Option<f64>| x.map_or("–".to_owned(), |v| format!("{v:.3}"));
        let mut t = format!(
            "On {} real clips ({:.1} s); synthetic MSE on the runs' test speaker:\n\n",
            self.clips, self.seconds
        );
        t.push_str("| lookahead ms | model | p/b/m closed | pauses closed | viseme class agreement | AUC | synthetic PCA MSE | synthetic shape MSE |\n");
        t.push_str("|---|---|---|---|---|---|---|---|\n");
        for p in &self.points {
            let _ = writeln!(
                t,
                "| {:.1} | {} | {} | {} | {} | {} | {} | {} |",
                p.lookahead_ms,
                p.model,
                cell(&p.pbm_closed),
                cell(&p.pauses_closed),
                cell(&p.class_agreement),
                cell(&p.auc),
                num(p.synthetic_pca_mse),
                num(p.synthetic_shape_mse)
            );
        }
        t
    }
}

/// `lookahead-curve`: [`curve`], then `curve.json`, `curve.md` and `curve.png` in `out`.
pub fn run(
    models: &[PathBuf],
    dirs: &[PathBuf],
    synthetic_reports: &[PathBuf],
    out: &Path,
) -> Result<Curve, Error> {
    let c = curve(models, dirs, synthetic_reports)?;
    speech_eval::write_json_and_markdown(out, "curve", &c, &c.markdown())?;
    let series = |f: fn(&Point) -> Option<f64>| -> Vec<(f64, f64)> {
        c.points
            .iter()
            .filter_map(|p| f(p).map(|v| (p.lookahead_ms, v)))
            .collect()
    };
    let png = out.join("curve.png");
    crate::animate::plot::lookahead_curve(
        &[
            ("p/b/m closed", series(|p| p.pbm_closed.value)),
            ("pauses closed", series(|p| p.pauses_closed.value)),
            (
                "viseme class agreement",
                series(|p| p.class_agreement.value),
            ),
            ("AUC open vowel > p/b/m", series(|p| p.auc.value)),
        ],
        &series(|p| p.synthetic_shape_mse),
        &png,
    )
    .map_err(|e| Error::Output {
        path: e.path,
        message: e.message,
    })?;
    Ok(c)
}
