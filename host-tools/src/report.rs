//! Evaluation reports: `REPORT.json` and `REPORT.md`, laid out like the paper's Table I.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::eval::Figures;

/// One evaluated model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Run folder.
    pub run: String,
    /// `text`, `speech` or `multimodal`.
    pub arch: String,
    /// Preset.
    pub preset: String,
    /// Figures on the test speakers.
    pub figures: Figures,
}

/// A report over several runs on one prepared data set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The prepared data.
    pub prepared: String,
    /// Split evaluated (`test`, or `val` when there are no test speakers).
    pub split: String,
    /// Rows.
    pub rows: Vec<Row>,
}

/// The paper's Table I: (dataset, model) → (PCA MSE, shape MSE).
pub const PAPER: [(&str, &str, f64, f64); 6] = [
    ("GRID", "text", 10.7, 0.53),
    ("GRID", "speech", 7.86, 0.44),
    ("GRID", "multimodal", 7.26, 0.39),
    ("SAVEE", "text", 12.9, 0.76),
    ("SAVEE", "speech", 8.28, 0.53),
    ("SAVEE", "multimodal", 6.75, 0.42),
];

impl Report {
    /// The Markdown table.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# Evaluation on {} ({} speakers)\n",
            self.prepared, self.split
        );
        let _ = writeln!(
            s,
            "| model | preset | frames | PCA MSE (px²) | shape MSE (px²/landmark) | max lip error (px) | bilabial gap pred / true (px) |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|");
        for r in &self.rows {
            let f = &r.figures;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.3} | {:.3} | {:.2} | {:.2} / {:.2} |",
                r.arch,
                r.preset,
                f.frames,
                f.pca_mse,
                f.shape_mse,
                f.lip_max_error,
                f.bilabial.predicted_gap,
                f.bilabial.true_gap
            );
        }
        let _ = writeln!(
            s,
            "\nShape MSE is the squared landmark distance in the 150 × 150 px frame, averaged over the 36 landmarks and the frames;"
        );
        let _ = writeln!(
            s,
            "PCA MSE is averaged over the k parameters (pixels, orthonormal basis). Runs: "
        );
        for r in &self.rows {
            let _ = writeln!(s, "- {}: `{}`", r.arch, r.run);
        }
        s
    }

    /// Writes `BASE.json` and `BASE.md`.
    pub fn write(&self, base: &Path) -> std::io::Result<()> {
        if let Some(dir) = base.parent()
            && !dir.as_os_str().is_empty()
        {
            std::fs::create_dir_all(dir)?;
        }
        std::fs::write(
            base.with_extension("json"),
            serde_json::to_string_pretty(self).unwrap_or_default(),
        )?;
        std::fs::write(base.with_extension("md"), self.markdown())
    }
}

/// Table I for a study: our figures on both data sets beside the paper's.
pub fn table_one(grid: &Report, savee: &Report) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| model | GRID-like PCA MSE | GRID-like shape MSE | SAVEE-like PCA MSE | SAVEE-like shape MSE | paper GRID PCA / shape | paper SAVEE PCA / shape |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for arch in ["text", "speech", "multimodal"] {
        let get = |r: &Report| {
            r.rows
                .iter()
                .find(|x| x.arch == arch)
                .map(|x| (x.figures.pca_mse, x.figures.shape_mse))
        };
        let paper = |d: &str| {
            PAPER
                .iter()
                .find(|p| p.0 == d && p.1 == arch)
                .map(|p| (p.2, p.3))
                .unwrap_or((f64::NAN, f64::NAN))
        };
        let (g, v) = (get(grid), get(savee));
        let cell = |x: Option<(f64, f64)>, i: usize| {
            x.map_or("—".to_owned(), |x| {
                format!("{:.3}", if i == 0 { x.0 } else { x.1 })
            })
        };
        let (pg, ps) = (paper("GRID"), paper("SAVEE"));
        let _ = writeln!(
            s,
            "| {arch} | {} | {} | {} | {} | {} / {} | {} / {} |",
            cell(g, 0),
            cell(g, 1),
            cell(v, 0),
            cell(v, 1),
            pg.0,
            pg.1,
            ps.0,
            ps.1
        );
    }
    s
}
