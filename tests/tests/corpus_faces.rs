//! `corpus faces`: real recordings (the bundled clips) with articulatory faces, imported as a
//! GRID-layout corpus.

use speechface::landmarks::{INNER_LIP_BOTTOM, INNER_LIP_TOP};
use speechface_host::data::corpus::Manifest;
use speechface_host::data::corpus::import::{Format, ImportOptions, import};
use speechface_host::data::synth::Rest;
use speechface_host::data::synth::recordings::faces_for_recordings;
use speechface_host::io::labels;
use speechface_tests::data;
use speechface_tests::fixtures::tempdir;

#[test]
fn recordings_get_faces_that_follow_their_phones_and_import() {
    let raw = tempdir("faces-raw");
    let r = faces_for_recordings(&[data("realspeech")], &raw, 1, Rest::Relaxed).unwrap();
    assert_eq!(r.utterances, 14);
    assert_eq!(
        r.speakers.len(),
        1,
        "one folder, no speakers.tsv: one speaker"
    );
    assert!((r.seconds - 73.9).abs() < 0.1, "{}", r.seconds);
    // A second folder comes after the speakers already there.
    let again = faces_for_recordings(&[data("realspeech")], &raw, 1, Rest::Relaxed).unwrap();
    assert_eq!(again.speakers.keys().collect::<Vec<_>>(), ["s2"]);

    let corpus = tempdir("faces-corpus");
    let m = import(
        &raw,
        Format::Grid,
        &ImportOptions::new(Format::Grid),
        &corpus,
    )
    .unwrap();
    assert_eq!(m.report.utterances, 28);
    let manifest = Manifest::read(&corpus).unwrap();
    // The faces close the lips at p/b/m and open them at open vowels.
    let (mut closed, mut open) = (Vec::new(), Vec::new());
    for i in 0..manifest.utterances.len() {
        let u = manifest.load(&corpus, i).unwrap();
        for s in &u.phones {
            let f = ((0.5 * (s.start + s.end)) * 25.0) as usize;
            let Some(Some(lm)) = u.landmarks.get(f) else {
                continue;
            };
            let gap = lm[INNER_LIP_BOTTOM][1] - lm[INNER_LIP_TOP][1];
            match s.phone.name() {
                "p" | "b" | "m" => closed.push(gap),
                "aa" | "ae" | "ah" | "ao" | "aw" | "ay" => open.push(gap),
                _ => {}
            }
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(closed.len() >= 100 && open.len() >= 200);
    assert!(
        mean(&closed) < 0.15 * mean(&open),
        "{} vs {}",
        mean(&closed),
        mean(&open)
    );
    // The phones are the recordings' own.
    let first = manifest.load(&corpus, 0).unwrap();
    let name = first.entry.id.split_once('_').unwrap().1.to_owned();
    let src = labels::read_any(&data(&format!("realspeech/{name}.phones.tsv"))).unwrap();
    assert_eq!(first.phones.len(), src.len());
}
