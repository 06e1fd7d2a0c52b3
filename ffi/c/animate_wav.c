/* animate_wav: a 16-bit mono WAV through a speechface model, landmarks to CSV, from C.
 *
 *   animate_wav [--fixed] MODEL.sfm IN.wav OUT.csv
 *
 * OUT.csv: `frame,time,x0,y0,...,x35,y35`, one row per video frame, the landmarks in the
 * model's 150 px frame, as `speechface animate` writes landmarks.csv (values printed with 9
 * significant digits: every float exactly). The audio goes in 10 ms pushes, as from a sound
 * card. Audio-only models (a multimodal model needs phone events: see the firmware example).
 * --fixed runs the integer front-end (SF_FRONT_END_FIXED), as on a core without an FPU.
 * Build: see ffi/README.md. Part of speechface's C examples; MIT OR Apache-2.0. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "speechface.h"
#include "wav.h"

static unsigned char *read_file(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    unsigned char *buf = NULL;
    long size;
    if (!f) return NULL;
    if (fseek(f, 0, SEEK_END) == 0 && (size = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0) {
        buf = malloc((size_t)size + 1);
        if (buf && fread(buf, 1, (size_t)size, f) != (size_t)size) {
            free(buf);
            buf = NULL;
        }
        *len = (size_t)size;
    }
    fclose(f);
    return buf;
}

static void write_row(void *user, const sf_frame *frame) {
    FILE *out = user;
    int i;
    fprintf(out, "%llu,%.6f", (unsigned long long)frame->index, frame->time);
    for (i = 0; i < SF_LANDMARKS; i++)
        fprintf(out, ",%.9g,%.9g", frame->landmarks[i][0], frame->landmarks[i][1]);
    fputc('\n', out);
}

int main(int argc, char **argv) {
    size_t model_len = 0, wav_len = 0, at, chunk;
    unsigned char *model_bytes, *wav_bytes;
    static sf_model model; /* large-ish: not on the stack */
    sf_model_info info;
    sf_requirements req;
    sf_animator *anim;
    void *memory;
    wav clip;
    const char *bad;
    int16_t buf[4800];
    int32_t s;
    FILE *out;
    int i;
    uint32_t front_end = SF_FRONT_END_F32;

    if (argc == 5 && strcmp(argv[1], "--fixed") == 0) {
        front_end = SF_FRONT_END_FIXED;
        argv++;
        argc--;
    }
    if (argc != 4) {
        fprintf(stderr, "usage: %s [--fixed] MODEL.sfm IN.wav OUT.csv\n", argv[0]);
        return 2;
    }
    model_bytes = read_file(argv[1], &model_len);
    if (!model_bytes) {
        fprintf(stderr, "%s: cannot read it\n", argv[1]);
        return 1;
    }
    s = sf_model_open(model_bytes, model_len, &model);
    if (s == SF_OK) s = sf_model_get_info(&model, &info);
    if (s != SF_OK) {
        fprintf(stderr, "%s: %s\n", argv[1], sf_status_message(s));
        return 1;
    }
    if (info.reads_phones) {
        fprintf(stderr, "%s: this model reads phone events; animate_wav feeds audio only: use an audio model (models/tiny-audio.sfm)\n", argv[1]);
        return 1;
    }
    wav_bytes = read_file(argv[2], &wav_len);
    if (!wav_bytes) {
        fprintf(stderr, "%s: cannot read it\n", argv[2]);
        return 1;
    }
    bad = wav_parse(wav_bytes, wav_len, &clip);
    if (bad) {
        fprintf(stderr, "%s: %s\n", argv[2], bad);
        return 1;
    }
    if (clip.sample_rate != info.sample_rate) {
        fprintf(stderr, "%s: %u Hz, but the model listens at %u Hz: resample it with `sox %s -r %u OUT.wav`\n",
                argv[2], (unsigned)clip.sample_rate, (unsigned)info.sample_rate, argv[2], (unsigned)info.sample_rate);
        return 1;
    }
    s = sf_animator_requirements(&model, front_end, &req);
    if (s != SF_OK) {
        fprintf(stderr, "%s: %s\n", argv[1], sf_status_message(s));
        return 1;
    }
    /* malloc's alignment (at least 8 on every host) covers memory_align. */
    memory = malloc(req.memory_bytes);
    if (!memory || (s = sf_animator_init(memory, req.memory_bytes, &model, front_end, &anim)) != SF_OK) {
        fprintf(stderr, "%s: %s\n", argv[1], memory ? sf_status_message(s) : "out of memory");
        return 1;
    }
    out = fopen(argv[3], "w");
    if (!out) {
        fprintf(stderr, "%s: cannot write it\n", argv[3]);
        return 1;
    }
    fputs("frame,time", out);
    for (i = 0; i < SF_LANDMARKS; i++) fprintf(out, ",x%d,y%d", i, i);
    fputc('\n', out);
    chunk = info.sample_rate / 100; /* 10 ms */
    if (chunk == 0 || chunk > sizeof buf / sizeof buf[0]) chunk = sizeof buf / sizeof buf[0];
    for (at = 0; at < clip.samples; at += chunk) {
        size_t n = clip.samples - at < chunk ? clip.samples - at : chunk, k;
        for (k = 0; k < n; k++) buf[k] = wav_sample(&clip, at + k);
        s = sf_animator_push_i16(anim, buf, n, write_row, out);
        if (s < 0) break;
    }
    if (s >= 0) s = sf_animator_finish(anim, write_row, out);
    if (fclose(out) != 0 || s < 0) {
        fprintf(stderr, "%s: %s\n", argv[3], s < 0 ? sf_status_message(s) : "cannot write it");
        return 1;
    }
    fprintf(stderr, "%s: %s, lookahead %.1f ms\n", argv[3], "written", req.lookahead_ms);
    free(memory);
    free(wav_bytes);
    free(model_bytes);
    return 0;
}
