//! The Active Shape Model: Generalized Procrustes Analysis, then PCA keeping 98% of the variance.
//!
//! # Spaces
//! - *Aligned*: each shape translated to its centroid, scaled to unit centroid size (the root of
//!   the summed squared distances to the centroid) and rotated onto the mean; GPA iterates until
//!   the mean stops moving.
//! - *Shape space*: the aligned shapes scaled by one factor and shifted so that the mean shape's
//!   larger bounding-box side is 150 px and its box is centred in a 150 × 150 frame. Errors
//!   "per landmark" are squared Euclidean distances in this frame, as in the paper.
//! - *PCA space*: `b = Φᵀ (x − x̄)` with `x` in shape space (pixels) and `Φ` the orthonormal
//!   principal directions; so PCA parameters are in pixels too, and `x ≈ x̄ + Φ b`.

// Linear algebra reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::io::landmarks::Shape;
use speechface::landmarks::LANDMARK_COUNT;

/// Coordinates per shape (`x0, y0, x1, y1, …`).
pub const DIM: usize = 2 * LANDMARK_COUNT;

/// Side of the shape-space frame in pixels.
pub const FRAME_PX: f64 = 150.0;

/// A fitted shape model.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShapeModel {
    /// Mean shape in shape space, `x0, y0, …` (pixels in the 150 px frame).
    pub mean: Vec<f64>,
    /// Principal directions, `k` rows of `DIM` (orthonormal).
    pub basis: Vec<Vec<f64>>,
    /// Variance along each kept direction (px²), descending.
    pub variances: Vec<f64>,
    /// Total variance of the training shapes (px²), kept or not.
    pub total_variance: f64,
    /// Fraction of the total variance asked for (0.98).
    pub target_fraction: f64,
    /// Components needed for the target before the cap.
    pub components_needed: usize,
    /// Scale from aligned (unit-size) to shape space.
    pub scale: f64,
    /// Offset added after scaling (x, y).
    pub offset: [f64; 2],
    /// Unit-size mean shape in aligned space (the GPA reference).
    pub aligned_mean: Vec<f64>,
}

fn flatten(s: &Shape) -> [f64; DIM] {
    let mut v = [0.0; DIM];
    for (i, p) in s.iter().enumerate() {
        v[2 * i] = p[0];
        v[2 * i + 1] = p[1];
    }
    v
}

/// Centres a shape and scales it to unit centroid size; returns `None` for a degenerate shape.
fn normalise(v: &mut [f64; DIM]) -> Option<()> {
    let n = LANDMARK_COUNT as f64;
    let cx = v.iter().step_by(2).sum::<f64>() / n;
    let cy = v.iter().skip(1).step_by(2).sum::<f64>() / n;
    for p in v.chunks_mut(2) {
        p[0] -= cx;
        p[1] -= cy;
    }
    let size = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !size.is_finite() || size <= 1e-9 {
        return None;
    }
    v.iter_mut().for_each(|x| *x /= size);
    Some(())
}

/// Rotates centred `v` onto centred `reference` (least squares, rotation only).
fn rotate_onto(v: &mut [f64; DIM], reference: &[f64]) {
    let (mut a, mut b) = (0.0, 0.0);
    for (p, q) in v.chunks(2).zip(reference.chunks(2)) {
        a += p[0] * q[0] + p[1] * q[1];
        b += p[0] * q[1] - p[1] * q[0];
    }
    let theta = b.atan2(a);
    let (s, c) = theta.sin_cos();
    for p in v.chunks_mut(2) {
        let (x, y) = (p[0], p[1]);
        p[0] = c * x - s * y;
        p[1] = s * x + c * y;
    }
}

/// One shape aligned onto a centred unit-size `reference` (such as a GPA mean): centred,
/// scaled to unit size and rotated onto it; `None` for a degenerate shape.
pub fn align_onto(s: &Shape, reference: &[f64]) -> Option<[f64; DIM]> {
    let mut v = flatten(s);
    normalise(&mut v)?;
    rotate_onto(&mut v, reference);
    Some(v)
}

/// Generalized Procrustes Analysis: returns the unit-size mean and the aligned shapes (degenerate
/// shapes are skipped). The mean is turned so that its mouth corners lie on a horizontal line, so
/// the result does not depend on how any input shape was placed, sized or turned.
pub fn procrustes(shapes: &[Shape]) -> (Vec<f64>, Vec<[f64; DIM]>) {
    let mut aligned: Vec<[f64; DIM]> = shapes
        .iter()
        .filter_map(|s| {
            let mut v = flatten(s);
            normalise(&mut v).map(|_| v)
        })
        .collect();
    let Some(first) = aligned.first().copied() else {
        return (vec![0.0; DIM], aligned);
    };
    let reference = first;
    let mut mean = first.to_vec();
    for _ in 0..100 {
        for v in &mut aligned {
            rotate_onto(v, &mean);
        }
        let mut new = [0.0; DIM];
        for v in &aligned {
            for (m, x) in new.iter_mut().zip(v) {
                *m += x;
            }
        }
        new.iter_mut().for_each(|m| *m /= aligned.len() as f64);
        if normalise(&mut new).is_none() {
            break;
        }
        rotate_onto(&mut new, &reference);
        let change: f64 = new.iter().zip(&mean).map(|(a, b)| (a - b).powi(2)).sum();
        mean = new.to_vec();
        if change < 1e-20 {
            break;
        }
    }
    // Canonical orientation, whatever the first shape's: the mouth corners on a horizontal line,
    // the right corner (image left) first.
    let (r, l) = (
        speechface::landmarks::MOUTH_CORNER_RIGHT,
        speechface::landmarks::MOUTH_CORNER_LEFT,
    );
    let angle = (mean[2 * l + 1] - mean[2 * r + 1]).atan2(mean[2 * l] - mean[2 * r]);
    let (s, c) = (-angle).sin_cos();
    for p in mean.chunks_mut(2) {
        let (x, y) = (p[0], p[1]);
        p[0] = c * x - s * y;
        p[1] = s * x + c * y;
    }
    for v in &mut aligned {
        rotate_onto(v, &mean);
    }
    (mean, aligned)
}

/// Eigen-decomposition of a symmetric matrix (cyclic Jacobi): eigenvalues descending, with their
/// unit eigenvectors as rows.
pub fn symmetric_eigen(matrix: &[Vec<f64>]) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = matrix.len();
    let mut a: Vec<Vec<f64>> = matrix.to_vec();
    let mut v: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| f64::from(u8::from(i == j))).collect())
        .collect();
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        let scale: f64 = (0..n).map(|i| a[i][i] * a[i][i]).sum::<f64>().max(1e-300);
        if off <= 1e-24 * scale {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                if a[p][q].abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let (vp, vq) = (row[p], row[q]);
                    row[p] = c * vp - s * vq;
                    row[q] = s * vp + c * vq;
                }
            }
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| a[j][j].total_cmp(&a[i][i]));
    let values = order.iter().map(|&i| a[i][i]).collect();
    // Eigenvector i is column i of v; make the largest coordinate positive for a stable sign.
    let vectors = order
        .iter()
        .map(|&i| {
            let mut col: Vec<f64> = (0..n).map(|k| v[k][i]).collect();
            let big = col
                .iter()
                .copied()
                .fold(0.0f64, |m, x| if x.abs() > m.abs() { x } else { m });
            if big < 0.0 {
                col.iter_mut().for_each(|x| *x = -*x);
            }
            col
        })
        .collect();
    (values, vectors)
}

impl ShapeModel {
    /// Fits GPA + PCA to `shapes`, keeping the fewest components that explain `fraction` of the
    /// variance, at most `max_components`. `None` when there are fewer than two usable shapes.
    pub fn fit(shapes: &[Shape], fraction: f64, max_components: usize) -> Option<ShapeModel> {
        let frame = ShapeModel::frame(shapes)?;
        let vectors: Vec<[f64; DIM]> = shapes
            .iter()
            .filter_map(|s| frame.to_shape_space(s))
            .collect();
        frame.with_pca(&vectors, fraction, max_components)
    }

    /// The alignment frame alone (GPA reference, scale, offset; no components): the shape space
    /// of `shapes`. `None` when there are fewer than two usable shapes.
    pub fn frame(shapes: &[Shape]) -> Option<ShapeModel> {
        let (aligned_mean, aligned) = procrustes(shapes);
        if aligned.len() < 2 {
            return None;
        }
        // Shape space: the mean's larger bounding-box side becomes 150 px, its box centred.
        let mut avg = [0.0; DIM];
        for v in &aligned {
            for (a, x) in avg.iter_mut().zip(v) {
                *a += x / aligned.len() as f64;
            }
        }
        let xs = avg.iter().step_by(2);
        let ys = avg.iter().skip(1).step_by(2);
        let (x0, x1) = xs.fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let (y0, y1) = ys.fold((f64::MAX, f64::MIN), |(a, b), &y| (a.min(y), b.max(y)));
        let scale = FRAME_PX / (x1 - x0).max(y1 - y0);
        let offset = [
            FRAME_PX / 2.0 - scale * (x0 + x1) / 2.0,
            FRAME_PX / 2.0 - scale * (y0 + y1) / 2.0,
        ];
        let mean = avg
            .chunks(2)
            .flat_map(|p| [scale * p[0] + offset[0], scale * p[1] + offset[1]])
            .collect();
        Some(ShapeModel {
            mean,
            basis: Vec::new(),
            variances: Vec::new(),
            total_variance: 0.0,
            target_fraction: 0.0,
            components_needed: 0,
            scale,
            offset,
            aligned_mean,
        })
    }

    /// This frame with PCA fitted to shape-space `vectors`: their mean, and the fewest components
    /// that explain `fraction` of their variance, at most `max_components`.
    pub fn with_pca(
        mut self,
        vectors: &[[f64; DIM]],
        fraction: f64,
        max_components: usize,
    ) -> Option<ShapeModel> {
        if vectors.len() < 2 {
            return None;
        }
        let n = vectors.len() as f64;
        let mut mean = vec![0.0; DIM];
        for v in vectors {
            for (m, x) in mean.iter_mut().zip(v) {
                *m += x / n;
            }
        }
        let mut cov = vec![vec![0.0; DIM]; DIM];
        for x in vectors {
            let d: Vec<f64> = x.iter().zip(&mean).map(|(a, b)| a - b).collect();
            for i in 0..DIM {
                for j in i..DIM {
                    cov[i][j] += d[i] * d[j];
                }
            }
        }
        for i in 0..DIM {
            for j in i..DIM {
                cov[i][j] /= n - 1.0;
                cov[j][i] = cov[i][j];
            }
        }
        let (values, vectors) = symmetric_eigen(&cov);
        let values: Vec<f64> = values.into_iter().map(|v| v.max(0.0)).collect();
        let total: f64 = values.iter().sum();
        let mut acc = 0.0;
        let mut needed = values.len();
        for (i, v) in values.iter().enumerate() {
            acc += v;
            if acc >= fraction * total {
                needed = i + 1;
                break;
            }
        }
        let k = needed.min(max_components).max(1);
        self.mean = mean;
        self.basis = vectors.into_iter().take(k).collect();
        self.variances = values.into_iter().take(k).collect();
        self.total_variance = total;
        self.target_fraction = fraction;
        self.components_needed = needed;
        Some(self)
    }

    /// Number of components `k`.
    pub fn k(&self) -> usize {
        self.basis.len()
    }

    /// Fraction of the variance the kept components explain.
    pub fn explained(&self) -> f64 {
        self.variances.iter().sum::<f64>() / self.total_variance.max(1e-300)
    }

    /// Aligns a shape to the model (GPA step against the model's mean) and returns it in shape
    /// space; `None` for a degenerate shape.
    pub fn to_shape_space(&self, shape: &Shape) -> Option<[f64; DIM]> {
        let mut v = flatten(shape);
        normalise(&mut v)?;
        rotate_onto(&mut v, &self.aligned_mean);
        for p in v.chunks_mut(2) {
            p[0] = self.scale * p[0] + self.offset[0];
            p[1] = self.scale * p[1] + self.offset[1];
        }
        Some(v)
    }

    /// PCA parameters of a shape-space vector: `Φᵀ (x − x̄)`.
    pub fn project(&self, x: &[f64]) -> Vec<f64> {
        self.basis
            .iter()
            .map(|phi| {
                phi.iter()
                    .zip(x.iter().zip(&self.mean))
                    .map(|(p, (a, m))| p * (a - m))
                    .sum()
            })
            .collect()
    }

    /// Shape-space vector of PCA parameters: `x̄ + Φ b`.
    pub fn reconstruct(&self, b: &[f64]) -> Vec<f64> {
        let mut x = self.mean.clone();
        for (phi, &bi) in self.basis.iter().zip(b) {
            for (xi, p) in x.iter_mut().zip(phi) {
                *xi += bi * p;
            }
        }
        x
    }
}

/// Mean squared landmark error (squared Euclidean distance per landmark) between two shape-space
/// vectors.
pub fn landmark_mse(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / LANDMARK_COUNT as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Shapes with a few independent deformation modes, plus noise, in pixels.
    fn shapes(n: usize) -> Vec<Shape> {
        let mut seed = 99u64;
        let mut rnd = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let base: Vec<[f64; 2]> = (0..LANDMARK_COUNT)
            .map(|i| {
                let t = i as f64 / LANDMARK_COUNT as f64 * std::f64::consts::TAU;
                [40.0 * t.cos() + 10.0 * (3.0 * t).sin(), 25.0 * t.sin()]
            })
            .collect();
        (0..n)
            .map(|_| {
                let (open, wide, twist) = (rnd() * 8.0, rnd() * 5.0, rnd() * 2.0);
                let mut s = [[0.0; 2]; LANDMARK_COUNT];
                for (i, p) in s.iter_mut().enumerate() {
                    let [x, y] = base[i];
                    p[0] = x * (1.0 + wide / 40.0) + twist * y / 25.0 + 0.05 * rnd();
                    p[1] = y * (1.0 + open / 25.0) + 0.05 * rnd();
                }
                s
            })
            .collect()
    }

    fn similarity(s: &Shape, scale: f64, angle: f64, t: [f64; 2]) -> Shape {
        let (sn, cs) = angle.sin_cos();
        let mut o = *s;
        for p in o.iter_mut() {
            let (x, y) = (p[0], p[1]);
            p[0] = scale * (cs * x - sn * y) + t[0];
            p[1] = scale * (sn * x + cs * y) + t[1];
        }
        o
    }

    #[test]
    fn gpa_ignores_translation_scale_and_rotation() {
        let s = shapes(50);
        let moved: Vec<Shape> = s
            .iter()
            .enumerate()
            .map(|(i, x)| {
                similarity(
                    x,
                    0.5 + i as f64 * 0.07,
                    0.3 + (i as f64 * 0.37).sin(),
                    [i as f64 * 3.0, -20.0 + i as f64],
                )
            })
            .collect();
        let a = ShapeModel::fit(&s, 0.98, 30).unwrap();
        let b = ShapeModel::fit(&moved, 0.98, 30).unwrap();
        assert_eq!(a.k(), b.k());
        for (x, y) in a.mean.iter().zip(&b.mean) {
            assert!((x - y).abs() < 1e-6, "mean {x} vs {y}");
        }
        for (va, vb) in a.variances.iter().zip(&b.variances) {
            assert!((va - vb).abs() < 1e-6 * va.max(1.0), "{va} vs {vb}");
        }
        for (x, y) in s.iter().zip(&moved).take(10) {
            let (pa, pb) = (
                a.project(&a.to_shape_space(x).unwrap()),
                b.project(&b.to_shape_space(y).unwrap()),
            );
            for (u, v) in pa.iter().zip(&pb) {
                assert!((u - v).abs() < 1e-6, "{u} vs {v}");
            }
        }
    }

    #[test]
    fn mean_fills_the_150px_frame_and_basis_is_orthonormal() {
        let m = ShapeModel::fit(&shapes(40), 0.98, 30).unwrap();
        let xs: Vec<f64> = m.mean.iter().step_by(2).copied().collect();
        let ys: Vec<f64> = m.mean.iter().skip(1).step_by(2).copied().collect();
        let w = xs.iter().copied().fold(f64::MIN, f64::max)
            - xs.iter().copied().fold(f64::MAX, f64::min);
        let h = ys.iter().copied().fold(f64::MIN, f64::max)
            - ys.iter().copied().fold(f64::MAX, f64::min);
        assert!((w.max(h) - 150.0).abs() < 1e-9);
        assert!(
            xs.iter()
                .chain(&ys)
                .all(|v| (-1e-9..=150.0 + 1e-9).contains(v))
        );
        for (i, a) in m.basis.iter().enumerate() {
            for (j, b) in m.basis.iter().enumerate() {
                let d: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
                assert!((d - f64::from(u8::from(i == j))).abs() < 1e-9);
            }
        }
        assert!(m.explained() >= 0.98);
        assert!(m.k() <= 6, "three modes plus noise: {}", m.k());
    }

    #[test]
    fn reconstruction_error_is_the_discarded_variance() {
        let s = shapes(200);
        let m = ShapeModel::fit(&s, 0.9, 30).unwrap();
        let n = s.len() as f64;
        let mut err = 0.0;
        for x in &s {
            let v = m.to_shape_space(x).unwrap();
            let r = m.reconstruct(&m.project(&v));
            err += v.iter().zip(&r).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
        }
        let discarded = m.total_variance - m.variances.iter().sum::<f64>();
        let measured = err / (n - 1.0);
        assert!(
            (measured - discarded).abs() < 1e-6 * m.total_variance,
            "{measured} vs {discarded}"
        );
    }

    #[test]
    fn jacobi_solves_a_known_matrix() {
        let (vals, vecs) = symmetric_eigen(&[
            vec![2.0, 1.0, 0.0],
            vec![1.0, 2.0, 0.0],
            vec![0.0, 0.0, 5.0],
        ]);
        assert!(
            (vals[0] - 5.0).abs() < 1e-12
                && (vals[1] - 3.0).abs() < 1e-12
                && (vals[2] - 1.0).abs() < 1e-12
        );
        let r = std::f64::consts::FRAC_1_SQRT_2;
        assert!((vecs[1][0] - r).abs() < 1e-12 && (vecs[1][1] - r).abs() < 1e-12);
    }
}
