//! Evaluation figures on known predictions give known values.

use speechface_host::data::prepare::Part;
use speechface_host::train::eval::{evaluate, truth_windows};
use speechface_tests::fixtures;

#[test]
fn perfect_and_offset_predictions_give_their_figures() {
    let grid = fixtures::prepared_grid("eval");
    let p = &grid.prepared;
    let k = p.pipeline.shape.k();

    let perfect = evaluate(p, Part::Val, |s| truth_windows(p, s));
    assert_eq!(perfect.frames, 60);
    assert!(perfect.pca_mse < 1e-9, "{}", perfect.pca_mse);
    // What remains is the shape model's truncation: small, not zero.
    assert!(
        perfect.shape_mse > 0.0 && perfect.shape_mse < 1.0,
        "{}",
        perfect.shape_mse
    );
    assert!((perfect.bilabial.predicted_gap - perfect.bilabial.true_gap).abs() < 1.0);
    assert!(perfect.bilabial.frames > 0);

    // Every parameter off by δ: PCA MSE δ²; shape MSE grows by δ²·k/36 (orthonormal basis,
    // truncation residual orthogonal to it).
    let delta = 0.5f32;
    let off = evaluate(p, Part::Val, |s| {
        truth_windows(p, s).iter().map(|x| x + delta).collect()
    });
    let d2 = f64::from(delta * delta);
    assert!((off.pca_mse - d2).abs() < 1e-6, "{}", off.pca_mse);
    let expect = perfect.shape_mse + d2 * k as f64 / 36.0;
    assert!(
        (off.shape_mse - expect).abs() < 1e-6 * expect.max(1.0),
        "{} vs {expect}",
        off.shape_mse
    );
    assert!(off.lip_max_error > perfect.lip_max_error);

    // Windows that disagree are averaged: a window centred on frame c predicting c + 1 too
    // high by 1 and the others exact moves each frame by 1/(number of windows covering it).
    let kv = p.pipeline.windows.output;
    let skew = evaluate(p, Part::Val, |s| {
        let mut w = truth_windows(p, s);
        for i in 0..s.len() {
            for j in 0..k {
                w[i * kv * k + (kv / 2 + 1) * k + j] += 1.0;
            }
        }
        w
    });
    // Interior frames: 5 windows cover each, one of them off by 1 → error 1/5 on each parameter.
    assert!(
        skew.pca_mse > 0.03 && skew.pca_mse < 0.06,
        "{}",
        skew.pca_mse
    );
}
