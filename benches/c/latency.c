/* The cost of one mf_controller_update from C, call by call, over a million
 * calls: median, 99.9th percentile and slowest, each call timed with
 * clock_gettime(CLOCK_MONOTONIC) around it (the two clock reads alone are
 * printed first; they are included in every figure).
 *
 *     cargo build --release --lib
 *     cc -O2 -std=c99 -I include benches/c/latency.c -L target/release -lmotionforce \
 *        -Wl,-rpath,target/release -o latency && ./latency python/motionforce/scenarios
 */
#define _POSIX_C_SOURCE 199309L
#include "motionforce.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define CALLS 1000000

static uint64_t now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static int by_value(const void *a, const void *b) {
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

static void report(const char *what, uint64_t *ns, size_t k) {
    qsort(ns, k, sizeof *ns, by_value);
    printf("%-44s median %6llu ns   p99.9 %6llu ns   max %8llu ns\n", what,
           (unsigned long long)ns[k / 2], (unsigned long long)ns[(size_t)((k - 1) * 0.999)],
           (unsigned long long)ns[k - 1]);
}

static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = malloc((size_t)len + 1);
    if (text && fread(text, 1, (size_t)len, f) != (size_t)len) text[0] = '\0';
    if (text) text[len] = '\0';
    fclose(f);
    return text;
}

static int bench(const char *dir, const char *name, const double *q, const double *qdot,
                 const double *lam, uint64_t *ns) {
    char path[1024], err[512];
    snprintf(path, sizeof path, "%s/%s.toml", dir, name);
    char *toml = read_file(path);
    if (!toml) return 1;
    mf_controller *c = mf_controller_new(toml, err, sizeof err);
    free(toml);
    if (!c) {
        fprintf(stderr, "%s: %s\n", name, err);
        return 1;
    }
    mf_sizes s;
    mf_controller_sizes(c, &s);
    double tau[8];
    for (size_t k = 0; k < CALLS; k++) {
        uint64_t start = now_ns();
        int rc = mf_controller_update(c, (double)k * 1e-3, 1e-3, q, s.n, qdot, s.n, lam, s.c, tau,
                                      s.m);
        ns[k] = now_ns() - start;
        if (rc < 0) return 1;
    }
    char what[128];
    snprintf(what, sizeof what, "%s: mf_controller_update", name);
    report(what, ns, CALLS);
    mf_controller_free(c);
    return 0;
}

int main(int argc, char **argv) {
    const char *dir = argc > 1 ? argv[1] : "python/motionforce/scenarios";
    uint64_t *ns = malloc(CALLS * sizeof *ns);
    if (!ns) return 2;
    for (size_t k = 0; k < CALLS; k++) {
        uint64_t start = now_ns();
        ns[k] = now_ns() - start;
    }
    report("two clock reads (included below)", ns, CALLS);
    const double arm_q[2] = {1.0, 1.5707963267948966}, arm_qd[2] = {0.3, 0.0}, arm_lam[1] = {10.0};
    const double cart_q[3] = {0.0, 4.0, 0.785}, cart_qd[3] = {0.0, 0.0, 0.0}, cart_lam[1] = {0.0};
    if (bench(dir, "paper-holonomic", arm_q, arm_qd, arm_lam, ns)) return 1;
    if (bench(dir, "paper-nonholonomic", cart_q, cart_qd, cart_lam, ns)) return 1;
    free(ns);
    return 0;
}
