//! The paper's study on the synthetic corpora, in one command (`speechface study`), and the
//! evaluation of trained runs (`speechface eval`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::data::corpus::import::{Format, ImportOptions, import};
use crate::data::prepare::{Part, PrepareOptions, Prepared, prepare};
use crate::data::synth::{Preset, SynthOptions, synth};
use crate::train::eval::evaluate;
use crate::train::inference::Run;
use crate::train::model::{Arch, Sizes};
use crate::train::report::{Report, Row, table_one, table_one_seeds};
use crate::train::training::{DeviceChoice, TrainOptions, train};

/// Evaluates runs on the test speakers of `prepared` (validation speakers if it has none).
pub fn evaluate_runs(
    prepared_dir: &Path,
    runs: &[PathBuf],
) -> Result<Report, Box<dyn std::error::Error>> {
    let prepared = Prepared::read(prepared_dir)?;
    let part = if prepared.samples(Part::Test).is_empty() {
        Part::Val
    } else {
        Part::Test
    };
    let mut rows = Vec::new();
    for dir in runs {
        let run = Run::load(dir, DeviceChoice::Flex)?;
        if run.info.model.output != prepared.pipeline.shape.k() * prepared.pipeline.windows.output {
            return Err(format!(
                "{}: trained on other prepared data ({} outputs, this data needs {})",
                dir.display(),
                run.info.model.output,
                prepared.pipeline.shape.k() * prepared.pipeline.windows.output
            )
            .into());
        }
        let figures = evaluate(&prepared, part, |s| run.predict(&prepared, s));
        rows.push(Row {
            run: dir.display().to_string(),
            arch: run.info.options.arch.name().into(),
            preset: run.info.options.sizes.name.clone(),
            figures,
        });
    }
    Ok(Report {
        prepared: prepared_dir.display().to_string(),
        split: if part == Part::Test {
            "test"
        } else {
            "validation"
        }
        .into(),
        rows,
    })
}

/// Study settings.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// Layer sizes (`paper` or `tiny`).
    pub preset: String,
    /// Most epochs per network.
    pub epochs: usize,
    /// Training frames per epoch.
    pub samples_per_epoch: Option<usize>,
    /// Small corpora, few epochs.
    pub quick: bool,
    /// Seed (of the corpora, the split and the first training run).
    pub seed: u64,
    /// Training seeds per network (`seed`, `seed + 1`, …): with more than one, Table I gives
    /// mean ± sd and each model's gain over text.
    pub seeds: usize,
    /// How each corpus is split into training, validation and test.
    pub protocol: Protocol,
    /// Progress bars.
    pub progress: bool,
}

/// The study's split ([`StudyOptions::protocol`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Protocol {
    /// One validation and one test speaker held out (speaker-independent figures).
    #[default]
    Speakers,
    /// The paper's: within every speaker, 10 % of its utterances for test and 10 % for
    /// validation, drawn with the study's seed ([`crate::data::prepare::SplitBy::paper`]).
    Paper,
}

impl StudyOptions {
    /// How `prepare` splits each corpus under the protocol.
    pub fn prepare_options(&self) -> PrepareOptions {
        let base = PrepareOptions {
            progress: self.progress,
            ..Default::default()
        };
        match self.protocol {
            Protocol::Speakers => PrepareOptions {
                val_speakers: Some(1),
                test_speakers: Some(1),
                ..base
            },
            Protocol::Paper => PrepareOptions {
                split: crate::data::prepare::SplitBy::paper(self.seed),
                ..base
            },
        }
    }
}

/// Runs the study into `out`; returns Table I as Markdown (also in `out/study.md`).
pub fn run(out: &Path, opts: &StudyOptions) -> Result<String, Box<dyn std::error::Error>> {
    let sizes = Sizes::preset(&opts.preset)
        .ok_or_else(|| format!("--preset {:?}: use paper or tiny", opts.preset))?;
    let mut reports = Vec::new();
    let mut log = String::new();
    for (name, preset, format, speakers, sentences) in [
        (
            "grid",
            Preset::Grid,
            Format::Grid,
            if opts.quick { 4 } else { 8 },
            if opts.quick { 20 } else { 200 },
        ),
        (
            "savee",
            Preset::Savee,
            Format::Savee,
            4,
            if opts.quick { 28 } else { 105 },
        ),
    ] {
        let dir = out.join(name);
        let raw = dir.join("raw");
        let corpus = dir.join("corpus");
        let prepared_dir = dir.join("prepared");
        let start = std::time::Instant::now();
        if !raw.join("synth.json").is_file() {
            synth(
                &raw,
                &SynthOptions {
                    preset,
                    speakers,
                    sentences,
                    text: crate::data::synth::Text::Grid,
                    rest: crate::data::synth::Rest::Relaxed,
                    seed: opts.seed,
                    jobs: 2,
                    progress: opts.progress,
                },
            )?;
        }
        import(&raw, format, &ImportOptions::new(format), &corpus)?;
        let prepared = prepare(&corpus, &prepared_dir, &opts.prepare_options())?;
        crate::animate::plot::shape_modes(&prepared.pipeline.shape, &dir.join("shape_modes.png"))?;
        let _ = writeln!(
            log,
            "- {name}: {speakers} speakers × {sentences} sentences, k = {}, corpus and features in {:.0} s",
            prepared.pipeline.shape.k(),
            start.elapsed().as_secs_f64()
        );
        let mut per_seed = Vec::new();
        for seed in opts.seed..opts.seed + opts.seeds.max(1) as u64 {
            // One seed keeps the folder names of a single study; several get a suffix each.
            let suffix = if opts.seeds > 1 {
                format!("-seed{seed}")
            } else {
                String::new()
            };
            let mut runs = Vec::new();
            for arch in [Arch::Text, Arch::Speech, Arch::Multimodal] {
                let run_dir = dir.join(format!("run-{}{suffix}", arch.name()));
                let mut t = TrainOptions::new(arch, sizes.clone());
                t.epochs = if opts.quick {
                    opts.epochs.min(3)
                } else {
                    opts.epochs
                };
                t.samples_per_epoch = opts.samples_per_epoch;
                t.seed = seed;
                let start = std::time::Instant::now();
                let s = train(&prepared_dir, &run_dir, &t, true, opts.progress)?;
                let _ = writeln!(
                    log,
                    "  - {} (seed {seed}): {} epochs (best {}), {:.0} s, {:.0} samples/s",
                    arch.name(),
                    s.log.len(),
                    s.info.best_epoch,
                    start.elapsed().as_secs_f64(),
                    s.log.last().map_or(0.0, |e| e.samples_per_second)
                );
                runs.push(run_dir);
            }
            let report = evaluate_runs(&prepared_dir, &runs)?;
            report.write(&dir.join(format!("report{suffix}")))?;
            per_seed.push(report);
        }
        reports.push(per_seed);
    }
    let table = if opts.seeds > 1 {
        table_one_seeds(&reports[0], &reports[1])
    } else {
        table_one(&reports[0][0], &reports[1][0])
    };
    let mut md = String::new();
    let _ = writeln!(md, "# Study: Table I on the synthetic corpora\n");
    let _ = writeln!(
        md,
        "**Synthetic data**: GRID-like and SAVEE-like corpora made by `speechface corpus synth`, not the real GRID and SAVEE.\n"
    );
    let _ = writeln!(md, "{table}");
    let _ = writeln!(
        md,
        "Settings: preset `{}`, at most {} epochs (patience 5), batch 128, Adam 1e-3, seed {} ({} in all), {}.\n",
        opts.preset,
        opts.epochs,
        opts.seed,
        opts.seeds.max(1),
        match opts.protocol {
            Protocol::Speakers => "one test and one validation speaker held out",
            Protocol::Paper =>
                "the paper's protocol: 10 % of every speaker's utterances for test, 10 % for validation",
        }
    );
    let _ = writeln!(
        md,
        "Where the training settings come from:\n\n{}",
        crate::train::training::settings_table()
    );
    md.push_str(&log);
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("study.md"), &md)?;
    std::fs::write(
        out.join("study.json"),
        serde_json::to_string_pretty(&reports)?,
    )?;
    Ok(table)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_protocol_chooses_the_split() {
        let mut o = StudyOptions {
            preset: "tiny".into(),
            epochs: 1,
            samples_per_epoch: None,
            quick: true,
            seed: 5,
            seeds: 1,
            protocol: Protocol::Speakers,
            progress: false,
        };
        let p = o.prepare_options();
        assert_eq!((p.val_speakers, p.test_speakers), (Some(1), Some(1)));
        assert_eq!(p.split, crate::data::prepare::SplitBy::Speakers);
        o.protocol = Protocol::Paper;
        let p = o.prepare_options();
        assert_eq!((p.val_speakers, p.test_speakers), (None, None));
        assert_eq!(p.split, crate::data::prepare::SplitBy::paper(5));
    }
}
