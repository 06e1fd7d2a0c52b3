/* A WAV reader for the examples: 16-bit PCM, mono, from a buffer in memory (no allocation).
 * Part of speechface's C examples; MIT OR Apache-2.0. */
#ifndef SPEECHFACE_EXAMPLE_WAV_H
#define SPEECHFACE_EXAMPLE_WAV_H

#include <stddef.h>
#include <stdint.h>

typedef struct wav {
    uint32_t sample_rate;
    const uint8_t *data; /* little-endian int16 samples */
    size_t samples;
} wav;

static uint32_t wav_u32(const uint8_t *p) {
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static uint16_t wav_u16(const uint8_t *p) { return (uint16_t)(p[0] | p[1] << 8); }

/* Sample i of w. */
static int16_t wav_sample(const wav *w, size_t i) {
    return (int16_t)wav_u16(w->data + 2 * i);
}

/* Parses the WAV file in bytes[0..len) into *out: NULL, or what is wrong with it. */
static const char *wav_parse(const uint8_t *bytes, size_t len, wav *out) {
    size_t at = 12;
    int have_fmt = 0;
    if (len < 12 || wav_u32(bytes) != 0x46464952u || wav_u32(bytes + 8) != 0x45564157u)
        return "not a WAV file (no RIFF/WAVE header)";
    while (at + 8 <= len) {
        uint32_t id = wav_u32(bytes + at), size = wav_u32(bytes + at + 4);
        const uint8_t *body = bytes + at + 8;
        if (size > len - at - 8) size = (uint32_t)(len - at - 8); /* a cut-off last chunk */
        if (id == 0x20746d66u) { /* "fmt " */
            uint16_t format;
            if (size < 16) return "its fmt chunk is too short";
            format = wav_u16(body);
            if (format == 0xFFFEu && size >= 26) format = wav_u16(body + 24); /* extensible */
            if (format != 1) return "it is not integer PCM: convert it with `sox IN.wav -b 16 -e signed OUT.wav`";
            if (wav_u16(body + 2) != 1) return "it is not mono: mix it down with `sox IN.wav -c 1 OUT.wav`";
            if (wav_u16(body + 14) != 16) return "it is not 16-bit: convert it with `sox IN.wav -b 16 OUT.wav`";
            out->sample_rate = wav_u32(body + 4);
            have_fmt = 1;
        } else if (id == 0x61746164u) { /* "data" */
            if (!have_fmt) return "its data chunk comes before its fmt chunk";
            out->data = body;
            out->samples = size / 2;
            return NULL;
        }
        at += 8 + (size_t)size + (size & 1u);
    }
    return "it has no data chunk";
}

#endif
