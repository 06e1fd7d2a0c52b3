//! Phone events of the bundled clip (CMU ARCTIC a0009): phone index and start time (s).
//! Generated from `tests/data/arctic_a0009_phone.lab` by `tests/src/firmware.rs`;
//! regenerate with `SPEECHFACE_BLESS=1 cargo test -p speechface-tests --test firmware_snapshot`.

use speechface::phones::Phone;

/// The phone of index `i` in `speechface::phones` (a wrong index fails the build).
const fn p(i: usize) -> Phone {
    match Phone::from_index(i) {
        Some(p) => p,
        None => panic!("not a phone index"),
    }
}

/// (phone, start time in seconds), in time order.
pub const EVENTS: &[(Phone, f64)] = &[
    (p(39), 0.0), // sil
    (p(15), 0.13), // hh
    (p(17), 0.205), // iy
    (p(30), 0.27), // t
    (p(11), 0.375), // er
    (p(22), 0.49), // n
    (p(8), 0.555), // d
    (p(29), 0.595), // sh
    (p(0), 0.705), // aa
    (p(27), 0.75), // r
    (p(26), 0.815), // p
    (p(20), 0.905), // l
    (p(17), 0.995), // iy
    (p(1), 1.14), // ae
    (p(22), 1.185), // n
    (p(8), 1.25), // d
    (p(13), 1.28), // f
    (p(12), 1.365), // ey
    (p(28), 1.475), // s
    (p(30), 1.525), // t
    (p(14), 1.575), // g
    (p(27), 1.65), // r
    (p(10), 1.71), // eh
    (p(14), 1.74), // g
    (p(28), 1.82), // s
    (p(2), 1.91), // ah
    (p(22), 1.96), // n
    (p(2), 1.995), // ah
    (p(19), 2.045), // k
    (p(27), 2.15), // r
    (p(3), 2.19), // ao
    (p(28), 2.26), // s
    (p(9), 2.34), // dh
    (p(2), 2.445), // ah
    (p(30), 2.485), // t
    (p(12), 2.575), // ey
    (p(6), 2.68), // b
    (p(2), 2.75), // ah
    (p(20), 2.775), // l
    (p(39), 2.925), // sil
    (p(39), 3.075), // sil
];
