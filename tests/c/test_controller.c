/* The C interface driven from C: tests/capi.rs compiles this against the
 * built library, runs it and compares what it prints with the Rust API's
 * torques for the same inputs, bit for bit.
 *
 *     test_controller CONFIG.toml INPUTS.txt [update]
 *
 * Each line of INPUTS.txt holds t, period, q (n), qdot (n) and lam (c) as the
 * hexadecimal bits of doubles. For each line it prints "tau" and the torque's
 * bits: even lines through mf_controller_update, odd lines through
 * mf_controller_torque (twice, which must agree) then mf_controller_advance;
 * with "update", every line through mf_controller_update.
 * Then the states ("state"), and "check NAME CODE" for the error paths. */
#include "motionforce.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double from_bits(uint64_t b) {
    double x;
    memcpy(&x, &b, sizeof x);
    return x;
}

static uint64_t to_bits(double x) {
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    return b;
}

static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = malloc((size_t)len + 1);
    if (text && fread(text, 1, (size_t)len, f) != (size_t)len) {
        free(text);
        text = NULL;
    }
    if (text) text[len] = '\0';
    fclose(f);
    return text;
}

static int read_doubles(FILE *f, double *out, size_t k) {
    for (size_t i = 0; i < k; i++) {
        uint64_t b;
        if (fscanf(f, "%" SCNx64, &b) != 1) return 0;
        out[i] = from_bits(b);
    }
    return 1;
}

static void print_bits(const char *tag, const double *v, size_t k) {
    printf("%s", tag);
    for (size_t i = 0; i < k; i++) printf(" %016" PRIx64, to_bits(v[i]));
    printf("\n");
}

static void check(const char *name, int code) { printf("check %s %d\n", name, code); }

int main(int argc, char **argv) {
    if (argc != 3 && !(argc == 4 && strcmp(argv[3], "update") == 0)) {
        fprintf(stderr, "usage: %s CONFIG.toml INPUTS.txt [update]\n", argv[0]);
        return 2;
    }
    int every_update = argc == 4;
    char err[512];
    char *toml = read_file(argv[1]);
    if (!toml) {
        fprintf(stderr, "cannot read %s\n", argv[1]);
        return 2;
    }
    mf_controller *ctrl = mf_controller_new(toml, err, sizeof err);
    if (!ctrl) {
        fprintf(stderr, "mf_controller_new: %s\n", err);
        return 1;
    }
    mf_sizes s;
    if (mf_controller_sizes(ctrl, &s) != MF_OK) return 1;
    printf("sizes %zu %zu %zu %zu\n", s.n, s.m, s.r, s.c);

    /* Every buffer of the loop is allocated before it starts. */
    double *q = calloc(s.n, sizeof *q), *qdot = calloc(s.n, sizeof *qdot);
    double *lam = calloc(s.c + 1, sizeof *lam), *tau = calloc(s.m, sizeof *tau);
    double *again = calloc(s.m, sizeof *again), *e_int = calloc(s.c + 1, sizeof *e_int);
    double c_hat[5];
    FILE *in = fopen(argv[2], "r");
    if (!in || !q || !qdot || !lam || !tau || !again || !e_int) return 2;
    double tp[2];
    for (long line = 0; read_doubles(in, tp, 2); line++) {
        if (!read_doubles(in, q, s.n) || !read_doubles(in, qdot, s.n) ||
            !read_doubles(in, lam, s.c))
            return 2;
        int rc;
        if (every_update || line % 2 == 0) {
            rc = mf_controller_update(ctrl, tp[0], tp[1], q, s.n, qdot, s.n, lam, s.c, tau, s.m);
        } else {
            rc = mf_controller_torque(ctrl, tp[0], q, s.n, qdot, s.n, lam, s.c, tau, s.m);
            int rc2 = mf_controller_torque(ctrl, tp[0], q, s.n, qdot, s.n, lam, s.c, again, s.m);
            if (rc2 != rc || memcmp(tau, again, s.m * sizeof *tau) != 0) {
                fprintf(stderr, "line %ld: two torques differ\n", line);
                return 1;
            }
            if (rc >= 0) rc = mf_controller_advance(ctrl, tp[1]);
        }
        if (rc < 0) {
            mf_controller_last_error(ctrl, err, sizeof err);
            fprintf(stderr, "line %ld: status %d: %s\n", line, rc, err);
            return 1;
        }
        print_bits("tau", tau, s.m);
    }
    fclose(in);
    if (mf_controller_state(ctrl, e_int, s.c, c_hat, 5) != MF_OK) return 1;
    print_bits("state", e_int, s.c);
    print_bits("c_hat", c_hat, 5);

    /* The error paths: each a distinct code, nothing written, a message. */
    double t = 0.5, period = 1e-3;
    memcpy(again, tau, s.m * sizeof *tau);
    check("null", mf_controller_update(NULL, t, period, q, s.n, qdot, s.n, lam, s.c, tau, s.m));
    check("null_q", mf_controller_update(ctrl, t, period, NULL, s.n, qdot, s.n, lam, s.c, tau, s.m));
    check("size_q", mf_controller_update(ctrl, t, period, q, s.n - 1, qdot, s.n, lam, s.c, tau, s.m));
    check("size_tau", mf_controller_torque(ctrl, t, q, s.n, qdot, s.n, lam, s.c, tau, s.m + 1));
    double keep = q[0];
    q[0] = NAN;
    check("nan_q", mf_controller_update(ctrl, t, period, q, s.n, qdot, s.n, lam, s.c, tau, s.m));
    q[0] = keep;
    check("inf_t", mf_controller_torque(ctrl, INFINITY, q, s.n, qdot, s.n, lam, s.c, tau, s.m));
    check("bad_period", mf_controller_update(ctrl, t, -1.0, q, s.n, qdot, s.n, lam, s.c, tau, s.m));
    check("untouched", memcmp(tau, again, s.m * sizeof *tau) == 0);
    check("message", mf_controller_last_error(ctrl, err, sizeof err) > 0 && strstr(err, "period"));
    check("advance_alone", mf_controller_advance(ctrl, period));
    check("torque", mf_controller_torque(ctrl, t, q, s.n, qdot, s.n, lam, s.c, tau, s.m));
    check("advance", mf_controller_advance(ctrl, period));
    check("advance_twice", mf_controller_advance(ctrl, period));
    check("set", mf_controller_set(ctrl, "controller.rho", "[4.0]"));
    check("set_bad", mf_controller_set(ctrl, "controller.rho", "[-4.0]"));
    check("set_plant", mf_controller_set(ctrl, "plant.m1", "2.0"));
    uint64_t saturations = 99;
    check("saturations", mf_controller_saturations(ctrl, &saturations));
    check("saturations_value", (int)saturations);
    check("reset", mf_controller_reset(ctrl));
    double e_rate[8], c_rate[5];
    check("rates", mf_controller_rates(ctrl, t, q, s.n, qdot, s.n, lam, s.c, tau, s.m, e_rate,
                                       s.c, c_rate, 5));
    check("rates_size", mf_controller_rates(ctrl, t, q, s.n, qdot, s.n, lam, s.c, tau, s.m,
                                            e_rate, s.c + 1, c_rate, 5));
    check("new_bad", mf_controller_new("[controller]\nlaw = \"nope\"", err, sizeof err) == NULL &&
                         strlen(err) > 0);
    check("new_null", mf_controller_new(NULL, err, sizeof err) == NULL);
    check("version", strlen(mf_version()) > 0);
    mf_controller_free(ctrl);
    mf_controller_free(NULL);
    free(toml);
    free(q);
    free(qdot);
    free(lam);
    free(tau);
    free(again);
    free(e_int);
    printf("done\n");
    return 0;
}
