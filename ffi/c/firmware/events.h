/* Phone events of the bundled clip (CMU ARCTIC a0009): phone index and start time (s).
 * Generated from `tests/data/arctic_a0009_phone.lab` by `tests/src/firmware.rs` (the Rust
 * firmware's `events.rs` holds the same); regenerate with
 * `SPEECHFACE_BLESS=1 cargo test -p speechface-tests --test firmware_snapshot`. */
#ifndef SPEECHFACE_FIRMWARE_EVENTS_H
#define SPEECHFACE_FIRMWARE_EVENTS_H

#include <stdint.h>

/* (phone index as sf_phone_parse gives it, start time in seconds), in time order. */
static const struct {
    uint8_t phone;
    double start;
} EVENTS[] = {
    {39, 0.0}, /* sil */
    {15, 0.13}, /* hh */
    {17, 0.205}, /* iy */
    {30, 0.27}, /* t */
    {11, 0.375}, /* er */
    {22, 0.49}, /* n */
    {8, 0.555}, /* d */
    {29, 0.595}, /* sh */
    {0, 0.705}, /* aa */
    {27, 0.75}, /* r */
    {26, 0.815}, /* p */
    {20, 0.905}, /* l */
    {17, 0.995}, /* iy */
    {1, 1.14}, /* ae */
    {22, 1.185}, /* n */
    {8, 1.25}, /* d */
    {13, 1.28}, /* f */
    {12, 1.365}, /* ey */
    {28, 1.475}, /* s */
    {30, 1.525}, /* t */
    {14, 1.575}, /* g */
    {27, 1.65}, /* r */
    {10, 1.71}, /* eh */
    {14, 1.74}, /* g */
    {28, 1.82}, /* s */
    {2, 1.91}, /* ah */
    {22, 1.96}, /* n */
    {2, 1.995}, /* ah */
    {19, 2.045}, /* k */
    {27, 2.15}, /* r */
    {3, 2.19}, /* ao */
    {28, 2.26}, /* s */
    {9, 2.34}, /* dh */
    {2, 2.445}, /* ah */
    {30, 2.485}, /* t */
    {12, 2.575}, /* ey */
    {6, 2.68}, /* b */
    {2, 2.75}, /* ah */
    {20, 2.775}, /* l */
    {39, 2.925}, /* sil */
    {39, 3.075}, /* sil */
};

#endif
