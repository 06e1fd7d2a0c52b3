//! The 36 lower-face landmarks the model predicts, and where they come from.
//!
//! They are points 3–13 (jaw), 31–35 (nose), 48–59 (outer lips) and 60–67 (inner lips) of the
//! 68-point dlib/iBUG layout, in that order:
//!
//! | points | part | dlib/iBUG |
//! |---|---|---|
//! | 0–10 | jaw, from the right cheek (image left) to the left | 3–13 |
//! | 11–15 | nose base | 31–35 |
//! | 16–27 | outer lip contour, from the right mouth corner | 48–59 |
//! | 28–35 | inner lip contour, from the right inner corner | 60–67 |
//!
//! So point 30 is the top of the inner lip (dlib 62) and point 34 its bottom (dlib 66): their
//! distance is the mouth opening.

use core::ops::Range;

/// Number of landmarks.
pub const LANDMARK_COUNT: usize = 36;

/// For each landmark, its index in the 68-point dlib/iBUG layout.
pub const FROM_DLIB68: [usize; LANDMARK_COUNT] = [
    3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, // jaw
    31, 32, 33, 34, 35, // nose
    48, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59, // outer lips
    60, 61, 62, 63, 64, 65, 66, 67, // inner lips
];

/// Jaw points.
pub const JAW: Range<usize> = 0..11;
/// Nose points.
pub const NOSE: Range<usize> = 11..16;
/// Outer lip points.
pub const OUTER_LIPS: Range<usize> = 16..28;
/// Inner lip points.
pub const INNER_LIPS: Range<usize> = 28..36;
/// Lip points (outer and inner).
pub const LIPS: Range<usize> = 16..36;
/// Top of the inner lip (dlib 62).
pub const INNER_LIP_TOP: usize = 30;
/// Bottom of the inner lip (dlib 66).
pub const INNER_LIP_BOTTOM: usize = 34;
/// Right mouth corner, image left (dlib 48).
pub const MOUTH_CORNER_RIGHT: usize = 16;
/// Left mouth corner, image right (dlib 54).
pub const MOUTH_CORNER_LEFT: usize = 22;
/// Chin (dlib 8).
pub const CHIN: usize = 5;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_matches_the_dlib_subset() {
        assert_eq!(FROM_DLIB68[INNER_LIP_TOP], 62);
        assert_eq!(FROM_DLIB68[INNER_LIP_BOTTOM], 66);
        assert_eq!(FROM_DLIB68[MOUTH_CORNER_RIGHT], 48);
        assert_eq!(FROM_DLIB68[MOUTH_CORNER_LEFT], 54);
        assert_eq!(FROM_DLIB68[CHIN], 8);
        assert_eq!(
            JAW.len() + NOSE.len() + OUTER_LIPS.len() + INNER_LIPS.len(),
            LANDMARK_COUNT
        );
        assert!(FROM_DLIB68.windows(2).all(|w| w[0] < w[1]));
    }
}
