/**
 * @file test_controllers.c
 * @brief Runs the fixed-point controllers against the shared vector files.
 *
 * Usage: test_controllers adrc|pid|absmotion FILE.csv
 * The same files are read by tests/test_fxcontrol.py through cffi (which also
 * checks the batch calls' output buffers against a sentinel past the end).
 * Every output and state of every sample must match bit for bit. Prints
 * "N passed, N failed" (one per sample) and exits non-zero on any mismatch.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mrs/absmotion.h"
#include "mrs/adrc.h"
#include "mrs/pid.h"

#define MAX_COEFS 16
#define MAX_COLS 8

typedef struct {
    char name[24];
    long long a;
    long long b;
} named_t;

static named_t g_coefs[MAX_COEFS];
static int g_ncoefs;

static int coef_get(const char *name, mrs_coef_t *out)
{
    for (int i = 0; i < g_ncoefs; i++) {
        if (strcmp(g_coefs[i].name, name) == 0) {
            out->m = (int32_t)g_coefs[i].a;
            out->sh = (uint32_t)g_coefs[i].b;
            return 0;
        }
    }
    fprintf(stderr, "missing coefficient %s\n", name);
    return -1;
}

static int int_get(const char *name, int32_t *out)
{
    for (int i = 0; i < g_ncoefs; i++) {
        if (strcmp(g_coefs[i].name, name) == 0) {
            *out = (int32_t)g_coefs[i].a;
            return 0;
        }
    }
    fprintf(stderr, "missing integer %s\n", name);
    return -1;
}

/* Reads the coefficient lines; returns the file positioned after the header row. */
static FILE *open_vectors(const char *path, int *ncols)
{
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        perror(path);
        return NULL;
    }
    char line[512];
    g_ncoefs = 0;
    while (fgets(line, sizeof line, f) != NULL) {
        if (strncmp(line, "#coef ", 6) == 0 || strncmp(line, "#int ", 5) == 0) {
            if (g_ncoefs >= MAX_COEFS) {
                fprintf(stderr, "%s: too many coefficients\n", path);
                fclose(f);
                return NULL;
            }
            named_t *c = &g_coefs[g_ncoefs];
            c->b = 0;
            const int want = (line[1] == 'c') ? 3 : 2;
            const int got = (want == 3) ? sscanf(line + 6, "%23s %lld %lld", c->name, &c->a, &c->b)
                                        : sscanf(line + 5, "%23s %lld", c->name, &c->a);
            if (got != want) {
                fprintf(stderr, "%s: malformed line: %s", path, line);
                fclose(f);
                return NULL;
            }
            g_ncoefs++;
        } else if (line[0] != '#') {
            int commas = 0;
            for (const char *p = line; *p != '\0'; p++) {
                commas += (*p == ',') ? 1 : 0;
            }
            *ncols = commas + 1;
            return f; /* the header row */
        }
    }
    fprintf(stderr, "%s: no data\n", path);
    fclose(f);
    return NULL;
}

static int read_row(FILE *f, long long *v, int ncols)
{
    char line[512];
    if (fgets(line, sizeof line, f) == NULL) {
        return 0;
    }
    char *p = line;
    for (int i = 0; i < ncols; i++) {
        char *end;
        v[i] = strtoll(p, &end, 10);
        if (end == p) {
            return -1;
        }
        p = (*end == ',') ? end + 1 : end;
    }
    return 1;
}

static long g_pass, g_fail;

static void check(long row, const char *what, long long got, long long want)
{
    if (got != want) {
        if (g_fail < 10) {
            fprintf(stderr, "row %ld: %s = %lld, expected %lld\n", row, what, got, want);
        }
        g_fail++;
    }
}

static int run_adrc(FILE *f)
{
    mrs_adrc_coeffs_t c;
    if (coef_get("l1", &c.l1) || coef_get("l2", &c.l2) || coef_get("l3", &c.l3) || coef_get("kp", &c.kp) ||
        coef_get("kd", &c.kd) || coef_get("u_to_force", &c.u_to_force) || coef_get("force_to_u", &c.force_to_u) ||
        int_get("f_max", &c.f_max)) {
        return -1;
    }
    mrs_adrc_t s;
    mrs_adrc_reset(&s);
    long long v[MAX_COLS];
    long row = 0;
    int r;
    while ((r = read_row(f, v, 7)) == 1) {
        row++;
        const long before = g_fail;
        const int32_t out = mrs_adrc_update(&s, &c, (int32_t)v[0], (int32_t)v[1]);
        check(row, "f_out", out, v[3]);
        mrs_adrc_predict(&s, &c, (int32_t)v[2]);
        check(row, "xi1", s.xi1, v[4]);
        check(row, "xi2", s.xi2, v[5]);
        check(row, "xi3", s.xi3, v[6]);
        if (g_fail == before) {
            g_pass++;
        }
    }
    return r;
}

static int run_pid(FILE *f)
{
    mrs_pid_coeffs_t c;
    if (coef_get("c_p", &c.c_p) || coef_get("c_i", &c.c_i) || coef_get("c_d", &c.c_d) ||
        coef_get("c_filt", &c.c_filt) || coef_get("c_aw", &c.c_aw) || int_get("f_max", &c.f_max)) {
        return -1;
    }
    mrs_pid_t s;
    mrs_pid_reset(&s);
    long long v[MAX_COLS];
    long row = 0;
    int r;
    while ((r = read_row(f, v, 5)) == 1) {
        row++;
        const long before = g_fail;
        check(row, "f_out", mrs_pid_update(&s, &c, (int32_t)v[0]), v[2]);
        mrs_pid_commit(&s, &c, (int32_t)v[1]);
        check(row, "f_i", s.f_i, v[3]);
        check(row, "dq", s.dq, v[4]);
        if (g_fail == before) {
            g_pass++;
        }
    }
    return r;
}

static int run_absmotion(FILE *f)
{
    mrs_absmotion_coeffs_t c;
    if (coef_get("e", &c.e) || coef_get("g_a", &c.g_a) || coef_get("g_v", &c.g_v)) {
        return -1;
    }
    mrs_absmotion_t s;
    mrs_absmotion_reset(&s);
    long long v[MAX_COLS];
    long row = 0;
    int r;
    while ((r = read_row(f, v, 5)) == 1) {
        row++;
        const long before = g_fail;
        mrs_absmotion_update(&s, &c, (int32_t)v[0], (int32_t)v[1]);
        check(row, "v0", s.v0, v[2]);
        check(row, "vs", s.vs, v[3]);
        check(row, "zs", s.zs, v[4]);
        if (g_fail == before) {
            g_pass++;
        }
    }
    return r;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s adrc|pid|absmotion FILE.csv\n", argv[0]);
        return 2;
    }
    int ncols = 0;
    FILE *f = open_vectors(argv[2], &ncols);
    if (f == NULL) {
        return 2;
    }
    int r;
    if (strcmp(argv[1], "adrc") == 0 && ncols == 7) {
        r = run_adrc(f);
    } else if (strcmp(argv[1], "pid") == 0 && ncols == 5) {
        r = run_pid(f);
    } else if (strcmp(argv[1], "absmotion") == 0 && ncols == 5) {
        r = run_absmotion(f);
    } else {
        fprintf(stderr, "%s: unknown kind '%s' or wrong column count %d\n", argv[2], argv[1], ncols);
        fclose(f);
        return 2;
    }
    fclose(f);
    if (r < 0) {
        fprintf(stderr, "%s: malformed row or missing coefficient\n", argv[2]);
        return 2;
    }
    if (g_pass + g_fail == 0) {
        fprintf(stderr, "%s: no samples\n", argv[2]);
        return 2;
    }
    printf("%ld passed, %ld failed\n", g_pass, g_fail);
    return g_fail == 0 ? 0 : 1;
}
