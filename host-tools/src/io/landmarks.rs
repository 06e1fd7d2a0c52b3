//! Landmark tracks: reading them from the CSV files face trackers write, keeping the 36
//! lower-face points ([`speechface::landmarks`]), and mending frames where no face was found.

use std::ops::Range;
use std::path::{Path, PathBuf};

use speechface::landmarks::{FROM_DLIB68, LANDMARK_COUNT};

/// One frame's 36 landmarks, `(x, y)` in pixels.
pub type Shape = [[f64; 2]; LANDMARK_COUNT];

/// An error in a landmark file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}:{line}: {message}", path.display())]
pub struct LandmarkError {
    /// The file.
    pub path: PathBuf,
    /// 1-based line (0: the whole file).
    pub line: usize,
    /// What was wrong, and the fix.
    pub message: String,
}

/// The column layouts the reader understands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// dlib/iBUG 68 points, columns `x0,y0,…,x67,y67` (other columns, e.g. `frame`, ignored).
    Dlib68,
    /// OpenFace 2.0 `FeatureExtraction` output: `x_0…x_67`, `y_0…y_67`; rows with `success` 0
    /// count as missing.
    OpenFace,
    /// This project's 36 points, columns `x0,y0,…,x35,y35`.
    Points36,
}

/// A landmark track: one entry per video frame, `None` where no face was found.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// The layout the file was in.
    pub layout: Layout,
    /// Frames.
    pub frames: Vec<Option<Shape>>,
}

/// Reads a landmark CSV (with a header row) in any of the [`Layout`]s; empty cells mark frames
/// where the detector found no face.
pub fn read_csv(path: &Path) -> Result<Track, LandmarkError> {
    let text = std::fs::read_to_string(path).map_err(|e| LandmarkError {
        path: path.to_owned(),
        line: 0,
        message: format!("cannot read: {e}"),
    })?;
    parse_csv(&text, path)
}

/// Parses landmark CSV text (as [`read_csv`]); `path` names it in errors.
pub fn parse_csv(text: &str, path: &Path) -> Result<Track, LandmarkError> {
    let err = |line: usize, message: String| LandmarkError {
        path: path.to_owned(),
        line,
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(err(0, "empty file".into()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |name: &str| names.iter().position(|n| *n == name);
    let pick = |xf: &dyn Fn(usize) -> String, yf: &dyn Fn(usize) -> String, source: &[usize]| {
        source
            .iter()
            .map(|&i| Some((col(&xf(i))?, col(&yf(i))?)))
            .collect::<Option<Vec<(usize, usize)>>>()
    };
    let (layout, columns) = if col("x_0").is_some() {
        let c = pick(&|i| format!("x_{i}"), &|i| format!("y_{i}"), &FROM_DLIB68);
        (Layout::OpenFace, c)
    } else if col("x67").is_some() {
        (
            Layout::Dlib68,
            pick(&|i| format!("x{i}"), &|i| format!("y{i}"), &FROM_DLIB68),
        )
    } else if col("x35").is_some() && col("x36").is_none() {
        let all: Vec<usize> = (0..LANDMARK_COUNT).collect();
        (
            Layout::Points36,
            pick(&|i| format!("x{i}"), &|i| format!("y{i}"), &all),
        )
    } else {
        return Err(err(
            1,
            "unknown header: expected x0,y0,…,x67,y67 (dlib 68 points), x_0…x_67,y_0…y_67 \
             (OpenFace 2.0) or x0,y0,…,x35,y35 (36 points)"
                .into(),
        ));
    };
    let columns = columns.ok_or_else(|| {
        err(
            1,
            "header lacks some of the landmark columns it needs".into(),
        )
    })?;
    let success = if layout == Layout::OpenFace {
        col("success")
    } else {
        None
    };
    let mut frames = Vec::new();
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if success
            .and_then(|c| cells.get(c))
            .is_some_and(|s| s.parse::<f64>().ok() == Some(0.0))
        {
            frames.push(None);
            continue;
        }
        let mut shape = [[0.0; 2]; LANDMARK_COUNT];
        let mut missing = false;
        for (p, &(cx, cy)) in columns.iter().enumerate() {
            for (k, c) in [cx, cy].into_iter().enumerate() {
                match cells.get(c).copied().unwrap_or("") {
                    "" => missing = true,
                    v => match v.parse::<f64>() {
                        Ok(v) if v.is_finite() => shape[p][k] = v,
                        _ => {
                            return Err(err(
                                i + 1,
                                format!("column {} is {v:?}, not a number", c + 1),
                            ));
                        }
                    },
                }
            }
        }
        frames.push(if missing { None } else { Some(shape) });
    }
    Ok(Track { layout, frames })
}

/// Writes a 36-point track (`x0,y0,…,x35,y35`, empty cells for missing frames).
pub fn write_csv(path: &Path, frames: &[Option<Shape>]) -> std::io::Result<()> {
    use std::fmt::Write as _;
    let mut text = String::new();
    let header: Vec<String> = (0..LANDMARK_COUNT).map(|i| format!("x{i},y{i}")).collect();
    text.push_str(&header.join(","));
    text.push('\n');
    for f in frames {
        match f {
            Some(s) => {
                for (i, [x, y]) in s.iter().enumerate() {
                    if i > 0 {
                        text.push(',');
                    }
                    let _ = write!(text, "{x:.3},{y:.3}");
                }
            }
            None => text.push_str(&",".repeat(2 * LANDMARK_COUNT - 1)),
        }
        text.push('\n');
    }
    std::fs::write(path, text)
}

/// What gap mending did to a track.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct GapReport {
    /// Frames with no face in the file.
    pub missing: usize,
    /// Of those, frames filled by linear interpolation (gaps of at most `max_gap` frames).
    pub interpolated: usize,
    /// Frames left out: longer gaps, gaps at the ends, and pieces too short to keep.
    pub dropped: usize,
    /// Pieces the track was split into.
    pub pieces: usize,
}

impl GapReport {
    /// Adds another report's counts.
    pub fn add(&mut self, other: &GapReport) {
        self.missing += other.missing;
        self.interpolated += other.interpolated;
        self.dropped += other.dropped;
        self.pieces += other.pieces;
    }
}

/// Fills gaps of at most `max_gap` missing frames between two present ones by linear
/// interpolation; longer gaps split the track. Returns the pieces (ranges of present frames,
/// each at least `min_piece` long) and what was done. Frames outside every piece are set to
/// `None`.
pub fn mend_gaps(
    frames: &mut [Option<Shape>],
    max_gap: usize,
    min_piece: usize,
) -> (Vec<Range<usize>>, GapReport) {
    let mut report = GapReport {
        missing: frames.iter().filter(|f| f.is_none()).count(),
        ..Default::default()
    };
    for gap in runs(frames, false) {
        let (start, end) = (gap.start, gap.end);
        let len = end - start;
        if start == 0 || end == frames.len() || len > max_gap {
            continue;
        }
        let (Some(a), Some(b)) = (frames[start - 1], frames[end]) else {
            continue;
        };
        for (k, f) in frames[gap].iter_mut().enumerate() {
            let t = (k + 1) as f64 / (len + 1) as f64;
            let mut s = a;
            for (p, q) in s.iter_mut().zip(&b) {
                p[0] += t * (q[0] - p[0]);
                p[1] += t * (q[1] - p[1]);
            }
            *f = Some(s);
        }
        report.interpolated += len;
    }
    let mut pieces = Vec::new();
    for piece in runs(frames, true) {
        if piece.len() >= min_piece.max(1) {
            pieces.push(piece);
        } else {
            frames[piece].iter_mut().for_each(|f| *f = None);
        }
    }
    report.dropped = frames.iter().filter(|f| f.is_none()).count();
    report.pieces = pieces.len();
    (pieces, report)
}

/// The maximal runs of frames that are present (`present`) or missing (`!present`).
fn runs(frames: &[Option<Shape>], present: bool) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, f) in frames.iter().enumerate() {
        match (f.is_some() == present, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push(s..i);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push(s..frames.len());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape(v: f64) -> Shape {
        [[v, -v]; LANDMARK_COUNT]
    }

    #[test]
    fn short_gaps_are_interpolated_long_ones_split() {
        let mut f = vec![
            Some(shape(0.0)),
            None,
            None,
            Some(shape(3.0)),
            None,
            None,
            None,
            None,
            Some(shape(9.0)),
            Some(shape(9.0)),
            None,
        ];
        let (pieces, r) = mend_gaps(&mut f, 3, 2);
        assert_eq!(f[1].unwrap()[0], [1.0, -1.0]);
        assert_eq!(f[2].unwrap()[7], [2.0, -2.0]);
        assert_eq!(pieces, [0..4, 8..10]);
        assert_eq!(
            r,
            GapReport {
                missing: 7,
                interpolated: 2,
                dropped: 5,
                pieces: 2
            }
        );
        // A piece shorter than min_piece is dropped.
        let mut f = vec![
            Some(shape(0.0)),
            None,
            None,
            None,
            None,
            Some(shape(1.0)),
            Some(shape(1.0)),
            Some(shape(1.0)),
        ];
        let (pieces, r) = mend_gaps(&mut f, 2, 2);
        assert_eq!(pieces, vec![Range { start: 5, end: 8 }]);
        assert_eq!(r.dropped, 5);
        assert!(f[0].is_none());
    }

    use crate::test_files::tmp_file as tmp;

    #[test]
    fn dlib_openface_and_36_point_files() {
        let dlib_header: Vec<String> = (0..68).map(|i| format!("x{i},y{i}")).collect();
        let row: Vec<String> = (0..68).map(|i| format!("{}.5,{}", i, 100 + i)).collect();
        let text = format!(
            "frame,{}\n0,{}\n1,{}\n",
            dlib_header.join(","),
            row.join(","),
            ",".repeat(135)
        );
        let t = read_csv(&tmp("d.csv", &text)).unwrap();
        assert_eq!(t.layout, Layout::Dlib68);
        assert_eq!(t.frames.len(), 2);
        let s = t.frames[0].unwrap();
        assert_eq!(s[30], [62.5, 162.0]);
        assert_eq!(s[0], [3.5, 103.0]);
        assert!(t.frames[1].is_none());

        let xs: Vec<String> = (0..68).map(|i| format!(" x_{i}")).collect();
        let ys: Vec<String> = (0..68).map(|i| format!(" y_{i}")).collect();
        let vx: Vec<String> = (0..68).map(|i| format!("{i}")).collect();
        let vy: Vec<String> = (0..68).map(|i| format!("{}", 2 * i)).collect();
        let text = format!(
            "frame, face_id, timestamp, confidence, success,{},{}\n1, 0, 0.0, 0.98, 1,{},{}\n2, 0, 0.04, 0.1, 0,{},{}\n",
            xs.join(","),
            ys.join(","),
            vx.join(","),
            vy.join(","),
            vx.join(","),
            vy.join(",")
        );
        let t = read_csv(&tmp("o.csv", &text)).unwrap();
        assert_eq!(t.layout, Layout::OpenFace);
        assert_eq!(t.frames[0].unwrap()[34], [66.0, 132.0]);
        assert!(t.frames[1].is_none(), "success = 0");

        let p = tmp("w.csv", "");
        let frames = vec![Some(shape(1.25)), None];
        write_csv(&p, &frames).unwrap();
        let t = read_csv(&p).unwrap();
        assert_eq!(t.layout, Layout::Points36);
        assert_eq!(t.frames, frames);
    }

    #[test]
    fn bad_files_are_refused_naming_the_line() {
        let e = read_csv(&tmp("h.csv", "a,b,c\n1,2,3\n")).unwrap_err();
        assert!(e.message.contains("unknown header"), "{e}");
        let header: Vec<String> = (0..36).map(|i| format!("x{i},y{i}")).collect();
        let mut row = vec!["1".to_string(); 72];
        row[5] = "abc".into();
        let e = read_csv(&tmp(
            "n.csv",
            &format!("{}\n{}\n", header.join(","), row.join(",")),
        ))
        .unwrap_err();
        assert_eq!(e.line, 2);
        assert!(e.to_string().contains("n.csv:2"));
    }
}
