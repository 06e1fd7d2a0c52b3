//! The kernels the network runs. Same results as [`super::reference`], bit for bit.
//!
//! Dense layers compute four output channels per pass over the input (each input value is loaded
//! once for four rows; each row is read sequentially); convolutions run along the output
//! positions in the innermost loop (a multiply-add of a weight into a contiguous row). Integer
//! sums wrap like the reference's (they cannot overflow for the layer sizes the loader accepts).

use super::f32_at;

/// See [`super::reference::dense_i8`].
pub fn dense_i8(x: &[i8], w: &[u8], out: &mut [i32]) {
    let n = x.len();
    if n == 0 || w.len() < n * out.len() {
        return super::reference::dense_i8(x, w, out);
    }
    let mut rows = w.chunks_exact(n);
    let mut outs = out.chunks_exact_mut(4);
    for quad in &mut outs {
        let (Some(r0), Some(r1), Some(r2), Some(r3)) =
            (rows.next(), rows.next(), rows.next(), rows.next())
        else {
            return;
        };
        let (mut s0, mut s1, mut s2, mut s3) = (0i32, 0i32, 0i32, 0i32);
        for ((((&xi, &a), &b), &c), &d) in x.iter().zip(r0).zip(r1).zip(r2).zip(r3) {
            let xi = i32::from(xi);
            s0 = s0.wrapping_add(xi * i32::from(a as i8));
            s1 = s1.wrapping_add(xi * i32::from(b as i8));
            s2 = s2.wrapping_add(xi * i32::from(c as i8));
            s3 = s3.wrapping_add(xi * i32::from(d as i8));
        }
        quad.copy_from_slice(&[s0, s1, s2, s3]);
    }
    for (acc, row) in outs.into_remainder().iter_mut().zip(rows) {
        *acc = x.iter().zip(row).fold(0i32, |s, (&xi, &wi)| {
            s.wrapping_add(i32::from(xi) * i32::from(wi as i8))
        });
    }
}

/// See [`super::reference::one_hot_i8`].
pub fn one_hot_i8(hot: &[u16], w: &[u8], n_in: usize, out: &mut [i32]) {
    if n_in == 0 || w.len() < n_in * out.len() {
        return super::reference::one_hot_i8(hot, w, n_in, out);
    }
    for (acc, row) in out.iter_mut().zip(w.chunks_exact(n_in)) {
        let mut sum = 0i32;
        for &h in hot {
            if let Some(&wi) = row.get(usize::from(h)) {
                sum = sum.wrapping_add(i32::from(wi as i8));
            }
        }
        *acc = sum;
    }
}

/// See [`super::reference::conv_i8`].
pub fn conv_i8(x: &[i8], c: usize, l: usize, w: &[u8], k: usize, out: &mut [i32]) {
    let lo = (l + 1).saturating_sub(k);
    if lo == 0
        || k == 0
        || c == 0
        || x.len() != c * l
        || out.len() % lo != 0
        || w.len() != out.len() / lo * c * k
    {
        return super::reference::conv_i8(x, c, l, w, k, out);
    }
    for (row, filter) in out.chunks_exact_mut(lo).zip(w.chunks_exact(c * k)) {
        row.fill(0);
        for (xc, taps) in x.chunks_exact(l).zip(filter.chunks_exact(k)) {
            for (j, &wj) in taps.iter().enumerate() {
                let wj = i32::from(wj as i8);
                for (acc, &xi) in row.iter_mut().zip(&xc[j..]) {
                    *acc = acc.wrapping_add(wj * i32::from(xi));
                }
            }
        }
    }
}

/// See [`super::reference::dense_f32`].
pub fn dense_f32(x: &[f32], w: &[u8], out: &mut [f32]) {
    let n = x.len();
    if n == 0 || w.len() < 4 * n * out.len() {
        return super::reference::dense_f32(x, w, out);
    }
    let mut rows = w.chunks_exact(4 * n);
    let mut outs = out.chunks_exact_mut(4);
    for quad in &mut outs {
        let (Some(r0), Some(r1), Some(r2), Some(r3)) =
            (rows.next(), rows.next(), rows.next(), rows.next())
        else {
            return;
        };
        let (mut s0, mut s1, mut s2, mut s3) = (0f32, 0f32, 0f32, 0f32);
        for (i, &xi) in x.iter().enumerate() {
            s0 += xi * f32_at(r0, i);
            s1 += xi * f32_at(r1, i);
            s2 += xi * f32_at(r2, i);
            s3 += xi * f32_at(r3, i);
        }
        quad.copy_from_slice(&[s0, s1, s2, s3]);
    }
    for (acc, row) in outs.into_remainder().iter_mut().zip(rows) {
        let mut sum = 0f32;
        for (i, &xi) in x.iter().enumerate() {
            sum += xi * f32_at(row, i);
        }
        *acc = sum;
    }
}

/// See [`super::reference::one_hot_f32`].
pub fn one_hot_f32(hot: &[u16], w: &[u8], n_in: usize, out: &mut [f32]) {
    super::reference::one_hot_f32(hot, w, n_in, out)
}

/// See [`super::reference::conv_f32`].
pub fn conv_f32(x: &[f32], c: usize, l: usize, w: &[u8], k: usize, out: &mut [f32]) {
    let lo = (l + 1).saturating_sub(k);
    if lo == 0
        || k == 0
        || c == 0
        || x.len() != c * l
        || out.len() % lo != 0
        || w.len() != 4 * (out.len() / lo * c * k)
    {
        return super::reference::conv_f32(x, c, l, w, k, out);
    }
    for (row, filter) in out.chunks_exact_mut(lo).zip(w.chunks_exact(4 * c * k)) {
        row.fill(0.0);
        for (ch, xc) in x.chunks_exact(l).take(c).enumerate() {
            for j in 0..k {
                let wj = f32_at(filter, ch * k + j);
                for (acc, &xi) in row.iter_mut().zip(&xc[j..]) {
                    *acc += wj * xi;
                }
            }
        }
    }
}
