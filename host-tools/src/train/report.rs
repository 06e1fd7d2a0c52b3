//! Evaluation reports: `REPORT.json` and `REPORT.md`, laid out like the paper's Table I.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::train::eval::Figures;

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

/// Mean and sample standard deviation (0 for one value) of `v`.
fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n.max(1.0);
    let var = if v.len() > 1 {
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (m, var.sqrt())
}

/// Table I over several seeds: for each dataset, each model's PCA and shape MSE as mean ± sd over
/// the `grid` and `savee` reports (one per seed), and each model's gain over the text model
/// (`1 − mean / text mean`), beside the paper's figures and gains.
pub fn table_one_seeds(grid: &[Report], savee: &[Report]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| dataset | model | PCA MSE (mean ± sd) | shape MSE (mean ± sd) | gain over text, PCA / shape | paper PCA / shape | paper gain over text |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for (dataset, paper_name, reports) in
        [("GRID-like", "GRID", grid), ("SAVEE-like", "SAVEE", savee)]
    {
        let figures = |arch: &str| -> (Vec<f64>, Vec<f64>) {
            reports
                .iter()
                .filter_map(|r| r.rows.iter().find(|x| x.arch == arch))
                .map(|x| (x.figures.pca_mse, x.figures.shape_mse))
                .unzip()
        };
        let paper = |arch: &str| {
            PAPER
                .iter()
                .find(|p| p.0 == paper_name && p.1 == arch)
                .map_or((f64::NAN, f64::NAN), |p| (p.2, p.3))
        };
        let (tp, ts) = figures("text");
        let (text_pca, text_shape) = (mean_sd(&tp).0, mean_sd(&ts).0);
        let (paper_tp, paper_ts) = paper("text");
        for arch in ["text", "speech", "multimodal"] {
            let (p, sh) = figures(arch);
            if p.is_empty() {
                continue;
            }
            let ((pm, psd), (sm, ssd)) = (mean_sd(&p), mean_sd(&sh));
            let (pp, ps) = paper(arch);
            let _ = writeln!(
                s,
                "| {dataset} | {arch} | {pm:.3} ± {psd:.3} | {sm:.3} ± {ssd:.3} | {:.0} % / {:.0} % | {pp} / {ps} | {:.0} % / {:.0} % |",
                100.0 * (1.0 - pm / text_pca),
                100.0 * (1.0 - sm / text_shape),
                100.0 * (1.0 - pp / paper_tp),
                100.0 * (1.0 - ps / paper_ts),
            );
        }
    }
    let n = grid.len().max(savee.len());
    let _ = writeln!(
        s,
        "\n{n} seeds; sd is the sample standard deviation over them."
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(text: (f64, f64), mm: (f64, f64)) -> Report {
        let row = |arch: &str, (pca, shape): (f64, f64)| {
            let mut figures: Figures = serde_json::from_value(serde_json::json!({
                "frames": 10, "pca_mse": pca, "shape_mse": shape, "lip_max_error": 1.0,
                "bilabial": {"frames": 1, "predicted_gap": 0.0, "true_gap": 0.0,
                             "gap_error": 0.0, "open_vowel_true_gap": 1.0}
            }))
            .unwrap();
            figures.pca_mse = pca;
            Row {
                run: "r".into(),
                arch: arch.into(),
                preset: "tiny".into(),
                figures,
            }
        };
        Report {
            prepared: "p".into(),
            split: "test".into(),
            rows: vec![row("text", text), row("multimodal", mm)],
        }
    }

    #[test]
    fn table_one_over_seeds_gives_mean_sd_and_gains() {
        let grid = [
            report((10.0, 1.0), (5.0, 0.4)),
            report((12.0, 1.0), (7.0, 0.6)),
        ];
        let savee = [report((4.0, 2.0), (2.0, 1.0))];
        let t = table_one_seeds(&grid, &savee);
        // GRID-like text: mean 11, sd √2; multimodal 6 ± √2, gains 1 − 6/11 = 45 %, 1 − 0.5 = 50 %.
        assert!(
            t.contains("| GRID-like | text | 11.000 ± 1.414 | 1.000 ± 0.000 | 0 % / 0 % |"),
            "{t}"
        );
        assert!(t.contains("| GRID-like | multimodal | 6.000 ± 1.414 | 0.500 ± 0.141 | 45 % / 50 % | 7.26 / 0.39 | 32 % / 26 % |"), "{t}");
        assert!(t.contains("| SAVEE-like | multimodal | 2.000 ± 0.000 | 1.000 ± 0.000 | 50 % / 50 % | 6.75 / 0.42 | 48 % / 45 % |"), "{t}");
        // No speech rows were given: none are printed.
        assert!(!t.contains("| speech |"), "{t}");
        assert!(t.contains("2 seeds"));
    }
}
