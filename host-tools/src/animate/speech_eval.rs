//! `eval-speech`: how a model animates real recorded speech, measured against reference phones.
//!
//! Each clip is a WAV with a phone alignment beside it (`NAME.phones.tsv`, `NAME.tsv`,
//! `NAME.TextGrid`, `NAME.lab` or `NAME_phone.lab`). The model runs over the clip as `animate`
//! runs it; each frame's **openness** is the inner-lip gap (landmarks 30 → 34, signed: negative
//! when the lower lip is above the upper) divided by its 95th percentile over the clip (on a
//! 100 Hz grid, negative values counted as 0), clipped to `[0, 1]`. It is read at the midpoint
//! of each reference phone:
//!
//! - **p/b/m closed**: the fraction of `P B M` with openness ≤ 0.2;
//! - **pauses closed**: the same at silences of 150 ms or more;
//! - **AUC**: P(openness at `AA AE AH AO AW AY` > openness at `P B M`), ties counting half;
//! - **viseme class agreement**: the frame's strongest OVR viseme (from the landmarks, as
//!   `animate --visemes landmarks` gives it) in the reference phone's class: closed (`P B M` →
//!   `PP`), labiodental (`F V` → `FF`), open (`AA AE AH AO AW AY EH` → `aa`, `E`), rounded (`UW
//!   OW W UH OY` → `oh`, `ou`); pauses and other phones are not counted;
//! - **best lag**: the shift (−200…+200 ms, 20 ms steps) of the openness track that best
//!   correlates with the target 1 at open vowels, 0 at `P B M` and silences.
//!
//! Figures are given per clip and pooled over the reference segments of all clips, with 95%
//! bootstrap intervals (1000 resamples of the pooled segments, seeded). The definitions are
//! those of the project's real-speech benchmark, so both give the same point figures on the
//! same clips.

use std::path::{Path, PathBuf};

use serde::Serialize;
use speechface::landmarks::LANDMARK_COUNT;
use speechface::phones::Phone;

use crate::animate::visemes::{self, Source};
use crate::convert::runtime::AnimatedFrame;
use crate::data::synth::rng::Rng;
use crate::io::labels::{self, PhoneSegment};
pub use crate::io::labels::{Clip, clips_in};
use crate::{Error, animate};

/// Openness at or below which the lips count as closed.
pub const CLOSED: f64 = 0.2;
/// Shortest silence that counts as a pause, s.
pub const PAUSE_MIN_S: f64 = 0.150;
/// Bootstrap resamples.
pub const RESAMPLES: usize = 1000;

/// Landmarks whose distance is the inner-lip gap (upper and lower inner lip, middle).
const GAP_POINTS: (usize, usize) = (30, 34);

/// The four viseme classes the agreement is counted in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Class {
    /// `P B M` (`PP`).
    Closed,
    /// `F V` (`FF`).
    Labiodental,
    /// `AA AE AH AO AW AY EH` (`aa`, `E`).
    Open,
    /// `UW OW W UH OY` (`oh`, `ou`).
    Rounded,
}

impl Class {
    /// The class of a reference phone (`None`: not counted).
    pub fn of_phone(p: Phone) -> Option<Class> {
        Some(match p.name() {
            "p" | "b" | "m" => Class::Closed,
            "f" | "v" => Class::Labiodental,
            "aa" | "ae" | "ah" | "ao" | "aw" | "ay" | "eh" => Class::Open,
            "uw" | "ow" | "w" | "uh" | "oy" => Class::Rounded,
            _ => return None,
        })
    }

    /// The class of an OVR viseme (`None`: none of the four).
    pub fn of_viseme(name: &str) -> Option<Class> {
        Some(match name {
            "PP" => Class::Closed,
            "FF" => Class::Labiodental,
            "aa" | "E" => Class::Open,
            "oh" | "ou" => Class::Rounded,
            _ => return None,
        })
    }
}

/// Whether a reference phone is one of `P B M`.
pub fn bilabial(p: Phone) -> bool {
    matches!(p.name(), "p" | "b" | "m")
}

/// Whether a reference phone is one of the open vowels `AA AE AH AO AW AY`.
pub fn open_vowel(p: Phone) -> bool {
    matches!(p.name(), "aa" | "ae" | "ah" | "ao" | "aw" | "ay")
}

/// Whether a reference segment is a pause: a silence of [`PAUSE_MIN_S`] or more.
pub fn is_pause(seg: &PhoneSegment) -> bool {
    seg.phone.is_silence() && seg.end - seg.start >= PAUSE_MIN_S
}

/// What one clip gave at its reference segments (openness already normalised).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Samples {
    /// Openness at `P B M`.
    pub bilabial: Vec<f64>,
    /// Openness at open vowels.
    pub open: Vec<f64>,
    /// Openness at pauses of 150 ms or more.
    pub pauses: Vec<f64>,
    /// Reference class and the frame's class, for the segments that have a class.
    pub classes: Vec<(Class, Option<Class>)>,
}

impl Samples {
    fn extend(&mut self, other: &Samples) {
        self.bilabial.extend(&other.bilabial);
        self.open.extend(&other.open);
        self.pauses.extend(&other.pauses);
        self.classes.extend(&other.classes);
    }
}

/// A figure with its 95% bootstrap interval; `value` is `None` where nothing was counted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Figure {
    /// The figure.
    pub value: Option<f64>,
    /// 2.5% and 97.5% bootstrap quantiles.
    pub ci: Option<[f64; 2]>,
    /// How many reference segments it counts.
    pub n: usize,
}

/// The five figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figures {
    /// p/b/m closed.
    pub pbm_closed: Figure,
    /// Pauses closed.
    pub pauses_closed: Figure,
    /// Viseme class agreement.
    pub class_agreement: Figure,
    /// AUC open vowel > p/b/m.
    pub auc: Figure,
    /// Median openness at open vowels.
    pub open_median: Option<f64>,
}

/// One clip's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClipReport {
    /// Clip name.
    pub name: String,
    /// Seconds of audio.
    pub seconds: f64,
    /// The figures.
    pub figures: Figures,
    /// Best lag, ms, and its correlation.
    pub best_lag: Option<(i32, f64)>,
    /// What was sampled.
    pub samples: Samples,
    /// Frame times (centres), s, and openness, for the plot.
    #[serde(skip)]
    pub track: (Vec<f64>, Vec<f64>),
    /// Reference phones, for the plot.
    #[serde(skip)]
    pub segments: Vec<PhoneSegment>,
}

/// The whole evaluation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// Always `speechface-eval-speech`.
    pub format: &'static str,
    /// The model's name.
    pub model: String,
    /// Its lookahead, ms.
    pub lookahead_ms: f32,
    /// Whether the model read the reference phones (multimodal and text models do).
    pub reads_phones: bool,
    /// Pooled over every clip's segments.
    pub pooled: Figures,
    /// Median over clips of the best lag, ms.
    pub best_lag_median_ms: Option<f64>,
    /// Per clip.
    pub clips: Vec<ClipReport>,
}

/// Openness per frame: the signed inner-lip gap over its 95th percentile on a 100 Hz grid.
pub fn openness(times: &[f64], gaps: &[f64], seconds: f64) -> Vec<f64> {
    if times.is_empty() || gaps.len() != times.len() {
        return Vec::new();
    }
    let steps = (seconds / 0.01) as usize;
    let mut grid: Vec<f64> = (0..steps)
        .map(|i| value_at(times, gaps, i as f64 * 0.01).max(0.0))
        .collect();
    grid.sort_by(f64::total_cmp);
    let p95 = if grid.is_empty() {
        0.0
    } else {
        grid[((0.95 * (grid.len() - 1) as f64).round() as usize).min(grid.len() - 1)]
    };
    let scale = if p95 > 1e-9 { p95 } else { 1.0 };
    gaps.iter().map(|g| (g.max(0.0) / scale).min(1.0)).collect()
}

/// The value of the frame covering `t` (frames are centred on their times, each covering one
/// frame period; before the first frame, the first). Callers pass `values` as long as `times`,
/// and not empty.
fn value_at<T: Copy>(times: &[f64], values: &[T], t: f64) -> T {
    let i = index_at(times, t)
        .unwrap_or(0)
        .min(values.len().saturating_sub(1));
    values[i]
}

fn index_at(times: &[f64], t: f64) -> Option<usize> {
    let half = if times.len() > 1 {
        (times[1] - times[0]) / 2.0
    } else {
        0.02
    };
    if times.is_empty() {
        return None;
    }
    // The last frame whose start (centre - half) is at or before t.
    Some(times.partition_point(|&c| c - half <= t).saturating_sub(1))
}

/// The segments' samples of an openness track (and of the frames' classes, when given).
pub fn sample(
    times: &[f64],
    open: &[f64],
    classes: Option<&[Option<Class>]>,
    segments: &[PhoneSegment],
) -> Samples {
    let mut s = Samples::default();
    if times.is_empty() || open.len() != times.len() {
        return s;
    }
    for seg in segments {
        let mid = 0.5 * (seg.start + seg.end);
        let v = value_at(times, open, mid);
        if bilabial(seg.phone) {
            s.bilabial.push(v);
        }
        if open_vowel(seg.phone) {
            s.open.push(v);
        }
        if is_pause(seg) {
            s.pauses.push(v);
        }
        if let (Some(c), Some(frames)) = (
            Class::of_phone(seg.phone),
            classes.filter(|c| c.len() == times.len()),
        ) {
            s.classes.push((c, value_at(times, frames, mid)));
        }
    }
    s
}

fn closed_fraction(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().filter(|&&x| x <= CLOSED).count() as f64 / v.len() as f64)
}

fn agreement(c: &[(Class, Option<Class>)]) -> Option<f64> {
    (!c.is_empty())
        .then(|| c.iter().filter(|(r, f)| Some(*r) == *f).count() as f64 / c.len() as f64)
}

/// P(a random open vowel is more open than a random bilabial), ties half.
pub fn auc(open: &[f64], bilabial: &[f64]) -> Option<f64> {
    if open.is_empty() || bilabial.is_empty() {
        return None;
    }
    let mut wins = 0.0;
    for &o in open {
        for &b in bilabial {
            wins += if o > b {
                1.0
            } else if o == b {
                0.5
            } else {
                0.0
            };
        }
    }
    Some(wins / (open.len() * bilabial.len()) as f64)
}

fn median(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    Some(if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    })
}

fn resample<T: Copy>(v: &[T], rng: &mut Rng) -> Vec<T> {
    (0..v.len()).map(|_| v[rng.below(v.len())]).collect()
}

fn interval(mut draws: Vec<f64>) -> Option<[f64; 2]> {
    if draws.is_empty() {
        return None;
    }
    draws.sort_by(f64::total_cmp);
    let q = |f: f64| draws[((f * draws.len() as f64) as usize).min(draws.len() - 1)];
    Some([q(0.025), q(0.975)])
}

/// The figures of some samples, with bootstrap intervals (seeded: the same samples give the
/// same intervals).
pub fn figures(s: &Samples) -> Figures {
    let mut rng = Rng::new(7);
    let boot = |n: usize, rng: &mut Rng, f: &mut dyn FnMut(&mut Rng) -> Option<f64>| {
        if n < 2 {
            return None;
        }
        interval((0..RESAMPLES).filter_map(|_| f(rng)).collect())
    };
    let figure = |value: Option<f64>, ci, n| Figure { value, ci, n };
    Figures {
        pbm_closed: figure(
            closed_fraction(&s.bilabial),
            boot(s.bilabial.len(), &mut rng, &mut |r| {
                closed_fraction(&resample(&s.bilabial, r))
            }),
            s.bilabial.len(),
        ),
        pauses_closed: figure(
            closed_fraction(&s.pauses),
            boot(s.pauses.len(), &mut rng, &mut |r| {
                closed_fraction(&resample(&s.pauses, r))
            }),
            s.pauses.len(),
        ),
        class_agreement: figure(
            agreement(&s.classes),
            boot(s.classes.len(), &mut rng, &mut |r| {
                agreement(&resample(&s.classes, r))
            }),
            s.classes.len(),
        ),
        auc: figure(
            auc(&s.open, &s.bilabial),
            boot(s.open.len().min(s.bilabial.len()), &mut rng, &mut |r| {
                auc(&resample(&s.open, r), &resample(&s.bilabial, r))
            }),
            s.open.len() + s.bilabial.len(),
        ),
        open_median: median(&s.open),
    }
}

fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx).powi(2);
        syy += (b - my).powi(2);
    }
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

/// The lag (ms) that best correlates openness with the open/closed target, and the correlation.
pub fn best_lag(times: &[f64], open: &[f64], segments: &[PhoneSegment]) -> Option<(i32, f64)> {
    if times.is_empty() || open.len() != times.len() {
        return None;
    }
    let points: Vec<(f64, f64)> = segments
        .iter()
        .filter_map(|s| {
            let target = if open_vowel(s.phone) {
                1.0
            } else if bilabial(s.phone) || s.phone.is_silence() {
                0.0
            } else {
                return None;
            };
            Some((0.5 * (s.start + s.end), target))
        })
        .collect();
    let ys: Vec<f64> = points.iter().map(|p| p.1).collect();
    let mut best: Option<(i32, f64)> = None;
    for lag in (-200..=200).step_by(20) {
        let xs: Vec<f64> = points
            .iter()
            .map(|(t, _)| value_at(times, open, t + f64::from(lag) / 1000.0))
            .collect();
        if let Some(c) = pearson(&xs, &ys)
            && best.is_none_or(|(_, b)| c > b)
        {
            best = Some((lag, c));
        }
    }
    best
}

/// Reads a clip's reference phones. HTK/HTS times (100 ns units) are taken as `N·1e-7` s, the
/// benchmark's arithmetic, so that a pause of exactly 150 ms falls on the same side of the
/// threshold in both.
pub fn reference_phones(path: &Path) -> Result<Vec<PhoneSegment>, Error> {
    let mut segments = labels::read_any(path)?;
    if path.extension().and_then(|e| e.to_str()) == Some("lab") {
        for s in &mut segments {
            s.start = (s.start * 1e7).round() * 1e-7;
            s.end = (s.end * 1e7).round() * 1e-7;
        }
    }
    Ok(segments)
}

/// Runs `model` over each clip and measures it.
pub fn evaluate(
    model_bytes: &[u8],
    model_path: &Path,
    clips: &[Clip],
    progress: bool,
) -> Result<Report, Error> {
    let model = crate::convert::runtime::open(model_path, model_bytes)?;
    let reads_phones = model.arch().uses_phones();
    let mut reports = Vec::new();
    let mut pooled = Samples::default();
    let mut lookahead_ms = 0.0;
    let bar = crate::io::progress::bar(clips.len() as u64, "eval-speech", progress);
    for clip in clips {
        bar.inc(1);
        let segments = reference_phones(&clip.phones)?;
        let run = animate::compute(
            model_bytes,
            model_path,
            &clip.wav,
            &animate::Options {
                phones: reads_phones.then(|| clip.phones.clone()),
                visemes: Some(Source::Landmarks),
                ..Default::default()
            },
        )?;
        lookahead_ms = run.lookahead_ms;
        let times: Vec<f64> = run.frames.iter().map(|f| f.time).collect();
        let gaps: Vec<f64> = run.frames.iter().map(signed_gap).collect();
        let open = openness(&times, &gaps, run.audio_seconds);
        let classes: Vec<Option<Class>> = run
            .visemes
            .as_deref()
            .unwrap_or_default()
            .iter()
            .map(|w| Class::of_viseme(visemes::NAMES[visemes::strongest(w)]))
            .collect();
        let s = sample(&times, &open, Some(&classes), &segments);
        pooled.extend(&s);
        reports.push(ClipReport {
            name: clip.name.clone(),
            seconds: run.audio_seconds,
            figures: figures(&s),
            best_lag: best_lag(&times, &open, &segments),
            samples: s,
            track: (times, open),
            segments,
        });
    }
    bar.finish_and_clear();
    let lags: Vec<f64> = reports
        .iter()
        .filter_map(|c| c.best_lag.map(|l| f64::from(l.0)))
        .collect();
    Ok(Report {
        format: "speechface-eval-speech",
        model: model.name().to_owned(),
        lookahead_ms,
        reads_phones,
        pooled: figures(&pooled),
        best_lag_median_ms: median(&lags),
        clips: reports,
    })
}

/// Creates `out` and writes `value` as `STEM.json` and `markdown` as `STEM.md` into it.
pub(crate) fn write_json_and_markdown(
    out: &Path,
    stem: &str,
    value: &impl Serialize,
    markdown: &str,
) -> Result<(), Error> {
    let io = |path: &Path| {
        let path = path.to_owned();
        move |source| Error::Io { path, source }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
    let json = out.join(format!("{stem}.json"));
    let text = serde_json::to_string_pretty(value).map_err(|e| Error::Output {
        path: json.clone(),
        message: e.to_string(),
    })?;
    std::fs::write(&json, text).map_err(io(&json))?;
    let md = out.join(format!("{stem}.md"));
    std::fs::write(&md, markdown).map_err(io(&md))
}

/// `eval-speech`: finds the clips in `dirs`, evaluates `model_path` on them and writes
/// `report.json`, `report.md` and `openness.png` into `out`.
pub fn run(
    model_path: &Path,
    dirs: &[PathBuf],
    out: &Path,
    progress: bool,
) -> Result<Report, Error> {
    let bytes = crate::convert::runtime::read_model(model_path)?;
    let mut clips = Vec::new();
    for d in dirs {
        clips.extend(clips_in(d)?);
    }
    if clips.is_empty() {
        return Err(Error::Output {
            path: dirs.first().cloned().unwrap_or_default(),
            message: "no clips: each needs NAME.wav and an alignment NAME.phones.tsv, NAME.tsv, \
                      NAME.TextGrid or NAME.lab beside it"
                .into(),
        });
    }
    let report = evaluate(&bytes, model_path, &clips, progress)?;
    write_json_and_markdown(out, "report", &report, &report.markdown())?;
    let tracks: Vec<crate::animate::plot::OpennessTrack<'_>> = report
        .clips
        .iter()
        .map(|c| crate::animate::plot::OpennessTrack {
            name: &c.name,
            times: &c.track.0,
            open: &c.track.1,
            segments: &c.segments,
        })
        .collect();
    let png = out.join("openness.png");
    crate::animate::plot::openness_tracks(
        &tracks,
        CLOSED,
        &format!(
            "{}: openness on real speech (red p/b/m, green open vowels, grey pauses)",
            report.model
        ),
        &png,
    )
    .map_err(|e| Error::Output {
        path: e.path,
        message: e.message,
    })?;
    Ok(report)
}

/// The inner-lip gap of a frame, signed (negative when the lower lip is above the upper).
pub fn signed_gap(f: &AnimatedFrame) -> f64 {
    let ([x0, y0], [x1, y1]) = (f.landmarks[GAP_POINTS.0], f.landmarks[GAP_POINTS.1]);
    let d = f64::from(x1 - x0).hypot(f64::from(y1 - y0));
    if y1 >= y0 { d } else { -d }
}

const _: () = assert!(GAP_POINTS.1 < LANDMARK_COUNT);

impl Report {
    /// The pooled and per-clip figures as Markdown tables.
    pub fn markdown(&self) -> String {
        use std::fmt::Write as _;
        let cell = |f: &Figure| match (f.value, f.ci) {
            (Some(v), Some([lo, hi])) => format!("{v:.2} [{lo:.2}, {hi:.2}]"),
            (Some(v), None) => format!("{v:.2}"),
            _ => "–".to_owned(),
        };
        let seconds: f64 = self.clips.iter().map(|c| c.seconds).sum();
        let mut t = format!(
            "{} on {} clips, {seconds:.1} s of real speech (lookahead {:.1} ms{}):\n\n",
            self.model,
            self.clips.len(),
            self.lookahead_ms,
            if self.reads_phones {
                ", given the reference phones"
            } else {
                ", audio only"
            }
        );
        t.push_str("| clip | s | p/b/m closed | pauses closed | viseme class agreement | AUC open vowel > p/b/m | best lag ms |\n");
        t.push_str("|---|---|---|---|---|---|---|\n");
        let row = |t: &mut String, name: &str, s: f64, f: &Figures, lag: String| {
            let _ = writeln!(
                t,
                "| {name} | {s:.1} | {} (n={}) | {} (n={}) | {} (n={}) | {} | {lag} |",
                cell(&f.pbm_closed),
                f.pbm_closed.n,
                cell(&f.pauses_closed),
                f.pauses_closed.n,
                cell(&f.class_agreement),
                f.class_agreement.n,
                cell(&f.auc)
            );
        };
        for c in &self.clips {
            let lag = c
                .best_lag
                .map_or("–".into(), |(l, r)| format!("{l:+} ({r:.2})"));
            row(&mut t, &c.name, c.seconds, &c.figures, lag);
        }
        let lag = self
            .best_lag_median_ms
            .map_or("–".into(), |l| format!("{l:+.0} (median)"));
        row(&mut t, "**pooled**", seconds, &self.pooled, lag);
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(start: f64, end: f64, p: &str) -> PhoneSegment {
        PhoneSegment {
            start,
            end,
            phone: Phone::parse(p).unwrap(),
        }
    }

    #[test]
    fn openness_is_the_gap_over_its_95th_percentile() {
        // 100 frames at 25 fps: gaps 0..99 px; the 100 Hz grid over 4 s has 400 points, 4 per
        // frame, so its 95th percentile (index round(0.95·399) = 379) is frame 94's gap.
        let times: Vec<f64> = (0..100).map(|i| (i as f64 + 0.5) / 25.0).collect();
        let gaps: Vec<f64> = (0..100).map(f64::from).collect();
        let o = openness(&times, &gaps, 4.0);
        assert_eq!(o[47], 47.0 / 94.0);
        assert_eq!(o[99], 1.0);
        let neg = openness(&times, &vec![-1.0; 100], 4.0);
        assert!(neg.iter().all(|&v| v == 0.0));
    }

    #[test]
    fn no_frames_give_no_samples_and_no_figures() {
        let segs = [seg(0.0, 0.2, "m")];
        assert!(openness(&[], &[], 1.0).is_empty());
        assert_eq!(sample(&[], &[], None, &segs), Samples::default());
        assert_eq!(best_lag(&[], &[], &segs), None);
        let f = figures(&Samples::default());
        assert_eq!(
            (f.pbm_closed.value, f.auc.value, f.open_median),
            (None, None, None)
        );
    }

    #[test]
    fn segments_sample_the_frame_at_their_midpoint() {
        let times: Vec<f64> = (0..10).map(|i| (i as f64 + 0.5) / 10.0).collect();
        let open = [0.0, 0.1, 0.9, 1.0, 0.3, 0.15, 0.8, 0.05, 0.0, 0.0];
        let classes: Vec<Option<Class>> = open
            .iter()
            .map(|&v| Some(if v > 0.5 { Class::Open } else { Class::Closed }))
            .collect();
        let segs = [
            seg(0.0, 0.2, "sil"), // mid 0.1 -> frame 1 (0.1)
            seg(0.2, 0.4, "aa"),  // mid 0.3 -> frame 3 (1.0)
            seg(0.4, 0.6, "m"),   // mid 0.5 -> frame 5 (0.15)
            seg(0.6, 0.7, "ae"),  // mid 0.65 -> frame 6 (0.8)
            seg(0.7, 0.8, "b"),   // mid 0.75 -> frame 7 (0.05)
            seg(0.8, 0.9, "sp"),  // 100 ms: not a pause
            seg(0.9, 1.0, "t"),
        ];
        let s = sample(&times, &open, Some(&classes), &segs);
        assert_eq!(s.bilabial, [0.15, 0.05]);
        assert_eq!(s.open, [1.0, 0.8]);
        assert_eq!(s.pauses, [0.1]);
        assert_eq!(s.classes.len(), 4);
        let f = figures(&s);
        assert_eq!(f.pbm_closed.value, Some(1.0));
        assert_eq!(f.pauses_closed.value, Some(1.0));
        assert_eq!(f.auc.value, Some(1.0));
        assert_eq!(f.class_agreement.value, Some(1.0));
        assert_eq!(f.open_median, Some(0.9));
    }

    #[test]
    fn auc_counts_ties_half_and_intervals_hold_the_value() {
        assert_eq!(auc(&[1.0, 0.5], &[0.5, 0.0]), Some(0.875));
        assert_eq!(auc(&[], &[0.1]), None);
        let s = Samples {
            bilabial: (0..40).map(|i| f64::from(i) / 100.0).collect(),
            open: (0..40).map(|i| 0.3 + f64::from(i) / 60.0).collect(),
            ..Samples::default()
        };
        let f = figures(&s);
        let v = f.pbm_closed.value.unwrap();
        assert_eq!(v, 21.0 / 40.0);
        let [lo, hi] = f.pbm_closed.ci.unwrap();
        assert!(lo < v && v < hi && hi - lo < 0.4, "{lo} {v} {hi}");
        assert_eq!(figures(&s), f, "seeded");
        assert_eq!(f.pauses_closed.value, None);
    }

    #[test]
    fn the_best_lag_finds_a_delayed_track() {
        // Open vowels and bilabials alternate every 0.2 s; the track opens only briefly, 60 ms
        // after each vowel's midpoint, so one lag alone lines them up.
        let segs: Vec<PhoneSegment> = (0..20)
            .map(|i| {
                let t = f64::from(i) * 0.2;
                seg(t, t + 0.2, if i % 2 == 0 { "aa" } else { "m" })
            })
            .collect();
        let times: Vec<f64> = (0..400).map(|i| (f64::from(i) + 0.5) / 100.0).collect();
        let open: Vec<f64> = times
            .iter()
            .map(|&t| {
                let phase = (t - 0.06).rem_euclid(0.4);
                if (phase - 0.1).abs() < 0.012 {
                    1.0
                } else {
                    0.0
                }
            })
            .collect();
        let (lag, r) = best_lag(&times, &open, &segs).unwrap();
        assert_eq!(lag, 60);
        assert!(r > 0.99);
    }
}
