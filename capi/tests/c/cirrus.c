/*
 * The C interface driven as a C emulator drives it: a Cirrus Logic
 * GD5446-style BitBLT engine (the registers of examples/common/cirrus.rs,
 * ported to C over rasterops.h), compared byte for byte with a literal walk
 * of the chip written from the data sheet (as tests/suite/cirrus.rs does in
 * Rust) over random register sets in every mode and depth; then hostile
 * arguments (null pointers, unknown enum values, overflowing lengths) and a
 * small 3D draw checked against an analytic result.
 *
 * Built and run by .ci/run (under valgrind --error-exitcode=1):
 *   cc -std=c99 -Wall -Wextra -Werror -Icapi/include capi/tests/c/cirrus.c \
 *      target/release/librasterops.a -lpthread -ldl -lm -o target/capi-cirrus
 *   target/capi-cirrus [cases]
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rasterops.h"

static int failures = 0;
#define CHECK(cond, ...)                                                   \
    do {                                                                   \
        if (!(cond)) {                                                     \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                  \
            fprintf(stderr, "\n");                                         \
            failures++;                                                    \
        }                                                                  \
    } while (0)

/* GR30 and GR33 bits. */
enum {
    BACKWARD = 0x01,
    SYSTEM_SOURCE = 0x04,
    TRANSPARENT = 0x08,
    DEPTH = 0x30,
    PATTERN = 0x40,
    EXPAND = 0x80,
    INVERT = 0x02,
    SOLID_FILL = 0x04
};

typedef struct {
    uint16_t width, height, dst_pitch, src_pitch;
    uint32_t dst_addr, src_addr;
    uint8_t mode, rop, mode_ext;
    uint32_t fg, bg;
    uint16_t key, key_mask;
} Registers;

static size_t bytes_per_pixel(uint8_t mode) {
    switch (mode & DEPTH) {
    case 0x00: return 1;
    case 0x10: return 2;
    case 0x20: return 3;
    default: return 4;
    }
}

static RopsFormat format_of(size_t bpp) {
    switch (bpp) {
    case 1: return ROPS_FORMAT_INDEX8;
    case 2: return ROPS_FORMAT_RGB565_LE;
    case 3: return ROPS_FORMAT_RGB888;
    default: return ROPS_FORMAT_ARGB8888;
    }
}

/* ---- The engine: registers to rasterops calls. ------------------------ */

/* What `start` did: ROPS_OK, a library error, or -1 for a register set the
 * model refuses (nothing written then). */
#define REFUSED (-1)

static RopsStatus fill_with(uint8_t *vram, size_t len, size_t daddr, uint32_t w, uint32_t h,
                            size_t dpitch, RopsFormat fmt, const RopsBrush *brush, uint8_t rop3) {
    RopsSurface *d = NULL;
    if (daddr > len) return ROPS_ERR_BUFFER_TOO_SHORT;
    RopsStatus st = rops_surface_wrap(vram + daddr, len - daddr, w, h, dpitch, fmt, &d);
    if (st != ROPS_OK) return st;
    RopsRect all = {0, 0, w, h};
    st = rops_fill_pattern(d, all, brush, rop3, 0xffffffffu);
    rops_surface_free(d);
    return st;
}

static RopsStatus start(uint8_t *vram, size_t len, const Registers *r, const uint8_t *host, size_t host_len) {
    RopsRop rop;
    if (rops_rop_from_cirrus(r->rop, &rop) != ROPS_OK) return REFUSED;
    size_t bpp = bytes_per_pixel(r->mode);
    RopsFormat fmt = format_of(bpp);
    size_t w_bytes = (size_t)(r->width & 0x1fff) + 1;
    uint32_t h = (uint32_t)(r->height & 0x7ff) + 1;
    if (w_bytes % bpp != 0) return REFUSED;
    uint32_t w = (uint32_t)(w_bytes / bpp);
    size_t dpitch = h == 1 ? w_bytes : (size_t)(r->dst_pitch & 0x1fff);
    size_t spitch = h == 1 ? w_bytes : (size_t)(r->src_pitch & 0x1fff);
    if (dpitch < w_bytes) return REFUSED;
    size_t daddr = r->dst_addr & 0x3fffff, saddr = r->src_addr & 0x3fffff;
    int backward = (r->mode & BACKWARD) != 0;
    if (backward && ((r->mode & (PATTERN | EXPAND | SYSTEM_SOURCE)) || (r->mode_ext & SOLID_FILL)))
        return REFUSED;
    /* The destination region must lie inside video memory. */
    size_t extent = (size_t)(h - 1) * dpitch + w_bytes;
    if (backward ? (daddr + 1 < extent || daddr >= len) : (daddr + extent > len)) return REFUSED;
    RopsRegion dst = {daddr, backward ? ROPS_ANCHOR_LAST_BYTE : ROPS_ANCHOR_FIRST_BYTE, w, h, dpitch, fmt, 0};
    int transparent = (r->mode & TRANSPARENT) != 0;
    uint32_t mask = bpp == 4 ? 0xffffffffu : ((1u << (8 * bpp)) - 1);
    uint32_t fg = r->fg & mask, bg = r->bg & mask;
    RopsRect all = {0, 0, w, h};

    if (r->mode_ext & SOLID_FILL) {
        RopsBrush b = {ROPS_BRUSH_SOLID, fg, 0, 0, NULL, 0, 0, NULL, 0};
        return fill_with(vram, len, daddr, w, h, dpitch, fmt, &b, rops_rop_to_rop3_pattern(rop));
    }
    if (r->mode & EXPAND) {
        int invert = (r->mode_ext & INVERT) != 0;
        RopsMonoOptions mo = {fg, bg, (uint32_t)transparent, rop, 0xffffffffu, (uint32_t)invert};
        if (r->mode & PATTERN) {
            /* Eight bytes, one a row, latched before the blit. */
            uint8_t bits[8];
            if (saddr + 8 > len) return REFUSED;
            for (int i = 0; i < 8; i++) bits[i] = invert ? (uint8_t)~vram[saddr + i] : vram[saddr + i];
            RopsSurface *st = NULL;
            RopsStatus s = rops_surface_wrap(bits, 8, 8, 8, 1, ROPS_FORMAT_INDEX1_MSB, &st);
            if (s != ROPS_OK) return s;
            RopsBrush b = {ROPS_BRUSH_STIPPLE, fg, bg, (uint32_t)transparent, st, 0, 0, NULL, 0};
            s = fill_with(vram, len, daddr, w, h, dpitch, fmt, &b, rops_rop_to_rop3_pattern(rop));
            rops_surface_free(st);
            return s;
        }
        if (r->mode & SYSTEM_SOURCE) {
            size_t row = ((w + 7) / 8 + 3) / 4 * 4;
            RopsSurface *src = NULL, *d = NULL;
            RopsStatus s = rops_surface_wrap((uint8_t *)host, host_len, w, h, row, ROPS_FORMAT_INDEX1_MSB, &src);
            if (s == ROPS_OK) s = rops_surface_wrap(vram + daddr, len - daddr, w, h, dpitch, fmt, &d);
            if (s == ROPS_OK) s = rops_expand_mono(src, all, d, 0, 0, &mo);
            rops_surface_free(src);
            rops_surface_free(d);
            return s;
        }
        RopsRegion src = {saddr, ROPS_ANCHOR_FIRST_BYTE, w, h, spitch, ROPS_FORMAT_INDEX1_MSB, 0};
        return rops_expand_mono_in(vram, len, &src, all, &dst, 0, 0, &mo);
    }
    if (r->mode & PATTERN) {
        if (bpp == 3 || transparent) return REFUSED;
        uint8_t pat[64 * 4];
        if (saddr + 64 * bpp > len) return REFUSED;
        memcpy(pat, vram + saddr, 64 * bpp);
        RopsSurface *tile = NULL;
        RopsStatus s = rops_surface_wrap(pat, sizeof pat, 8, 8, 8 * bpp, fmt, &tile);
        if (s != ROPS_OK) return s;
        RopsBrush b = {ROPS_BRUSH_TILE, 0, 0, 0, tile, 0, 0, NULL, 0};
        s = fill_with(vram, len, daddr, w, h, dpitch, fmt, &b, rops_rop_to_rop3_pattern(rop));
        rops_surface_free(tile);
        return s;
    }
    RopsBlitOptions o = rops_blit_options_default();
    o.rop = rop;
    if (transparent) {
        if (bpp > 2) return REFUSED;
        o.key_rule = ROPS_KEY_RESULT;
        o.key_value = r->key;
        o.key_mask = r->key_mask;
    }
    if (r->mode & SYSTEM_SOURCE) {
        RopsSurface *src = NULL, *d = NULL;
        RopsStatus s = rops_surface_wrap((uint8_t *)host, host_len, w, h, (w_bytes + 3) / 4 * 4, fmt, &src);
        if (s == ROPS_OK) s = rops_surface_wrap(vram + daddr, len - daddr, w, h, dpitch, fmt, &d);
        if (s == ROPS_OK) s = rops_copy(src, all, d, 0, 0, &o);
        rops_surface_free(src);
        rops_surface_free(d);
        return s;
    }
    RopsRegion src = {saddr, backward ? ROPS_ANCHOR_LAST_BYTE : ROPS_ANCHOR_FIRST_BYTE, w, h, spitch, fmt, 0};
    o.walk = backward ? ROPS_WALK_BACKWARD : ROPS_WALK_FORWARD;
    return rops_copy_in(vram, len, &src, all, &dst, 0, 0, &o);
}

/* ---- The chip, a byte (or a keyed pixel) at a time. ------------------- */

static uint8_t rop_byte(uint8_t code, uint8_t s, uint8_t d) {
    switch (code) {
    case 0x00: return 0;
    case 0x05: return s & d;
    case 0x09: return s & (uint8_t)~d;
    case 0x0d: return s;
    case 0x50: return (uint8_t)~s & d;
    case 0x06: return d;
    case 0x59: return s ^ d;
    case 0x6d: return s | d;
    case 0x90: return (uint8_t)~(s | d);
    case 0x95: return (uint8_t)~(s ^ d);
    case 0x0b: return (uint8_t)~d;
    case 0xad: return s | (uint8_t)~d;
    case 0xd0: return (uint8_t)~s;
    case 0xd6: return (uint8_t)~s | d;
    case 0xda: return (uint8_t)~(s & d);
    default: return 0xff; /* 0x0e */
    }
}

static const uint8_t CODES[16] = {0x00, 0x05, 0x09, 0x0d, 0x50, 0x06, 0x59, 0x6d,
                                  0x90, 0x95, 0x0b, 0xad, 0xd0, 0xd6, 0xda, 0x0e};

static void chip(uint8_t *vram, size_t len, const Registers *r, const uint8_t *host) {
    size_t bpp = bytes_per_pixel(r->mode);
    size_t wb = (size_t)r->width + 1, h = (size_t)r->height + 1, w = wb / bpp;
    size_t dp = h == 1 ? wb : r->dst_pitch, sp = h == 1 ? wb : r->src_pitch;
    size_t da = r->dst_addr, sa = r->src_addr;
    uint8_t *latched = malloc(len);
    memcpy(latched, vram, len);
    int transparent = (r->mode & TRANSPARENT) != 0;
#define LE(c, j) ((uint8_t)((c) >> (8 * (j))))
#define WRITE_PIXEL(y, px, expr)                                   \
    for (size_t j = 0; j < bpp; j++) {                             \
        size_t a = da + (y) * dp + (px) * bpp + j;                 \
        vram[a] = rop_byte(r->rop, (expr), vram[a]);               \
    }
    if (r->mode_ext & SOLID_FILL) {
        for (size_t y = 0; y < h; y++)
            for (size_t px = 0; px < w; px++) { WRITE_PIXEL(y, px, LE(r->fg, j)); }
    } else if (r->mode & EXPAND) {
        size_t row = ((w + 7) / 8 + 3) / 4 * 4;
        for (size_t y = 0; y < h; y++)
            for (size_t px = 0; px < w; px++) {
                uint8_t byte = (r->mode & PATTERN) ? latched[sa + y % 8]
                               : (r->mode & SYSTEM_SOURCE) ? host[y * row + px / 8]
                                                            : vram[sa + y * sp + px / 8];
                int bit = ((byte >> (7 - px % 8)) & 1) ^ ((r->mode_ext & INVERT) != 0);
                if (bit == 0 && transparent) continue;
                uint32_t c = bit ? r->fg : r->bg;
                WRITE_PIXEL(y, px, LE(c, j));
            }
    } else if (r->mode & PATTERN) {
        for (size_t y = 0; y < h; y++)
            for (size_t px = 0; px < w; px++) {
                WRITE_PIXEL(y, px, latched[sa + (y % 8) * 8 * bpp + (px % 8) * bpp + j]);
            }
    } else if (r->mode & SYSTEM_SOURCE) {
        size_t row = (wb + 3) / 4 * 4;
        for (size_t y = 0; y < h; y++)
            for (size_t x = 0; x < wb; x++) {
                size_t a = da + y * dp + x;
                vram[a] = rop_byte(r->rop, host[y * row + x], vram[a]);
            }
    } else {
        /* Address order: forward up from the first byte, backward down from
         * the last; a pixel at a time when its result meets the key. */
        size_t step = transparent ? bpp : 1;
        int backward = (r->mode & BACKWARD) != 0;
        for (size_t y = 0; y < h; y++)
            for (size_t x = 0; x < wb; x += step) {
                size_t d0 = backward ? da - y * dp - x - (step - 1) : da + y * dp + x;
                size_t s0 = backward ? sa - y * sp - x - (step - 1) : sa + y * sp + x;
                uint8_t out[4];
                for (size_t j = 0; j < step; j++) out[j] = rop_byte(r->rop, vram[s0 + j], vram[d0 + j]);
                if (transparent) {
                    uint32_t v = 0;
                    for (size_t j = step; j-- > 0;) v = v << 8 | out[j];
                    uint32_t depth = bpp == 1 ? 0xff : 0xffff;
                    if (((v ^ r->key) & r->key_mask & depth) == 0) continue;
                }
                memcpy(vram + d0, out, step);
            }
    }
#undef WRITE_PIXEL
#undef LE
    free(latched);
}

/* ---- Random register sets, as tests/suite/cirrus.rs makes them. ------- */

static uint64_t rng_state = 0xc1;
static uint64_t next(void) { /* splitmix64 */
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}
static size_t pick(uint64_t n) { return (size_t)(next() % n); }

enum { KINDS = 10 };
static const char *NAMES[KINDS] = {"copy", "backward copy", "copy (any)", "transparent copy", "overlapping copy",
                                   "expansion from video memory", "expansion from the host", "mono pattern",
                                   "colour pattern", "fill or host copy"};

/* A register set in one of the modes, inside `len` bytes; its host data. */
static int registers(size_t len, Registers *out, uint8_t *host, size_t *host_len) {
    for (;;) {
        int kind = (int)pick(KINDS);
        size_t bpp = 1 + pick(4);
        if (kind == 3) bpp = 1 + pick(2);
        if (kind == 8 && bpp == 3) bpp = 4;
        size_t w = 1 + pick(20), h = 1 + pick(9), wb = w * bpp;
        size_t dp = wb + pick(24), mono_row = (w + 7) / 8;
        size_t sp = kind == 5 ? mono_row + pick(8) : wb + pick(24);
        static const uint8_t depth[4] = {0x00, 0x10, 0x20, 0x30};
        Registers r = {0};
        r.width = (uint16_t)(wb - 1);
        r.height = (uint16_t)(h - 1);
        r.dst_pitch = (uint16_t)dp;
        r.src_pitch = (uint16_t)sp;
        r.mode = depth[bpp - 1];
        r.rop = CODES[pick(16)];
        r.fg = (uint32_t)next();
        r.bg = (uint32_t)next();
        r.key = (uint16_t)next();
        r.key_mask = next() % 2 == 0 ? 0xffff : (uint16_t)next();
        size_t dext = (h - 1) * dp + wb;
        *host_len = 0;
        if (kind <= 4) {
            int backward = kind == 1 || (kind == 4 && next() % 2 == 0);
            size_t sext = (h - 1) * sp + wb;
            size_t ext = (dext > sext ? dext : sext) + 64;
            size_t d = pick(len - ext) + 32;
            size_t s = kind == 4 ? (size_t)((int64_t)d + (int64_t)pick(65) - 32) : pick(len - sext);
            if (s + sext > len || d + dext > len) continue;
            if (kind == 3 || (kind == 4 && bpp <= 2 && next() % 3 == 0)) r.mode |= TRANSPARENT;
            if (backward) {
                r.mode |= BACKWARD;
                r.dst_addr = (uint32_t)(d + dext - 1);
                r.src_addr = (uint32_t)(s + sext - 1);
            } else {
                r.dst_addr = (uint32_t)d;
                r.src_addr = (uint32_t)s;
            }
        } else if (kind == 5 || kind == 6) {
            r.mode |= EXPAND | (next() % 2 == 0 ? TRANSPARENT : 0);
            r.mode_ext |= next() % 3 == 0 ? INVERT : 0;
            r.dst_addr = (uint32_t)pick(len - dext);
            if (kind == 5) {
                size_t sext = (h - 1) * sp + mono_row;
                size_t s = pick(len - sext), d = r.dst_addr;
                if (s < d + dext && d < s + sext) continue;
                r.src_addr = (uint32_t)s;
            } else {
                r.mode |= SYSTEM_SOURCE;
                *host_len = h * ((mono_row + 3) / 4 * 4);
                for (size_t i = 0; i < *host_len; i++) host[i] = (uint8_t)next();
            }
        } else if (kind == 7) {
            r.mode |= EXPAND | PATTERN | (next() % 2 == 0 ? TRANSPARENT : 0);
            r.mode_ext |= next() % 3 == 0 ? INVERT : 0;
            r.dst_addr = (uint32_t)pick(len - dext);
            r.src_addr = (uint32_t)pick(len - 8);
        } else if (kind == 8) {
            r.mode |= PATTERN;
            r.dst_addr = (uint32_t)pick(len - dext);
            r.src_addr = (uint32_t)pick(len - 64 * bpp);
        } else {
            r.dst_addr = (uint32_t)pick(len - dext);
            if (next() % 2 == 0) {
                r.mode_ext |= SOLID_FILL;
            } else {
                r.mode |= SYSTEM_SOURCE;
                *host_len = h * ((wb + 3) / 4 * 4);
                for (size_t i = 0; i < *host_len; i++) host[i] = (uint8_t)next();
            }
        }
        *out = r;
        return kind;
    }
}

static int overlaps(const Registers *r) {
    size_t wb = (size_t)r->width + 1, h = (size_t)r->height + 1;
    size_t de = h == 1 ? wb : (h - 1) * r->dst_pitch + wb, se = h == 1 ? wb : (h - 1) * r->src_pitch + wb;
    size_t d = r->dst_addr, s = r->src_addr;
    if (r->mode & BACKWARD) {
        d = d + 1 - de;
        s = s + 1 - se;
    }
    return s < d + de && d < s + se;
}

static void byte_walk(long cases) {
    enum { LEN = 8192 };
    static uint8_t vram[LEN], want[LEN], host[4096];
    long seen[KINDS] = {0}, overlapping = 0;
    for (size_t i = 0; i < LEN; i++) vram[i] = (uint8_t)next();
    for (long c = 0; c < cases; c++) {
        Registers r;
        size_t host_len;
        int kind = registers(LEN, &r, host, &host_len);
        seen[kind]++;
        memcpy(want, vram, LEN);
        chip(want, LEN, &r, host);
        RopsStatus st = start(vram, LEN, &r, host, host_len);
        if (st != ROPS_OK) {
            CHECK(0, "case %ld (%s): status %d: %s", c, NAMES[kind], st, rops_last_error());
            return;
        }
        if (kind <= 4 && overlaps(&r)) overlapping++;
        for (size_t i = 0; i < LEN; i++)
            if (vram[i] != want[i]) {
                CHECK(0, "case %ld (%s): byte %zu is 0x%02x, the chip's 0x%02x", c, NAMES[kind], i, vram[i], want[i]);
                return;
            }
    }
    for (int k = 0; k < KINDS; k++) {
        printf("  %-28s %ld\n", NAMES[k], seen[k]);
        CHECK(seen[k] > cases / 40, "too few %s", NAMES[k]);
    }
    printf("  overlapping copies           %ld\n", overlapping);
    CHECK(overlapping > cases / 12, "%ld overlapping copies", overlapping);
    printf("byte walk: %ld register sets, every byte as the chip's\n", cases);
}

/* Register sets outside the model are refused and write nothing. */
static void refused(void) {
    enum { LEN = 4096 };
    static uint8_t vram[LEN], before[LEN];
    for (size_t i = 0; i < LEN; i++) vram[i] = (uint8_t)i;
    memcpy(before, vram, LEN);
    Registers base = {15, 3, 64, 64, 0, 1024, 0, 0x0d, 0, 0, 0, 0, 0};
    Registers cases[8];
    for (int i = 0; i < 8; i++) cases[i] = base;
    cases[0].rop = 0x42;                                        /* an unknown ROP */
    cases[1].mode = 0x10, cases[1].width = 14;                  /* half a pixel */
    cases[2].dst_pitch = 8;                                     /* overlapping rows */
    cases[3].mode = BACKWARD | PATTERN, cases[3].dst_addr = 1000; /* a backward pattern */
    cases[4].mode = 0x30 | TRANSPARENT;                         /* 32 bpp transparency */
    cases[5].mode = 0x20 | PATTERN, cases[5].width = 11;        /* a 24 bpp colour pattern */
    cases[6].dst_addr = 4090;                                   /* past the end */
    cases[7].mode = BACKWARD, cases[7].dst_addr = 10;           /* before the start */
    for (int i = 0; i < 8; i++) {
        CHECK(start(vram, LEN, &cases[i], NULL, 0) != ROPS_OK, "refused case %d was run", i);
        CHECK(memcmp(vram, before, LEN) == 0, "refused case %d wrote", i);
    }
}

/* ---- Hostile arguments. ---------------------------------------------- */

static void expect(RopsStatus got, RopsStatus want, const char *what) {
    CHECK(got == want, "%s: status %d, expected %d (%s)", what, got, want, rops_last_error());
    if (want != ROPS_OK) CHECK(rops_last_error()[0] != '\0', "%s: no message", what);
}

static void hostile(void) {
    uint8_t mem[256] = {0};
    RopsSurface *s = NULL, *t = NULL;
    RopsRect all = {0, 0, 8, 8};
    RopsBlitOptions o = rops_blit_options_default();
    RopsMonoOptions mo = {1, 0, 0, 3, 0xffffffffu, 0};
    expect(rops_surface_wrap(mem, sizeof mem, 8, 8, 8, ROPS_FORMAT_INDEX8, &s), ROPS_OK, "wrap");
    CHECK(rops_last_error()[0] == '\0', "a message after success: %s", rops_last_error());
    expect(rops_surface_new(8, 8, ROPS_FORMAT_INDEX1_MSB, &t), ROPS_OK, "new");

    /* Null pointers. */
    expect(rops_surface_wrap(NULL, 64, 8, 8, 8, ROPS_FORMAT_INDEX8, &s), ROPS_ERR_NULL_POINTER, "wrap null data");
    expect(rops_surface_wrap(mem, 64, 8, 8, 8, ROPS_FORMAT_INDEX8, NULL), ROPS_ERR_NULL_POINTER, "wrap null out");
    expect(rops_surface_new(8, 8, ROPS_FORMAT_INDEX8, NULL), ROPS_ERR_NULL_POINTER, "new null out");
    expect(rops_fill(NULL, all, 1), ROPS_ERR_NULL_POINTER, "fill null");
    expect(rops_copy(NULL, all, s, 0, 0, NULL), ROPS_ERR_NULL_POINTER, "copy null src");
    expect(rops_copy(s, all, NULL, 0, 0, NULL), ROPS_ERR_NULL_POINTER, "copy null dst");
    expect(rops_fill_pattern(s, all, NULL, 0xf0, ~0u), ROPS_ERR_NULL_POINTER, "null brush");
    RopsBrush tile_null = {ROPS_BRUSH_TILE, 0, 0, 0, NULL, 0, 0, NULL, 0};
    expect(rops_fill_pattern(s, all, &tile_null, 0xf0, ~0u), ROPS_ERR_NULL_POINTER, "tile brush without surface");
    expect(rops_expand_mono(t, all, s, 0, 0, NULL), ROPS_ERR_NULL_POINTER, "null mono options");
    expect(rops_expand_mono_many(t, NULL, 3, s, &mo), ROPS_ERR_NULL_POINTER, "null glyphs");
    expect(rops_expand_mono_many(t, NULL, 0, s, &mo), ROPS_OK, "no glyphs");
    expect(rops_copy_in(NULL, 64, NULL, all, NULL, 0, 0, NULL), ROPS_ERR_NULL_POINTER, "copy_in nulls");
    expect(rops_surface_info(s, NULL), ROPS_ERR_NULL_POINTER, "info null");
    expect(rops_surface_pixel(NULL, 0, 0, NULL), ROPS_ERR_NULL_POINTER, "pixel null");
    RopsDrawState ds = rops_draw_state_default(8, 8);
    expect(rops_draw_triangles(s, NULL, NULL, 3, NULL, 0, &ds, NULL, NULL, NULL), ROPS_ERR_NULL_POINTER,
           "draw null vertices");
    expect(rops_draw_triangles(s, NULL, NULL, 0, NULL, 0, NULL, NULL, NULL, NULL), ROPS_ERR_NULL_POINTER,
           "draw null state");
    expect(rops_texture_from_surface(NULL, 0, NULL), ROPS_ERR_NULL_POINTER, "texture null");
    expect(rops_depth_clear(NULL, 1.0f, 0), ROPS_ERR_NULL_POINTER, "depth clear null");
    rops_surface_free(NULL);
    rops_texture_free(NULL);
    rops_depth_free(NULL);

    /* Unknown enum values. */
    RopsSurface *bad = NULL;
    expect(rops_surface_wrap(mem, 64, 8, 8, 8, 17, &bad), ROPS_ERR_INVALID_ENUM, "format 17");
    expect(rops_surface_new(8, 8, 0xffffffffu, &bad), ROPS_ERR_INVALID_ENUM, "format ~0");
    CHECK(bad == NULL, "a surface came back from a failed call");
    expect(rops_fill_rop(s, all, 1, 16, ~0u), ROPS_ERR_INVALID_ENUM, "rop 16");
    o.walk = 3;
    expect(rops_copy(s, all, s, 1, 1, &o), ROPS_ERR_INVALID_ENUM, "walk 3");
    o = rops_blit_options_default();
    o.key_rule = 7;
    expect(rops_copy(s, all, s, 1, 1, &o), ROPS_ERR_INVALID_ENUM, "key rule 7");
    o = rops_blit_options_default();
    RopsBrush brush9 = {9, 0, 0, 0, NULL, 0, 0, NULL, 0};
    expect(rops_fill_pattern(s, all, &brush9, 0xf0, ~0u), ROPS_ERR_INVALID_ENUM, "brush kind 9");
    RopsRegion reg = {0, 5, 8, 8, 8, ROPS_FORMAT_INDEX8, 0};
    expect(rops_copy_in(mem, sizeof mem, &reg, all, &reg, 0, 0, NULL), ROPS_ERR_INVALID_ENUM, "anchor 5");
    ds.blend = 4;
    expect(rops_draw_triangles(s, NULL, NULL, 0, NULL, 0, &ds, NULL, NULL, NULL), ROPS_ERR_INVALID_ENUM, "blend 4");
    ds = rops_draw_state_default(8, 8);
    ds.depth_test = 1;
    ds.depth_func = 8;
    expect(rops_draw_triangles(s, NULL, NULL, 0, NULL, 0, &ds, NULL, NULL, NULL), ROPS_ERR_INVALID_ENUM, "compare 8");
    ds = rops_draw_state_default(8, 8);
    ds.alpha_test = 1;
    ds.alpha_func = 8;
    expect(rops_draw_triangles(s, NULL, NULL, 0, NULL, 0, &ds, NULL, NULL, NULL), ROPS_ERR_INVALID_ENUM,
           "alpha compare 8");
    ds = rops_draw_state_default(8, 8);
    expect(rops_depth_new(8, 8, 3, 0, (RopsDepth **)&bad), ROPS_ERR_INVALID_ENUM, "depth format 3");
    expect(rops_texture_from_surface(s, 3, (RopsTexture **)&bad), ROPS_ERR_INVALID_ENUM, "mipmaps 3");
    CHECK(rops_format_bits_per_pixel(99) == 0, "bits of format 99");
    CHECK(rops_rop_to_rop3(16) == 0, "rop3 of rop 16");
    RopsRop rop;
    expect(rops_rop_from_cirrus(0x42, &rop), ROPS_ERR_UNKNOWN_ROP, "cirrus 0x42");

    /* Sizes, strides and lengths that overflow or do not fit. */
    expect(rops_surface_wrap(mem, sizeof mem, 0, 8, 8, ROPS_FORMAT_INDEX8, &bad), ROPS_ERR_ZERO_SIZE, "zero width");
    expect(rops_surface_wrap(mem, sizeof mem, 8, 8, 4, ROPS_FORMAT_INDEX8, &bad), ROPS_ERR_STRIDE_TOO_SMALL,
           "short stride");
    expect(rops_surface_wrap(mem, sizeof mem, 16, 17, 16, ROPS_FORMAT_INDEX8, &bad), ROPS_ERR_BUFFER_TOO_SHORT,
           "short buffer");
    expect(rops_surface_wrap(mem, SIZE_MAX, 8, 8, 8, ROPS_FORMAT_INDEX8, &bad), ROPS_ERR_OVERFLOW, "len SIZE_MAX");
    RopsStatus huge = rops_surface_wrap(mem, sizeof mem, 8, 0xffffffffu, SIZE_MAX / 2, ROPS_FORMAT_INDEX8, &bad);
    CHECK(huge == ROPS_ERR_TOO_LARGE || huge == ROPS_ERR_OVERFLOW, "huge surface: %d", huge);
    expect(rops_surface_new(0xffffffffu, 0xffffffffu, ROPS_FORMAT_ARGB8888, &bad), ROPS_ERR_TOO_LARGE, "huge new");
    CHECK(bad == NULL, "a surface came back from a failed call");
    RopsGlyph g = {{0, 0, 8, 8}, 0, 0};
    expect(rops_expand_mono_many(t, &g, SIZE_MAX, s, &mo), ROPS_ERR_OVERFLOW, "glyph count SIZE_MAX");
    RopsVertex v = {{0, 0, 0, 1}, {0, 0}, {1, 1, 1, 1}};
    expect(rops_draw_triangles(s, NULL, &v, SIZE_MAX / 8, NULL, 0, &ds, NULL, NULL, NULL), ROPS_ERR_OVERFLOW,
           "vertex count");
    uint32_t pal[2] = {0, 0xffffff};
    o.palette = pal;
    o.palette_len = SIZE_MAX;
    expect(rops_copy(s, all, s, 0, 0, &o), ROPS_ERR_OVERFLOW, "palette length");
    o = rops_blit_options_default();
    reg.anchor = ROPS_ANCHOR_LAST_BYTE;
    reg.address = 10;
    expect(rops_copy_in(mem, sizeof mem, &reg, all, &reg, 0, 0, NULL), ROPS_ERR_BUFFER_TOO_SHORT, "region before memory");
    reg.anchor = ROPS_ANCHOR_FIRST_BYTE;
    reg.address = SIZE_MAX - 4;
    RopsStatus past = rops_copy_in(mem, sizeof mem, &reg, all, &reg, 0, 0, NULL);
    CHECK(past == ROPS_ERR_OVERFLOW || past == ROPS_ERR_BUFFER_TOO_SHORT, "region past memory: %d", past);

    /* Library errors come through with their codes. */
    expect(rops_expand_mono(s, all, s, 0, 0, &mo), ROPS_ERR_NOT_MONO, "expanding 8 bpp");
    RopsSurface *rgba = NULL;
    expect(rops_surface_new(4, 4, ROPS_FORMAT_RGBA8888, &rgba), ROPS_OK, "rgba");
    expect(rops_copy(s, all, rgba, 0, 0, NULL), ROPS_ERR_MISSING_PALETTE, "index8 to rgba without palette");
    o.plane_mask = 0;
    expect(rops_copy(s, all, rgba, 0, 0, &o), ROPS_ERR_MISSING_PALETTE, "plane mask 0, still reported");
    o = rops_blit_options_default();
    RopsBrush stip = {ROPS_BRUSH_STIPPLE, 1, 0, 1, t, 0, 0, NULL, 0};
    expect(rops_fill_pattern(s, all, &stip, 0xcc, ~0u), ROPS_ERR_TRANSPARENT_STIPPLE, "transparent stipple, copy");

    /* Rectangles past the surface clip; negative sizes cannot be spelled. */
    RopsRect wild = {-2147483647 - 1, -2147483647 - 1, 0xffffffffu, 0xffffffffu};
    expect(rops_fill(s, wild, 7), ROPS_OK, "a huge rectangle clips");
    uint32_t px = 0;
    expect(rops_surface_pixel(s, 7, 7, &px), ROPS_OK, "pixel");
    CHECK(px == 7, "corner pixel %u after the clipped fill", px);
    expect(rops_surface_pixel(s, 8, 0, &px), ROPS_ERR_EMPTY_RECT, "pixel outside");
    expect(rops_copy(s, wild, s, 2147483647, -5, NULL), ROPS_OK, "a copy to far away clips");
    RopsRect e[4];
    size_t n = 9;
    expect(rops_copy_exposing(s, (RopsRect){4, 4, 8, 8}, s, 0, 0, NULL, e, &n), ROPS_OK, "exposing");
    CHECK(n == 2, "%zu exposed rectangles, expected 2 (right and below)", n);
    RopsSurfaceInfo info;
    expect(rops_surface_info(s, &info), ROPS_OK, "info");
    CHECK(info.data == mem && info.width == 8 && info.stride == 8 && info.format == ROPS_FORMAT_INDEX8, "info");
    rops_surface_free(rgba);
    rops_surface_free(s);
    rops_surface_free(t);
    printf("hostile arguments: checked\n");
}

/* ---- Glyph batches, ternary blits and exposures, against their singles. */

static void batches(void) {
    enum { W = 64, H = 32 };
    /* A 1 bpp font of eight 8x8 glyphs, and random text drawn two ways. */
    uint8_t font[8 * 8];
    for (size_t i = 0; i < sizeof font; i++) font[i] = (uint8_t)next();
    RopsSurface *f = NULL, *one = NULL, *many = NULL;
    expect(rops_surface_wrap(font, sizeof font, 8, 64, 1, ROPS_FORMAT_INDEX1_MSB, &f), ROPS_OK, "font");
    expect(rops_surface_new(W, H, ROPS_FORMAT_RGB565_LE, &one), ROPS_OK, "one");
    expect(rops_surface_new(W, H, ROPS_FORMAT_RGB565_LE, &many), ROPS_OK, "many");
    RopsGlyph text[40];
    for (int i = 0; i < 40; i++) {
        text[i] = (RopsGlyph){{0, (int32_t)(8 * pick(8)), 8, 8}, (int32_t)pick(W) - 4, (int32_t)pick(H) - 4};
    }
    for (int transparent = 0; transparent < 2; transparent++) {
        RopsMonoOptions mo = {0xf800, 0x001f, (uint32_t)transparent, 6, 0xffffffffu, 0};
        for (int i = 0; i < 40; i++)
            expect(rops_expand_mono(f, text[i].src, one, text[i].dst_x, text[i].dst_y, &mo), ROPS_OK, "glyph");
        expect(rops_expand_mono_many(f, text, 40, many, &mo), ROPS_OK, "glyphs");
    }
    RopsSurfaceInfo a, b;
    rops_surface_info(one, &a);
    rops_surface_info(many, &b);
    CHECK(memcmp(a.data, b.data, a.len) == 0, "a glyph batch differs from its glyphs drawn one by one");

    /* ROP3 0xCC is the source copy, 0x66 source xor destination. */
    expect(rops_copy_rop3(many, (RopsRect){3, 2, 40, 20}, one, 10, 5, NULL, 0xcc, NULL), ROPS_ERR_NULL_POINTER,
           "rop3 without a brush");
    RopsBrush solid = {ROPS_BRUSH_SOLID, 0x1234, 0, 0, NULL, 0, 0, NULL, 0};
    expect(rops_copy_rop3(many, (RopsRect){3, 2, 40, 20}, one, 10, 5, &solid, 0xcc, NULL), ROPS_OK, "rop3 copy");
    RopsSurface *ref = NULL;
    expect(rops_surface_new(W, H, ROPS_FORMAT_RGB565_LE, &ref), ROPS_OK, "ref");
    RopsSurfaceInfo r;
    rops_surface_info(ref, &r);
    memcpy(r.data, b.data, b.len);
    expect(rops_copy(many, (RopsRect){3, 2, 40, 20}, many, 10, 5, NULL), ROPS_OK, "copy onto itself");
    rops_surface_info(one, &a);
    for (size_t y = 5; y < 25; y++)
        CHECK(memcmp(a.data + y * a.stride + 20, b.data + y * b.stride + 20, 80) == 0, "ROP3 0xCC row %zu", y);
    expect(rops_copy_rop3(ref, (RopsRect){0, 0, W, H}, ref, 0, 0, &solid, 0x66, NULL), ROPS_OK, "rop3 xor self");
    int zero = 1;
    for (size_t i = 0; i < r.len; i++) zero &= r.data[i] == 0;
    CHECK(zero, "a surface xored with itself by ROP3 0x66 is not zero");

    /* rops_exposed gives what rops_copy_exposing reports. */
    RopsRect e1[4], e2[4];
    size_t n1 = 0, n2 = 0;
    for (int i = 0; i < 200; i++) {
        RopsRect sr = {(int32_t)pick(80) - 20, (int32_t)pick(60) - 20, (uint32_t)pick(70), (uint32_t)pick(50)};
        int32_t dx = (int32_t)pick(80) - 20, dy = (int32_t)pick(60) - 20;
        expect(rops_copy_exposing(ref, sr, one, dx, dy, NULL, e1, &n1), ROPS_OK, "copy_exposing");
        expect(rops_exposed(sr, W, H, dx, dy, W, H, e2, &n2), ROPS_OK, "exposed");
        CHECK(n1 == n2 && memcmp(e1, e2, n1 * sizeof e1[0]) == 0, "exposures differ at case %d", i);
        for (size_t k = 0; k < n2; k++)
            CHECK(e2[k].w > 0 && e2[k].h > 0 && e2[k].x >= 0 && e2[k].y >= 0 && e2[k].x + (int64_t)e2[k].w <= W &&
                      e2[k].y + (int64_t)e2[k].h <= H,
                  "exposure %zu outside the destination at case %d", k, i);
    }
    rops_surface_free(f);
    rops_surface_free(one);
    rops_surface_free(many);
    rops_surface_free(ref);
    printf("glyph batches, ROP3 and exposures checked\n");
}

/* ---- A textured quad and a depth test, against what they must give. --- */

static void draw(void) {
    enum { W = 16, H = 12 };
    RopsSurface *tex_src = NULL, *fb = NULL;
    expect(rops_surface_new(W, H, ROPS_FORMAT_RGBA8888, &tex_src), ROPS_OK, "texture surface");
    expect(rops_surface_new(W, H, ROPS_FORMAT_RGBA8888, &fb), ROPS_OK, "target");
    for (uint32_t y = 0; y < H; y++)
        for (uint32_t x = 0; x < W; x++) {
            uint32_t c = 0xff000000u | (x * 16u) | (y * 20u) << 8 | ((x ^ y) * 7u) << 16;
            expect(rops_fill(tex_src, (RopsRect){(int32_t)x, (int32_t)y, 1, 1}, c), ROPS_OK, "texel");
        }
    RopsTexture *tex = NULL;
    expect(rops_texture_from_surface(tex_src, ROPS_MIPMAPS_BOX, &tex), ROPS_OK, "texture");
    /* A quad over the whole viewport, uv 0..1 over it: with NEAREST every
     * pixel centre lands on its own texel's centre, so the target is the
     * texture. uv (0, 0) is the top-left texel; clip y = +1 the top row. */
    RopsVertex q[6] = {
        {{-1, 1, 0, 1}, {0, 0}, {0}}, {{-1, -1, 0, 1}, {0, 1}, {0}}, {{1, -1, 0, 1}, {1, 1}, {0}},
        {{-1, 1, 0, 1}, {0, 0}, {0}}, {{1, -1, 0, 1}, {1, 1}, {0}},  {{1, 1, 0, 1}, {1, 0}, {0}},
    };
    RopsDrawState ds = rops_draw_state_default(W, H);
    RopsSampler smp = rops_sampler_default();
    smp.min_filter = smp.mag_filter = ROPS_FILTER_NEAREST;
    RopsDrawStats st;
    expect(rops_draw_triangles(fb, NULL, q, 6, NULL, 0, &ds, tex, &smp, &st), ROPS_OK, "textured quad");
    CHECK(st.triangles == 2 && st.fragments == W * H, "stats %llu %llu", (unsigned long long)st.triangles,
          (unsigned long long)st.fragments);
    RopsSurfaceInfo a, b;
    rops_surface_info(tex_src, &a);
    rops_surface_info(fb, &b);
    CHECK(memcmp(a.data, b.data, (size_t)W * H * 4) == 0, "the nearest-sampled quad is not the texture");

    /* Two flat quads, the far one drawn last, under LESS: the near one wins
     * everywhere they overlap; then with the test off the far one does. */
    RopsDepth *depth = NULL;
    expect(rops_depth_new(W, H, ROPS_DEPTH_D24S8, 1, &depth), ROPS_OK, "depth");
    RopsVertex quad[6];
    uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    float corners[4][2] = {{-1, 1}, {-1, -1}, {1, -1}, {1, 1}};
    ds.depth_test = 1;
    for (int pass = 0; pass < 2; pass++) {
        float z = pass == 0 ? -0.5f : 0.5f, red = pass == 0 ? 1.0f : 0.0f;
        for (int i = 0; i < 4; i++)
            quad[i] = (RopsVertex){{corners[i][0], corners[i][1], z, 1}, {0, 0}, {red, 0, 1 - red, 1}};
        expect(rops_draw_triangles(fb, depth, quad, 4, idx, 6, &ds, NULL, NULL, &st), ROPS_OK, "depth pass");
    }
    uint32_t px;
    for (uint32_t y = 0; y < H; y++)
        for (uint32_t x = 0; x < W; x++) {
            rops_surface_pixel(fb, x, y, &px);
            CHECK(px == 0xff0000ffu, "pixel (%u, %u) is %08x, the near red quad's is ff0000ff", x, y, px);
        }
    CHECK(st.fragments == W * H, "the far quad shaded %llu", (unsigned long long)st.fragments);

    /* A green quad of alpha 0.25 over the red one: the alpha test GREATER
     * 0.5 discards every fragment, LESS 0.5 lets every one through. */
    ds.depth_test = 0;
    ds.alpha_test = 1;
    for (int pass = 0; pass < 2; pass++) {
        ds.alpha_func = pass == 0 ? 4 : 1; /* GREATER, then LESS */
        ds.alpha_ref = 0.5f;
        for (int i = 0; i < 4; i++)
            quad[i] = (RopsVertex){{corners[i][0], corners[i][1], 0, 1}, {0, 0}, {0, 1, 0, 0.25f}};
        expect(rops_draw_triangles(fb, NULL, quad, 4, idx, 6, &ds, NULL, NULL, &st), ROPS_OK, "alpha pass");
        uint32_t want = pass == 0 ? 0xff0000ffu : 0x4000ff00u;
        for (uint32_t y = 0; y < H; y++)
            for (uint32_t x = 0; x < W; x++) {
                rops_surface_pixel(fb, x, y, &px);
                CHECK(px == want, "alpha test pass %d: pixel (%u, %u) is %08x, not %08x", pass, x, y, px, want);
            }
    }
    rops_depth_free(depth);
    rops_texture_free(tex);
    rops_surface_free(tex_src);
    rops_surface_free(fb);
    printf("3D: textured quad, depth test and alpha test checked\n");
}

int main(int argc, char **argv) {
    long cases = argc > 1 ? strtol(argv[1], NULL, 10) : 12000;
    printf("rasterops %s through its C header\n", rops_version());
    byte_walk(cases);
    refused();
    hostile();
    batches();
    draw();
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("all checks passed\n");
    return 0;
}
