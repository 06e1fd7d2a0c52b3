/* speechface from C on a Cortex-M4F: the C firmware example.
 *
 * What the Rust firmware example (firmware-example/) does with the animator, done through the C
 * API (libspeechface_ffi.a, ffi/include/speechface.h): the signed shipped multimodal model,
 * read in place from flash, animates the bundled clip (CMU ARCTIC a0009, 16 kHz) in 10 ms pushes
 * with its phone events, and three servo duties follow each frame through the runtime's rig;
 * then the signed live audio-only model animates the same clip from the audio alone, in the
 * same memory. Its log lines are the Rust firmware's, bit for bit (ffi/check.sh compares them);
 * it runs in QEMU (mps2-an386) and prints over semihosting.
 *
 * No heap, no C library: the animator lives in a static array sized by
 * sf_animator_requirements. Part of speechface's C examples; MIT OR Apache-2.0. */
#include <stddef.h>
#include <stdint.h>

#include "events.h"
#include "semihosting.h"
#include "speechface.h"
#include "../wav.h"

/* The files, from flash (paths relative to the repository root, given to the assembler). */
#define INCBIN(sym, path)                                                                      \
    __asm__(".section .rodata." #sym ",\"a\",%progbits\n.balign 8\n.global " #sym "\n" #sym   \
            ":\n.incbin \"" path "\"\n.global " #sym "_end\n" #sym "_end:\n.previous\n");     \
    extern const uint8_t sym[], sym##_end[]
INCBIN(multimodal_sfm, "firmware-example/signed/tiny-multimodal.sfm");
INCBIN(live_sfm, "firmware-example/signed/tiny-audio-live.sfm");
INCBIN(public_key_hex, "firmware-example/signed/demo.public");
INCBIN(clip_wav, "host-tools/assets/arctic_a0009.wav");

#define CHUNK 160         /* samples per push: 10 ms at 16 kHz */
#define PWM_MAX 20000     /* counts per PWM period of the servo channels */
#define MEMORY_WORDS 2816 /* the animator's memory: 22 528 bytes (the models need 20 452 and 16 960) */
/* The Cortex-M4F has an FPU: the f32 front-end (a core without one takes SF_FRONT_END_FIXED). */
#define FRONT_END SF_FRONT_END_F32

extern uint32_t _ebss[], _stack_top[];

static sf_model model;
static uint64_t memory[MEMORY_WORDS];
static sf_rig rig;

/* ---- a line of text, then out over semihosting ---- */
static char line[256];
static size_t at;

static void put(const char *s) {
    while (*s && at < sizeof line - 2) line[at++] = *s++;
}
static void put_n(const char *s, size_t n) {
    while (n-- && at < sizeof line - 2) line[at++] = *s++;
}
static void put_u64(uint64_t v) {
    char d[21];
    int n = 0;
    do d[n++] = (char)('0' + v % 10); while (v /= 10);
    while (n && at < sizeof line - 2) line[at++] = d[--n];
}
static void put_hex(uint32_t v) {
    char d[8];
    int n = 0;
    do d[n++] = "0123456789abcdef"[v & 15]; while (v >>= 4);
    while (n && at < sizeof line - 2) line[at++] = d[--n];
}
static void end_line(void) {
    line[at++] = '\n';
    line[at] = 0;
    sh_puts(line);
    at = 0;
}

static int fail(const char *what, int32_t status) {
    put("failed: ");
    put(what);
    put(": ");
    put(sf_status_message(status));
    end_line();
    return 1;
}

/* ---- FNV-1a over the little-endian bytes of floats (the host's fnv1a64) ---- */
#define FNV_OFFSET 0xcbf29ce484222325ull
static void fnv(uint64_t *h, const float *v, size_t n) {
    size_t i;
    int b;
    for (i = 0; i < n; i++) {
        union { float f; uint32_t u; } bits;
        bits.f = v[i];
        for (b = 0; b < 4; b++) {
            *h ^= (bits.u >> (8 * b)) & 0xffu;
            *h *= 0x100000001b3ull;
        }
    }
}

/* ---- each frame: its hashes and the servo duties ---- */
typedef struct run {
    uint64_t all;
    uint32_t count;
    int32_t status;
} run;

static void on_frame(void *user, const sf_frame *f) {
    run *r = user;
    uint64_t pca = FNV_OFFSET, lm = FNV_OFFSET;
    sf_rig_output out;
    int32_t s;
    fnv(&pca, f->pca, f->pca_len);
    fnv(&lm, &f->landmarks[0][0], 2 * SF_LANDMARKS);
    fnv(&r->all, f->pca, f->pca_len);
    fnv(&r->all, &f->landmarks[0][0], 2 * SF_LANDMARKS);
    r->count++;
    s = sf_rig_update(&rig, f, &out);
    if (s != SF_OK) {
        r->status = s;
        return;
    }
    put("frame ");
    put_u64(f->index);
    put(" pca ");
    put_u64(pca);
    put(" landmarks ");
    put_u64(lm);
    put(" duty ");
    put_u64(sf_servo_duty(out.jaw, PWM_MAX));
    put(" ");
    put_u64(sf_servo_duty(out.width, PWM_MAX));
    put(" ");
    put_u64(sf_servo_duty(out.corners, PWM_MAX));
    end_line();
}

static int hex_digit(uint8_t c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* Opens the signed model file [start, end) and prints what it is. */
static int32_t open_model(const uint8_t *start, const uint8_t *end, const uint8_t *key,
                          const char *prefix, const char *suffix) {
    sf_model_info info;
    int32_t s = sf_model_open_signed(start, (size_t)(end - start), key, &model);
    if (s == SF_OK) s = sf_model_get_info(&model, &info);
    if (s != SF_OK) return s;
    put(prefix);
    put(" \"");
    put_n(info.name, info.name_len);
    put("\" (");
    put(!info.reads_audio ? "text" : info.reads_phones ? "multimodal" : "speech");
    put(", ");
    put(info.int8 ? "int8" : "f32");
    put("), ");
    put_u64((uint64_t)(end - start));
    put(" bytes");
    put(suffix);
    end_line();
    return SF_OK;
}

/* The clip through the model now in `model`: the Rust firmware's `animate` lines. */
static int animate(const wav *clip) {
    sf_model_info info;
    sf_requirements req;
    sf_animator *anim;
    run r = {FNV_OFFSET, 0, SF_OK};
    size_t pushed = 0, next = 0, n_events = 0, k;
    int16_t chunk[CHUNK];
    int32_t s = sf_model_get_info(&model, &info);
    if (s == SF_OK) s = sf_animator_requirements(&model, FRONT_END, &req);
    if (s != SF_OK) return fail("model", s);
    put("animator: workspace ");
    put_u64(req.workspace_bytes);
    put(" B, lookahead ");
    put_u64(req.lookahead_frames);
    put(" frames (");
    put_u64(req.lookahead_samples);
    put(" samples)");
    end_line();
    s = sf_animator_init(memory, sizeof memory, &model, FRONT_END, &anim);
    if (s == SF_OK) s = sf_rig_init(&rig, NULL);
    if (s != SF_OK) return fail("animator", s);
    if (info.reads_phones) n_events = sizeof EVENTS / sizeof EVENTS[0];
    while (pushed < clip->samples) {
        size_t n = clip->samples - pushed < CHUNK ? clip->samples - pushed : CHUNK;
        /* Phone events go in before the audio that reaches them. */
        while (next < n_events && EVENTS[next].start * clip->sample_rate <= (double)(pushed + n)) {
            s = sf_animator_push_phone(anim, EVENTS[next].phone, EVENTS[next].start);
            if (s != SF_OK) return fail("phone event", s);
            next++;
        }
        for (k = 0; k < n; k++) chunk[k] = wav_sample(clip, pushed + k);
        s = sf_animator_push_i16(anim, chunk, n, on_frame, &r);
        if (s < 0) return fail("push", s);
        pushed += n;
    }
    for (; next < n_events; next++) {
        s = sf_animator_push_phone(anim, EVENTS[next].phone, EVENTS[next].start);
        if (s != SF_OK) return fail("phone event", s);
    }
    s = sf_animator_finish(anim, on_frame, &r);
    if (s < 0) return fail("finish", s);
    if (r.status != SF_OK) return fail("rig", r.status);
    put("done: ");
    put_u64(r.count);
    put(" frames, fnv1a64 ");
    put_u64(r.all);
    end_line();
    return 0;
}

/* ---- the stack's high-water mark: the free RAM below it painted, the lowest word overwritten
 * found at the end ---- */
#define PAINT 0x5AFE57ACu
static void paint_stack(void) {
    uint32_t *p = _ebss;
    uint32_t *sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    while (p + 16 < sp) *(volatile uint32_t *)p++ = PAINT;
}
static void print_stack(void) {
    uint32_t *p = _ebss;
    while (p < _stack_top && *(volatile uint32_t *)p == PAINT) p++;
    put("measure: stack high-water ");
    put_u64((uint64_t)((uintptr_t)_stack_top - (uintptr_t)p));
    put(" B of ");
    put_u64((uint64_t)((uintptr_t)_stack_top - (uintptr_t)_ebss));
    put(" B");
    end_line();
}

static int run_all(void);

int main(void) {
    int status;
    paint_stack();
    status = run_all();
    print_stack();
    return status;
}

static int run_all(void) {
    uint8_t key[SF_PUBLIC_KEY_LEN];
    wav clip;
    const char *bad;
    int32_t s;
    int i;
    for (i = 0; i < SF_PUBLIC_KEY_LEN; i++) {
        int hi = hex_digit(public_key_hex[2 * i]), lo = hex_digit(public_key_hex[2 * i + 1]);
        if (hi < 0 || lo < 0 || public_key_hex_end - public_key_hex < 64) {
            sh_puts("failed: the public key is not 64 hexadecimal digits\n");
            return 1;
        }
        key[i] = (uint8_t)(hi << 4 | lo);
    }
    bad = wav_parse(clip_wav, (size_t)(clip_wav_end - clip_wav), &clip);
    if (bad) {
        put("failed: the clip: ");
        put(bad);
        end_line();
        return 1;
    }
    s = open_model(multimodal_sfm, multimodal_sfm_end, key, "speechface firmware-example: model", "");
    if (s != SF_OK) return fail("the multimodal model", s);
    put("model signature: Ed25519, verified with the key starting ");
    put_hex((uint32_t)key[0] << 24 | (uint32_t)key[1] << 16 | (uint32_t)key[2] << 8 | key[3]);
    end_line();
    put("animator front-end: ");
    put(FRONT_END == SF_FRONT_END_FIXED ? "fixed" : "f32");
    end_line();
    if (animate(&clip) != 0) return 1;
    s = open_model(live_sfm, live_sfm_end, key, "live model", ", signature verified");
    if (s != SF_OK) return fail("the live model", s);
    return animate(&clip);
}
