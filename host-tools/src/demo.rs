//! `speechface demo`: the main job on a bundled real clip.
//!
//! No face model is shipped yet (it arrives with the shipped default model), so the demo runs the
//! part that exists, the MFSC front-end, on CMU ARCTIC a0009 and shows it as a terminal picture.

use std::path::Path;

use speechface::mfsc::MfscConfig;
use speechface_host::{Error, features, wav};

/// CMU ARCTIC a0009 (speaker slt, 16 kHz): "He turned sharply, and faced Gregson across the table."
const CLIP: &[u8] = include_bytes!("../../tests/data/arctic_a0009.wav");
const CLIP_NAME: &str = "arctic_a0009.wav";

pub fn run(out: &Path) -> Result<(), Error> {
    let io = |path: &Path| {
        let path = path.to_owned();
        move |source| Error::Io { path, source }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
    let clip = out.join(CLIP_NAME);
    std::fs::write(&clip, CLIP).map_err(io(&clip))?;
    let audio = wav::read(&clip)?;
    let config = MfscConfig::grid(audio.sample_rate);
    let feats = features::compute(&audio, &config)?;
    let csv = out.join("mfsc.csv");
    feats.write_csv(&csv)?;

    println!("speechface demo: \"He turned sharply, and faced Gregson across the table.\"");
    println!(
        "(CMU ARCTIC a0009, {:.2} s at {} Hz)\n",
        audio.seconds(),
        audio.sample_rate
    );
    println!("{}", picture(&feats, 72));
    println!(
        "MFSC: {} audio frames x {} bands (4 per video frame at 25 fps)",
        feats.frames(),
        feats.bands
    );
    println!("  features: {}", csv.display());
    println!("  audio:    {}", clip.display());
    println!();
    println!("No face model is shipped yet: landmark animation arrives with the default model.");
    println!(
        "This demo runs the audio front-end that model will use, the same code as on the device."
    );
    Ok(())
}

/// A coarse log-mel spectrogram, low bands at the bottom, time left to right.
fn picture(feats: &features::Features, width: usize) -> String {
    const SHADES: &[u8] = b" .:-=+*#%@";
    const ROWS: usize = 10;
    let frames = feats.frames();
    let cols = width.min(frames).max(1);
    // Shade from the 20th percentile (room noise) to the loudest value.
    let mut sorted = feats.data.clone();
    sorted.sort_by(f32::total_cmp);
    let lo = sorted.get(sorted.len() / 5).copied().unwrap_or(0.0);
    let hi = sorted.last().copied().unwrap_or(0.0);
    let span = (hi - lo).max(1e-6);
    let mut text = String::new();
    for row in (0..ROWS).rev() {
        let bands = (row * feats.bands / ROWS)..((row + 1) * feats.bands / ROWS);
        for c in 0..cols {
            let frames_here =
                (c * frames / cols)..((c + 1) * frames / cols).max(c * frames / cols + 1);
            let mut sum = 0.0;
            let mut n = 0;
            for j in frames_here {
                for b in bands.clone() {
                    sum += feats.frame(j)[b];
                    n += 1;
                }
            }
            let level = ((sum / n as f32 - lo) / span * (SHADES.len() - 1) as f32)
                .round()
                .max(0.0) as usize;
            text.push(SHADES[level.min(SHADES.len() - 1)] as char);
        }
        text.push('\n');
    }
    text.push_str(&"-".repeat(cols));
    text
}
