//! Drawing an animation: the lower face as outlines, one picture per video frame, written as an
//! animated GIF (always) and an MP4 with the audio (where `ffmpeg` is installed).
//!
//! Frames are drawn with `plotters` into an RGB buffer. The GIF uses one fixed palette, the
//! 4 × 4 × 4 RGB cube, so encoding needs no colour search and the drawing colours are exact;
//! frame delays are whole centiseconds, accumulated so the animation keeps the audio's clock
//! (frame rates above 50 fps are halved, or more, since players slow down delays under 2 cs).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use plotters::prelude::*;
use speechface::landmarks::{INNER_LIPS, JAW, NOSE, OUTER_LIPS};
use speechface::mfsc::VideoClock;

use crate::Error;

/// What one drawn frame shows.
#[derive(Debug, Clone)]
pub struct Picture<'a> {
    /// Landmarks in the output frame.
    pub landmarks: &'a [[f32; 2]],
    /// Caption: time, phone, viseme.
    pub caption: String,
}

/// Picture geometry: the output frame (`frame` px) scaled to `width` px, with a caption bar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Canvas {
    /// Size of the landmarks' frame (px).
    pub frame: (f32, f32),
    /// Picture width (even).
    pub width: u32,
    /// Picture height (even), the caption bar included.
    pub height: u32,
}

const CAPTION_PX: u32 = 36;
const BACKGROUND: RGBColor = RGBColor(255, 255, 255);
const FACE: RGBColor = RGBColor(85, 85, 85);
const LIPS: RGBColor = RGBColor(170, 0, 0);
const INNER: RGBColor = RGBColor(255, 0, 85);
const TEXT: RGBColor = RGBColor(0, 0, 0);

impl Canvas {
    /// A canvas `width` px wide for landmarks in a `frame` (px).
    pub fn new(frame: (f32, f32), width: u32) -> Canvas {
        let even = |v: u32| (v + 1) & !1;
        let width = even(width.max(64));
        let h = (width as f32 * frame.1 / frame.0.max(1.0)).round() as u32;
        Canvas {
            frame,
            width,
            height: even(h.max(32)) + CAPTION_PX,
        }
    }

    /// Bytes of one RGB picture.
    pub fn rgb_len(&self) -> usize {
        self.width as usize * self.height as usize * 3
    }

    /// Draws `p` into `rgb` (`rgb_len` bytes).
    pub fn draw(&self, p: &Picture<'_>, rgb: &mut [u8]) -> Result<(), String> {
        crate::animate::plot::fonts();
        let root = BitMapBackend::with_buffer(rgb, (self.width, self.height)).into_drawing_area();
        root.fill(&BACKGROUND).map_err(|e| e.to_string())?;
        let s = self.width as f32 / self.frame.0.max(1.0);
        let pt = |i: usize| {
            let q = p.landmarks.get(i).copied().unwrap_or([0.0; 2]);
            let c = |v: f32| if v.is_finite() { v } else { 0.0 };
            ((c(q[0]) * s).round() as i32, (c(q[1]) * s).round() as i32)
        };
        let line = |r: std::ops::Range<usize>, closed: bool| {
            let mut v: Vec<_> = r.clone().map(pt).collect();
            if closed {
                v.push(pt(r.start));
            }
            v
        };
        let stroke = (self.width / 160).max(1);
        for (points, color) in [
            (line(JAW, false), FACE),
            (line(NOSE, false), FACE),
            (line(OUTER_LIPS, true), LIPS),
            (line(INNER_LIPS, true), INNER),
        ] {
            root.draw(&PathElement::new(points, color.stroke_width(stroke)))
                .map_err(|e| e.to_string())?;
        }
        let y = (self.height - CAPTION_PX) as i32;
        root.draw(&Rectangle::new(
            [(0, y), (self.width as i32, self.height as i32)],
            RGBColor(255, 255, 170).filled(),
        ))
        .map_err(|e| e.to_string())?;
        root.draw(&Text::new(
            p.caption.clone(),
            (8, y + 8),
            ("sans-serif", 18).into_font().color(&TEXT),
        ))
        .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())
    }
}

/// Index of the nearest colour of the 4 × 4 × 4 cube palette.
fn cube_index(r: u8, g: u8, b: u8) -> u8 {
    let q = |v: u8| ((u16::from(v) * 3 + 127) / 255) as u8;
    q(r) * 16 + q(g) * 4 + q(b)
}

fn cube_palette() -> Vec<u8> {
    let mut p = Vec::with_capacity(64 * 3);
    for i in 0..64u8 {
        for c in [i / 16, (i / 4) % 4, i % 4] {
            p.push(c * 85);
        }
    }
    p
}

/// The frame rate of `clock` as ffmpeg reads a rate, exactly: `R / (r·H)` in lowest terms,
/// `25` at 16 kHz and 25 fps, `8000/133` at 16 kHz and 60 fps (60.150… frames a second: the
/// video keeps time with its audio track, where a nominal `60` would fall 9 s behind in an hour).
pub fn frame_rate_arg(clock: &VideoClock) -> String {
    let (mut a, mut b) = (clock.sample_rate, clock.frame_samples.max(1));
    let (n, d) = (a, b);
    while b != 0 {
        (a, b) = (b, a % b);
    }
    match (n / a, d / a) {
        (n, 1) => format!("{n}"),
        (n, d) => format!("{n}/{d}"),
    }
}

/// A frame rate for people: whole rates as they are (`25`), others to three decimals
/// (`60.150`).
pub fn rate_text(fps: f64) -> String {
    if fps.fract() == 0.0 {
        format!("{fps}")
    } else {
        format!("{fps:.3}")
    }
}

/// Every `step`-th frame goes into the GIF, so that delays stay at 2 cs or more.
pub fn gif_step(fps: f64) -> usize {
    (fps / 50.0).ceil().max(1.0) as usize
}

/// Frames in a GIF of `frames` video frames at `fps`.
pub fn gif_frames(frames: usize, fps: f64) -> usize {
    frames.div_ceil(gif_step(fps))
}

/// An [`Error::Output`] about `path`.
fn output_error(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |message| Error::Output {
        path: path.to_owned(),
        message,
    }
}

/// An animated GIF written a video frame at a time, as frames come (every
/// [`gif_step`]-th is drawn): memory does not grow with the animation.
pub struct GifStream {
    enc: gif::Encoder<std::io::BufWriter<std::fs::File>>,
    path: std::path::PathBuf,
    size: (u16, u16),
    fps: f64,
    step: usize,
    rgb: Vec<u8>,
    indices: Vec<u8>,
    /// The drawn frame waiting for its delay (known once the next one or the end comes).
    pending: Option<usize>,
}

impl GifStream {
    /// Creates `path` for pictures of `canvas` at `fps`.
    pub fn create(path: &Path, canvas: &Canvas, fps: f64) -> Result<GifStream, Error> {
        let fail = output_error(path);
        let file = std::fs::File::create(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        let size = (
            u16::try_from(canvas.width).map_err(|_| fail("picture too wide for a GIF".into()))?,
            u16::try_from(canvas.height).map_err(|_| fail("picture too tall for a GIF".into()))?,
        );
        let mut enc = gif::Encoder::new(
            std::io::BufWriter::new(file),
            size.0,
            size.1,
            &cube_palette(),
        )
        .map_err(|e| fail(e.to_string()))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| fail(e.to_string()))?;
        Ok(GifStream {
            enc,
            path: path.to_owned(),
            size,
            fps,
            step: gif_step(fps),
            rgb: vec![0u8; canvas.rgb_len()],
            indices: vec![0u8; canvas.width as usize * canvas.height as usize],
            pending: None,
        })
    }

    /// Video frame `i` (in order): drawn by `draw` if the GIF keeps it; returns whether it did.
    pub fn push(
        &mut self,
        i: usize,
        draw: impl FnOnce(&mut [u8]) -> Result<(), String>,
    ) -> Result<bool, Error> {
        if !i.is_multiple_of(self.step) {
            return Ok(false);
        }
        self.flush(i)?;
        draw(&mut self.rgb).map_err(output_error(&self.path))?;
        for (ix, px) in self.indices.iter_mut().zip(self.rgb.chunks_exact(3)) {
            *ix = cube_index(px[0], px[1], px[2]);
        }
        self.pending = Some(i);
        Ok(true)
    }

    /// Writes the waiting frame, shown until video frame `next`.
    fn flush(&mut self, next: usize) -> Result<(), Error> {
        let Some(i) = self.pending.take() else {
            return Ok(());
        };
        // Delays from the frame clock, in whole centiseconds, so the GIF keeps time.
        let cs = |i: usize| (i as f64 * 100.0 / self.fps).round() as u64;
        let frame = gif::Frame {
            width: self.size.0,
            height: self.size.1,
            delay: (cs(next) - cs(i)).clamp(1, u64::from(u16::MAX)) as u16,
            buffer: std::borrow::Cow::Borrowed(&self.indices),
            ..gif::Frame::default()
        };
        self.enc
            .write_frame(&frame)
            .map_err(|e| output_error(&self.path)(e.to_string()))
    }

    /// Ends the GIF after `frames` video frames.
    pub fn finish(mut self, frames: usize) -> Result<(), Error> {
        let next = self.pending.map_or(frames, |i| (i + self.step).min(frames));
        self.flush(next)
    }
}

/// The `ffmpeg` to use: `explicit`, or the first `ffmpeg` on `PATH`.
pub fn find_ffmpeg(explicit: Option<&Path>) -> Option<PathBuf> {
    if let Some(p) = explicit {
        return Some(p.to_owned());
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("ffmpeg"))
        .find(|p| p.is_file())
}

/// An MP4 written a video frame at a time through `ffmpeg`, as frames come.
pub struct Mp4Stream {
    child: std::process::Child,
    stdin: Option<std::process::ChildStdin>,
    ffmpeg: std::path::PathBuf,
    path: std::path::PathBuf,
    rgb: Vec<u8>,
    written: std::io::Result<()>,
}

impl Mp4Stream {
    /// Starts `ffmpeg` writing `path` from pictures of `canvas` at the rate of `clock` (exactly:
    /// [`frame_rate_arg`]) and the audio file.
    pub fn spawn(
        ffmpeg: &Path,
        path: &Path,
        audio: &Path,
        canvas: &Canvas,
        clock: &VideoClock,
    ) -> Result<Mp4Stream, Error> {
        let fail = output_error(path);
        let mut child = Command::new(ffmpeg)
            .args(["-hide_banner", "-loglevel", "error", "-y"])
            .args(["-f", "rawvideo", "-pix_fmt", "rgb24"])
            .arg("-video_size")
            .arg(format!("{}x{}", canvas.width, canvas.height))
            .arg("-framerate")
            .arg(frame_rate_arg(clock))
            .args(["-i", "-", "-i"])
            .arg(audio)
            .args([
                "-map",
                "0:v",
                "-map",
                "1:a",
                "-pix_fmt",
                "yuv420p",
                "-shortest",
            ])
            .arg(path)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| fail(format!("cannot run {}: {e}", ffmpeg.display())))?;
        Ok(Mp4Stream {
            stdin: child.stdin.take(),
            child,
            ffmpeg: ffmpeg.to_owned(),
            path: path.to_owned(),
            rgb: vec![0u8; canvas.rgb_len()],
            written: Ok(()),
        })
    }

    /// The next video frame, drawn by `draw`. A failed write is reported by [`Mp4Stream::finish`]
    /// with what ffmpeg said.
    pub fn push(
        &mut self,
        draw: impl FnOnce(&mut [u8]) -> Result<(), String>,
    ) -> Result<(), Error> {
        if self.written.is_err() {
            return Ok(());
        }
        draw(&mut self.rgb).map_err(output_error(&self.path))?;
        if let Some(stdin) = &mut self.stdin {
            self.written = stdin.write_all(&self.rgb);
        }
        Ok(())
    }

    /// Closes ffmpeg's input and waits for it.
    pub fn finish(mut self) -> Result<(), Error> {
        drop(self.stdin.take());
        let fail = output_error(&self.path);
        let out = self
            .child
            .wait_with_output()
            .map_err(|e| fail(format!("{}: {e}", self.ffmpeg.display())))?;
        if !out.status.success() || self.written.is_err() {
            let why = String::from_utf8_lossy(&out.stderr);
            return Err(fail(format!(
                "{} failed ({}): {}",
                self.ffmpeg.display(),
                out.status,
                why.trim()
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_palette_holds_the_drawing_colours_exactly() {
        let p = cube_palette();
        for c in [BACKGROUND, FACE, LIPS, INNER, TEXT] {
            let i = usize::from(cube_index(c.0, c.1, c.2));
            assert_eq!(&p[3 * i..3 * i + 3], &[c.0, c.1, c.2]);
        }
        // Blends go to the nearest level.
        assert_eq!(cube_index(40, 45, 130), cube_index(0, 85, 170));
    }

    #[test]
    fn gif_delays_keep_the_clock() {
        assert_eq!(gif_step(25.0), 1);
        assert_eq!(gif_step(50.0), 1);
        assert_eq!(gif_step(60.0), 2);
        assert_eq!(gif_frames(75, 25.0), 75);
        assert_eq!(gif_frames(75, 60.0), 38);
    }

    #[test]
    fn video_rates_are_the_audio_s_clock_exactly() {
        use speechface::mfsc::MfscConfig;
        let arg = |c: MfscConfig| frame_rate_arg(&c.clock().unwrap());
        assert_eq!(arg(MfscConfig::grid(16_000)), "25");
        assert_eq!(arg(MfscConfig::grid(44_100)), "25");
        assert_eq!(arg(MfscConfig::savee(48_000)), "60");
        assert_eq!(arg(MfscConfig::savee(16_000)), "8000/133");
        assert_eq!(arg(MfscConfig::savee(44_100)), "11025/184");
        assert_eq!(arg(MfscConfig::grid(22_050)), "11025/442");
        let clock = MfscConfig::savee(16_000).clock().unwrap();
        assert_eq!(rate_text(clock.rate()), "60.150");
        assert_eq!(rate_text(25.0), "25");
        // GIF delays over an hour at 16 kHz / 60 fps: frame i shows at its clock time, to the
        // centisecond (every second frame is kept: 2 of 16.625 ms).
        let i = clock.frame_at(3600.0) as usize;
        let cs = (i as f64 * 100.0 / clock.rate()).round();
        assert!((cs / 100.0 - clock.start(i as u64)).abs() <= 0.005);
        assert!((cs / 100.0 - 3600.0).abs() < clock.period());
    }

    #[test]
    fn a_drawn_frame_shows_the_outlines() {
        let canvas = Canvas::new((150.0, 150.0), 300);
        assert_eq!((canvas.width, canvas.height), (300, 336));
        // Jaw arc, nose line, outer and inner lip ellipses.
        let ring = |n: usize, rx: f32, ry: f32, cy: f32| {
            (0..n).map(move |i| {
                let a = i as f32 / n as f32 * std::f32::consts::TAU;
                [75.0 + rx * a.cos(), cy + ry * a.sin()]
            })
        };
        let pts: Vec<[f32; 2]> = (0..11)
            .map(|i| {
                let a = i as f32 / 10.0 * std::f32::consts::PI;
                [75.0 - 60.0 * a.cos(), 60.0 + 60.0 * a.sin()]
            })
            .chain((0..5).map(|i| [65.0 + 5.0 * i as f32, 40.0]))
            .chain(ring(12, 30.0, 15.0, 80.0))
            .chain(ring(8, 20.0, 6.0, 80.0))
            .collect();
        let mut rgb = vec![0u8; canvas.rgb_len()];
        canvas
            .draw(
                &Picture {
                    landmarks: &pts,
                    caption: "0.50 s  aa".into(),
                },
                &mut rgb,
            )
            .unwrap();
        // As the GIF shows them: pixels by palette entry.
        let count = |c: RGBColor| {
            rgb.chunks_exact(3)
                .filter(|p| cube_index(p[0], p[1], p[2]) == cube_index(c.0, c.1, c.2))
                .count()
        };
        let counts = (count(LIPS), count(INNER), count(FACE));
        assert!(
            counts.0 > 50 && counts.1 > 50 && counts.2 > 50,
            "{counts:?}"
        );
        assert!(count(BACKGROUND) > rgb.len() / 3 / 2);
    }
}
