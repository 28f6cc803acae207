/**
 * @file test_controllers.c
 * @brief Runs the fixed-point controllers against the shared vector files.
 *
 * Usage: test_controllers adrc|pid|absmotion|controller|anfis|ecu|ecu-status|ecu-force|ecu-rx|ecu-control FILE.csv
 * (ecu-rx, ecu-control: the ecu run with the cost markers around the SENSOR frames' reception, or
 * around mrs_ecu_period alone; ecu-status, ecu-force: with them around the STATUS frame, or the FORCE
 * frame's reception and monitor check, instead of the period)
 * The same files are read by tests/firmware/test_fxcontrol.py through cffi (which also
 * checks the batch calls' output buffers against a sentinel past the end).
 * Every output and state of every sample must match bit for bit. Prints
 * "N passed, N failed" (one per sample) and exits non-zero on any mismatch.
 *
 * The same program runs on the emulated Cortex-M boards (firmware/port/mps2-an386,
 * reading the files over semihosting). Around the code under test of every
 * sample it calls mrs_mark_begin() and mrs_mark_end(): tools/target_cost.py
 * counts the instructions QEMU executes between the two.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mrs/absmotion.h"
#include "mrs/adrc.h"
#include "mrs/anfis.h"
#include "mrs/controller.h"
#include "mrs/ecu.h"
#include "mrs_anfis_lookup.h"
#include "mrs_anfis_model.h"
#include "mrs_frames.h"
#include "mrs/pid.h"
#ifdef MRS_TEST_SERVICE
#include "hal_host.h"
#include "mrs/service.h"
#endif

#define MAX_COEFS 112 /* 40 bytes each: 4.4 KiB of the M0+'s 16 KiB */
#define MAX_COLS 16

typedef struct {
    char name[32];
    int32_t a;
    int32_t b;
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

static int int_getu(const char *name, uint32_t *out)
{
    int32_t v = 0;
    const int r = int_get(name, &v);
    *out = (uint32_t)v;
    return r;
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
            long long a = 0;
            long long b = 0;
            const int want = (line[1] == 'c') ? 3 : 2;
            const int got = (want == 3) ? sscanf(line + 6, "%31s %lld %lld", c->name, &a, &b)
                                        : sscanf(line + 5, "%31s %lld", c->name, &a);
            c->a = (int32_t)a; /* every configuration value is a 32-bit field */
            c->b = (int32_t)b;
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

/* Instruction-count markers (see the file comment); empty, never inlined. */
void mrs_mark_begin(void);
void mrs_mark_end(void);
__attribute__((noinline)) void mrs_mark_begin(void)
{
    __asm__ volatile("" ::: "memory");
}
__attribute__((noinline)) void mrs_mark_end(void)
{
    __asm__ volatile("" ::: "memory");
}

static void check(long row, const char *what, long long got, long long want)
{
    if (got != want) {
        if (g_fail < 10) {
            fprintf(stderr, "row %ld: %s = %lld, expected %lld\n", row, what, got, want);
        }
        g_fail++;
    }
}

/*
 * One kind of vector file: its command-line word, its column count, what reads its coefficients and resets
 * the code under test (-1: a coefficient is missing), and what checks one sample (-1: a call failed, stop).
 * The state of each kind is static, as a firmware's state lives in .bss.
 */
typedef struct {
    const char *kind;
    int ncols;
    int (*setup)(void);
    int (*sample)(long row, const long long *v);
} runner_t;

/* Every sample row of the file through one runner: a row passes when none of its checks failed. */
static int run_rows(FILE *f, const runner_t *k)
{
    if (k->setup() != 0) {
        return -1;
    }
    long long v[MAX_COLS];
    long row = 0;
    int r;
    while ((r = read_row(f, v, k->ncols)) == 1) {
        row++;
        const long before = g_fail;
        if (k->sample(row, v) != 0) {
            return -1;
        }
        if (g_fail == before) {
            g_pass++;
        }
    }
    return r;
}

static mrs_adrc_coeffs_t g_adrc_c;
static mrs_adrc_t g_adrc;

static int setup_adrc(void)
{
    mrs_adrc_coeffs_t *c = &g_adrc_c;
    if (coef_get("l1", &c->l1) || coef_get("l2", &c->l2) || coef_get("l3", &c->l3) || coef_get("f_ep", &c->f_ep) ||
        coef_get("f_xi2", &c->f_xi2) || coef_get("f_xi3", &c->f_xi3) || coef_get("force_to_u", &c->force_to_u) ||
        int_getu("xi2_sh", &c->xi2_sh) || int_getu("xi3_sh", &c->xi3_sh) || int_get("f_max", &c->f_max)) {
        return -1;
    }
    mrs_adrc_reset(&g_adrc);
    return 0;
}

static int sample_adrc(long row, const long long *v)
{
    mrs_mark_begin();
    const int32_t out = mrs_adrc_update(&g_adrc, &g_adrc_c, (int32_t)v[0], (int32_t)v[1]);
    mrs_adrc_predict(&g_adrc, &g_adrc_c, (int32_t)v[2]);
    mrs_mark_end();
    check(row, "f_out", out, v[3]);
    check(row, "xi1", g_adrc.xi1, v[4]);
    check(row, "xi2", g_adrc.xi2, v[5]);
    check(row, "xi3", g_adrc.xi3, v[6]);
    return 0;
}

static mrs_pid_coeffs_t g_pid_c;
static mrs_pid_t g_pid;

static int setup_pid(void)
{
    mrs_pid_coeffs_t *c = &g_pid_c;
    if (coef_get("c_p", &c->c_p) || coef_get("c_i", &c->c_i) || coef_get("c_d", &c->c_d) ||
        coef_get("c_filt", &c->c_filt) || coef_get("c_aw", &c->c_aw) || int_get("f_max", &c->f_max)) {
        return -1;
    }
    mrs_pid_reset(&g_pid);
    return 0;
}

static int sample_pid(long row, const long long *v)
{
    mrs_mark_begin();
    const int32_t out = mrs_pid_update(&g_pid, &g_pid_c, (int32_t)v[0]);
    mrs_pid_commit(&g_pid, &g_pid_c, (int32_t)v[1]);
    mrs_mark_end();
    check(row, "f_out", out, v[2]);
    check(row, "f_i", g_pid.f_i, v[3]);
    check(row, "dq", g_pid.dq, v[4]);
    return 0;
}

static int int_get16(const char *name, uint16_t *out)
{
    int32_t v = 0;
    const int r = int_get(name, &v);
    *out = (uint16_t)v;
    return r;
}

static int int_get8(const char *name, uint8_t *out)
{
    int32_t v = 0;
    const int r = int_get(name, &v);
    *out = (uint8_t)v;
    return r;
}

static int fill_config(mrs_controller_cfg_t *c)
{
    int e = 0;
    e |= int_get8("law", &c->law) | int_get8("inverse", &c->inverse) | int_get8("idle", &c->idle) |
         int_get("passive_current", &c->passive_current);
    e |= coef_get("adrc.l1", &c->adrc.l1) | coef_get("adrc.l2", &c->adrc.l2) | coef_get("adrc.l3", &c->adrc.l3);
    e |= coef_get("adrc.f_ep", &c->adrc.f_ep) | coef_get("adrc.f_xi2", &c->adrc.f_xi2);
    e |= coef_get("adrc.f_xi3", &c->adrc.f_xi3) | coef_get("adrc.force_to_u", &c->adrc.force_to_u);
    e |= int_getu("adrc.xi2_sh", &c->adrc.xi2_sh) | int_getu("adrc.xi3_sh", &c->adrc.xi3_sh);
    e |= int_get("adrc.f_max", &c->adrc.f_max);
    e |= coef_get("pid.c_p", &c->pid.c_p) | coef_get("pid.c_i", &c->pid.c_i) | coef_get("pid.c_d", &c->pid.c_d);
    e |= coef_get("pid.c_filt", &c->pid.c_filt) | coef_get("pid.c_aw", &c->pid.c_aw) | int_get("pid.f_max", &c->pid.f_max);
    e |= coef_get("est.e", &c->est.e) | coef_get("est.g_a", &c->est.g_a) | coef_get("est.g_v", &c->est.g_v);
    e |= coef_get("hyst.k_with", &c->hyst.k_with) | coef_get("hyst.k_against", &c->hyst.k_against);
    e |= int_get("hyst.rho", &c->hyst.rho) | coef_get("hyst.inv_rho", &c->hyst.inv_rho);
    e |= int_get("hyst.play", &c->hyst.play);
    e |= int_get("comfort.q_q", &c->comfort.q_q) | int_get("comfort.q_as", &c->comfort.q_as);
    e |= int_get("comfort.q_x", &c->comfort.q_x) | int_get("comfort.q_fm", &c->comfort.q_fm);
    e |= int_getu("comfort.q_sh", &c->comfort.q_sh) | int_get("comfort.f_x", &c->comfort.f_x);
    e |= int_get("comfort.f_v", &c->comfort.f_v) | int_get("comfort.f_q", &c->comfort.f_q);
    e |= int_get("comfort.f_as", &c->comfort.f_as) | int_get("comfort.f_fm", &c->comfort.f_fm);
    e |= int_get("comfort.f_v0", &c->comfort.f_v0) | int_get("comfort.f_a0", &c->comfort.f_a0);
    e |= int_getu("comfort.f_sh", &c->comfort.f_sh) | int_get("comfort.f_max", &c->comfort.f_max);
    for (unsigned k = 0u; k < MRS_SKY_BANDS; k++) {
        char n[48];
        (void)snprintf(n, sizeof n, "sky.band.%u.f_x", k);
        e |= int_get(n, &c->sky.band[k].f_x);
        (void)snprintf(n, sizeof n, "sky.band.%u.f_v", k);
        e |= int_get(n, &c->sky.band[k].f_v);
        (void)snprintf(n, sizeof n, "sky.band.%u.f_v0", k);
        e |= int_get(n, &c->sky.band[k].f_v0);
        (void)snprintf(n, sizeof n, "sky.band.%u.f_sh", k);
        e |= int_getu(n, &c->sky.band[k].f_sh);
    }
    for (unsigned k = 0u; k + 1u < MRS_SKY_BANDS; k++) {
        char n[48];
        (void)snprintf(n, sizeof n, "sky.sev_edge.%u", k);
        e |= int_get(n, &c->sky.sev_edge[k]);
    }
    e |= int_getu("sky.n_edges", &c->sky.n_edges) | int_get("sky.sev_a", &c->sky.sev_a);
    e |= int_get("sky.x_stop", &c->sky.x_stop) | int_get("sky.na2_end", &c->sky.na2_end) | coef_get("sky.g_end", &c->sky.g_end);
    e |= int_get("sky.w0", &c->sky.w0) | int_get("sky.w1", &c->sky.w1) | int_getu("sky.w_default", &c->sky.w_default);
    e |= int_get("sky.f_max", &c->sky.f_max);
    e |= coef_get("driver.e", &c->driver.e) | coef_get("driver.one_e", &c->driver.one_e);
    e |= coef_get("driver.g", &c->driver.g) | coef_get("driver.neg_ge", &c->driver.neg_ge);
    {
        int32_t on = 0;
        e |= int_get("driver.on", &on);
        c->driver.on = on != 0;
    }
    e |= coef_get("damper.c0_v.0", &c->damper.c0_v[0]) | coef_get("damper.c0_v.1", &c->damper.c0_v[1]);
    e |= coef_get("damper.c0_v.2", &c->damper.c0_v[2]) | coef_get("damper.alpha_z.0", &c->damper.alpha_z[0]);
    e |= coef_get("damper.alpha_z.1", &c->damper.alpha_z[1]) | coef_get("damper.alpha_z.2", &c->damper.alpha_z[2]);
    e |= coef_get("damper.k0_x", &c->damper.k0_x) | int_get("damper.k0_x0", &c->damper.k0_x0);
    e |= int_get("damper.i_max", &c->damper.i_max);
    e |= int_get("sup.x_min", &c->sup.x_min) | int_get("sup.x_max", &c->sup.x_max) | int_get("sup.v_max", &c->sup.v_max);
    e |= int_get("sup.a_max", &c->sup.a_max) | int_get("sup.f_max", &c->sup.f_max) | int_get("sup.dx_max", &c->sup.dx_max);
    e |= int_get16("sup.stale_limit", &c->sup.stale_limit) | int_get16("sup.cmd_timeout", &c->sup.cmd_timeout);
    e |= int_get16("sup.recover_count", &c->sup.recover_count) | int_get16("sup.monitor_limit", &c->sup.monitor_limit);
    e |= int_get("sup.i_max", &c->sup.i_max);
    e |= int_get("sup.i_failsafe", &c->sup.i_failsafe) | int_get("sup.slew", &c->sup.slew);
    c->anfis = NULL; /* the vectors use the analytic inverse or the lookup (inverse 2) */
    c->lookup = &mrs_anfis_lookup_default;
    return e;
}

static mrs_controller_cfg_t g_cfg; /* static: like a configuration in flash */
static mrs_controller_t g_ctrl;

static int setup_controller(void)
{
    if (fill_config(&g_cfg) != 0) {
        return -1;
    }
    if (mrs_controller_init(&g_ctrl, &g_cfg) != MRS_OK) {
        fprintf(stderr, "mrs_controller_init refused the configuration\n");
        return -1;
    }
    return 0;
}

static int sample_controller(long row, const long long *v)
{
    mrs_sensors_t in;
    in.x_rel = (int32_t)v[0];
    in.v_rel = (int32_t)v[1];
    in.a_floor = (int32_t)v[3];
    in.a_seat = (int32_t)v[2];
    in.sample_age = (uint16_t)v[7];
    in.cmd_age = (uint16_t)v[8];
    in.enable = v[9] != 0;
    if (v[5] != 0) { /* new monitor readings before this sample (outside the step's cost) */
        const mrs_monitor_t m = {(int32_t)v[4], (uint8_t)v[6]};
        if (mrs_controller_monitor(&g_ctrl, &m) != MRS_OK) {
            fprintf(stderr, "row %ld: mrs_controller_monitor failed\n", row);
            return -1;
        }
    }
    mrs_output_t out;
    mrs_mark_begin();
    const mrs_status_t st = mrs_controller_step(&g_ctrl, &in, &out);
    mrs_mark_end();
    if (st != MRS_OK) {
        fprintf(stderr, "row %ld: mrs_controller_step failed\n", row);
        return -1;
    }
    check(row, "current", out.current, v[10]);
    check(row, "f_demand", out.f_demand, v[11]);
    check(row, "f_desired", out.f_desired, v[12]);
    check(row, "faults", out.faults, v[13]);
    check(row, "state", out.state, v[14]);
    return 0;
}

static int32_t g_anfis_tol;
static long long g_anfis_worst;

static int setup_anfis(void)
{
    g_anfis_worst = 0;
    return int_get("tolerance", &g_anfis_tol);
}

static int sample_anfis(long row, const long long *v)
{
    int32_t in[MRS_ANFIS_INPUTS];
    for (int j = 0; j < MRS_ANFIS_INPUTS; j++) {
        in[j] = (int32_t)v[j];
    }
    mrs_mark_begin();
    const long long got = mrs_anfis_eval(&mrs_anfis_model_default, in);
    mrs_mark_end();
    const long long d = (got > v[5]) ? got - v[5] : v[5] - got;
    g_anfis_worst = (d > g_anfis_worst) ? d : g_anfis_worst;
    if (d > g_anfis_tol) {
        check(row, "current (beyond tolerance)", got, v[5]);
    }
    return 0;
}

static int32_t g_lookup_imax;

static int setup_lookup(void)
{
    return int_get("i_max", &g_lookup_imax);
}

static int sample_lookup(long row, const long long *v)
{
    const mrs_damper_quad_t q = {(int32_t)v[0], (int32_t)v[1], (int32_t)v[2]};
    const int32_t i_max = g_lookup_imax; /* in a register before the marks, as a caller holds it */
    const int32_t f_req = (int32_t)v[3];
    /* volatile: the force at i_max (the range's, formed before the inverse) stays outside the marks */
    volatile int32_t f_imax = mrs_damper_force(&q, i_max);
    mrs_mark_begin();
    const int32_t got = mrs_lookup_inverse(&mrs_anfis_lookup_default, &q, f_imax, i_max, f_req);
    mrs_mark_end();
    check(row, "current", got, v[4]);
    return 0;
}

static mrs_absmotion_coeffs_t g_abs_c;
static mrs_absmotion_t g_abs;

static int setup_absmotion(void)
{
    if (coef_get("e", &g_abs_c.e) || coef_get("g_a", &g_abs_c.g_a) || coef_get("g_v", &g_abs_c.g_v)) {
        return -1;
    }
    mrs_absmotion_reset(&g_abs);
    return 0;
}

static int sample_absmotion(long row, const long long *v)
{
    mrs_mark_begin();
    mrs_absmotion_update(&g_abs, &g_abs_c, (int32_t)v[0], (int32_t)v[1]);
    mrs_mark_end();
    check(row, "v0", g_abs.v0, v[2]);
    check(row, "vs", g_abs.vs, v[3]);
    check(row, "zs", g_abs.zs, v[4]);
    return 0;
}

/* The kinds of sample file (the ECU's frame files have their own reader, run_ecu). */
static const runner_t RUNNERS[] = {
    {"adrc", 7, setup_adrc, sample_adrc},
    {"pid", 5, setup_pid, sample_pid},
    {"absmotion", 5, setup_absmotion, sample_absmotion},
    {"controller", 15, setup_controller, sample_controller},
    {"anfis", 6, setup_anfis, sample_anfis},
    {"lookup", 5, setup_lookup, sample_lookup},
};

/* One frame column: 16 hex digits, or '-' for none. Returns 1, 0 (none) or -1 (malformed). */
static int parse_frame(const char *tok, uint8_t out[8])
{
    if (tok[0] == '-') {
        return 0;
    }
    for (int i = 0; i < 8; i++) {
        char hex[3] = {tok[2 * i], tok[2 * i + 1], '\0'};
        char *end;
        const long b = strtol(hex, &end, 16);
        if (end != &hex[2]) {
            return -1;
        }
        out[i] = (uint8_t)b;
    }
    return 1;
}

static void check_frame(long row, const char *what, const uint8_t got[8], const uint8_t want[8])
{
    for (int i = 0; i < 8; i++) {
        check(row, what, got[i], want[i]);
    }
}

/*
 * One received frame of a vector cell: optional form prefixes ('x' an extended identifier, 'r' a remote
 * frame, 'u' the unknown identifier 0x555), then 0..8 bytes in hex (the data length is their count).
 */
static int parse_rx_frame(const char *tok, uint32_t id, mrs_can_frame_t *f)
{
    f->id = id;
    for (; (*tok == 'x') || (*tok == 'r') || (*tok == 'u'); tok++) {
        f->id = (*tok == 'x') ? (f->id | MRS_CAN_EFF_FLAG) : (*tok == 'r') ? (f->id | MRS_CAN_RTR_FLAG) : 0x555u;
    }
    const size_t n = strlen(tok);
    if (((n % 2u) != 0u) || (n > 16u)) {
        return -1;
    }
    f->dlc = (uint8_t)(n / 2u);
    (void)memset(f->data, 0, 8u);
    for (size_t i = 0; i < f->dlc; i++) {
        char hex[3] = {tok[2u * i], tok[2u * i + 1u], '\0'};
        char *end;
        const long b = strtol(hex, &end, 16);
        if (end != &hex[2]) {
            return -1;
        }
        f->data[i] = (uint8_t)b;
    }
    return 1;
}

#define MAX_CELL_FRAMES 4

/* The frames of a cell: '-' none (0), else frames separated by '|' (their count, -1 for a bad cell). */
static int parse_cell(char *cell, uint32_t id, mrs_can_frame_t fr[MAX_CELL_FRAMES])
{
    if (cell[0] == '-') {
        return 0;
    }
    int n = 0;
    for (char *p = cell; p != NULL;) {
        char *bar = strchr(p, '|');
        if (bar != NULL) {
            *bar = '\0';
        }
        if ((n >= MAX_CELL_FRAMES) || (parse_rx_frame(p, id, &fr[n]) != 1)) {
            return -1;
        }
        n++;
        p = (bar != NULL) ? (bar + 1) : NULL;
    }
    return n;
}

/* Each frame to the ECU, in order. */
static void deliver(mrs_ecu_t *e, const mrs_can_frame_t *fr, int n)
{
    for (int k = 0; k < n; k++) {
        (void)mrs_ecu_rx(e, &fr[k]);
    }
}

/* Split a line at its commas into at most max fields (the line's last newline removed). */
static int split_fields(char *line, char **tok, int max)
{
    char *nl = strchr(line, '\n');
    if (nl != NULL) {
        *nl = '\0';
    }
    int n = 0;
    for (char *p = line; (p != NULL) && (n < max);) {
        char *comma = strchr(p, ',');
        if (comma != NULL) {
            *comma = '\0';
        }
        tok[n++] = p;
        p = (comma != NULL) ? (comma + 1) : NULL;
    }
    return n;
}

static int fill_ecu_config(mrs_ecu_cfg_t *c)
{
    int e = 0;
    int32_t v[9] = {0};
    e |= int_get("can.rx.max_delta_init", &v[0]) | int_get("can.rx.sync_frames", &v[1]);
    e |= int_get("can.sm.window", &v[2]) | int_get("can.sm.min_ok_init", &v[3]) | int_get("can.sm.max_err_init", &v[4]);
    e |= int_get("can.sm.min_ok_valid", &v[5]) | int_get("can.sm.max_err_valid", &v[6]);
    e |= int_get("can.sm.min_ok_invalid", &v[7]) | int_get("can.sm.max_err_invalid", &v[8]);
    e |= int_get16("status_every", &c->status_every);
    c->can.rx.max_delta_init = (uint8_t)v[0];
    c->can.rx.sync_frames = (uint8_t)v[1];
    c->can.sm.window = (uint8_t)v[2];
    c->can.sm.min_ok_init = (uint8_t)v[3];
    c->can.sm.max_err_init = (uint8_t)v[4];
    c->can.sm.min_ok_valid = (uint8_t)v[5];
    c->can.sm.max_err_valid = (uint8_t)v[6];
    c->can.sm.min_ok_invalid = (uint8_t)v[7];
    c->can.sm.max_err_invalid = (uint8_t)v[8];
    return e;
}

/* What the cost markers go around in run_ecu. */
enum { MARK_PERIOD, MARK_STATUS, MARK_FORCE, MARK_RX, MARK_CONTROL, SERVICE };

#ifdef MRS_TEST_SERVICE
/* One row through mrs_ecu_service and the host HAL (ecu-service): the frames into the controller's FIFO in
 * the order they came, the period, the CURRENT and STATUS frames out of it. */
static mrs_status_t serve_row(mrs_ecu_t *e, const mrs_can_frame_t *ff, int nf, const mrs_can_frame_t *fs, int ns,
                              mrs_ecu_tx_t *tx, uint8_t status[8])
{
    static mrs_service_t sv;
    for (int k = 0; k < nf; k++) {
        (void)mrs_host_put_can(&ff[k]);
    }
    for (int k = 0; k < ns; k++) {
        (void)mrs_host_put_can(&fs[k]);
    }
    const uint32_t kicks = mrs_host_watchdog_kicks();
    const mrs_status_t st = mrs_ecu_service(e, &sv);
    check(0, "watchdog kicked once", mrs_host_watchdog_kicks() - kicks, 1);
    mrs_can_frame_t out;
    tx->status_due = false;
    (void)memset(tx->current, 0, sizeof tx->current);
    while (mrs_host_take_can(&out)) {
        if (out.id == MRS_FRAME_CURRENT_ID) {
            (void)memcpy(tx->current, out.data, 8u);
        } else if (out.id == MRS_FRAME_STATUS_ID) {
            tx->status_due = true;
            (void)memcpy(status, out.data, 8u);
        } else {
            check(0, "frame identifier", (long)out.id, MRS_FRAME_CURRENT_ID);
        }
    }
    return st;
}
#endif

/* Per row: the FORCE frame (it came after the previous period's CURRENT), then the SENSOR frame and the
 * period, then the STATUS frame when due. */
static int run_ecu(FILE *f, int mark)
{
    const int mark_status = mark == MARK_STATUS;
    static mrs_controller_cfg_t cfg;
    static mrs_ecu_cfg_t ecfg;
    if ((fill_config(&cfg) != 0) || (fill_ecu_config(&ecfg) != 0)) {
        return -1;
    }
    ecfg.ctrl = &cfg;
    static mrs_ecu_t e; /* static: the ECU state lives in .bss on target */
    if (mrs_ecu_init(&e, &ecfg) != MRS_OK) {
        fprintf(stderr, "mrs_ecu_init refused the configuration\n");
        return -1;
    }
    static char line[1024];
    long row = 0;
    while (fgets(line, sizeof line, f) != NULL) {
        row++;
        char *tok[6];
        const int n = split_fields(line, tok, 6);
        uint8_t current[8], status[8];
        int has_st;
        if ((n != 6) || (parse_frame(tok[2], current) != 1) || ((has_st = parse_frame(tok[3], status)) < 0)) {
            return -1;
        }
        const long before = g_fail;
        mrs_ecu_tx_t tx;
        mrs_can_frame_t ff[MAX_CELL_FRAMES];
        mrs_can_frame_t fs[MAX_CELL_FRAMES];
        const int has_f = parse_cell(tok[1], MRS_FRAME_FORCE_ID, ff);
        const int has_s = parse_cell(tok[0], MRS_FRAME_SENSOR_ID, fs);
        if ((has_f < 0) || (has_s < 0)) {
            fprintf(stderr, "row %ld: a malformed frame cell\n", row);
            return -1;
        }
#ifdef MRS_TEST_SERVICE
        if (mark == SERVICE) {
            uint8_t got[8] = {0};
            check(row, "mrs_ecu_service", serve_row(&e, ff, has_f, fs, has_s, &tx, got), MRS_OK);
            check_frame(row, "CURRENT byte", tx.current, current);
            check(row, "status due", tx.status_due, has_st);
            if (tx.status_due) {
                check_frame(row, "STATUS byte", got, status);
            }
            check(row, "state", e.out.state, strtol(tok[4], NULL, 10));
            check(row, "faults", e.out.faults, strtol(tok[5], NULL, 10));
            if (g_fail == before) {
                g_pass++;
            }
            continue;
        }
#endif
        const int mark_force = (mark == MARK_FORCE) && (has_f > 0);
        if (mark_force) {
            mrs_mark_begin();
        }
        deliver(&e, ff, has_f);
        if (mark_force) {
            mrs_mark_end();
        }
        const int mark_rx = (mark == MARK_RX) && (has_s > 0);
        if ((mark == MARK_PERIOD) || mark_rx) {
            mrs_mark_begin();
        }
        deliver(&e, fs, has_s);
        if (mark_rx) {
            mrs_mark_end();
        }
        if (mark == MARK_CONTROL) {
            mrs_mark_begin();
        }
        const mrs_status_t st = mrs_ecu_period(&e, &tx);
        if ((mark == MARK_PERIOD) || (mark == MARK_CONTROL)) {
            mrs_mark_end();
        }
        if (st != MRS_OK) {
            fprintf(stderr, "row %ld: mrs_ecu_period failed\n", row);
            return -1;
        }
        check_frame(row, "CURRENT byte", tx.current, current);
        check(row, "status due", tx.status_due, has_st);
        if (tx.status_due) {
            uint8_t got[8];
            if (mark_status) {
                mrs_mark_begin();
            }
            const mrs_status_t sst = mrs_ecu_status(&e, got);
            if (mark_status) {
                mrs_mark_end();
            }
            check(row, "mrs_ecu_status", sst, MRS_OK);
            check_frame(row, "STATUS byte", got, status);
        }
        check(row, "state", e.out.state, strtol(tok[4], NULL, 10));
        check(row, "faults", e.out.faults, strtol(tok[5], NULL, 10));
        if (g_fail == before) {
            g_pass++;
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s adrc|pid|absmotion|controller|anfis|ecu|ecu-status|ecu-force|ecu-rx|ecu-control "
                        "FILE.csv\n", argv[0]);
        return 2;
    }
    int ncols = 0;
    FILE *f = open_vectors(argv[2], &ncols);
    if (f == NULL) {
        return 2;
    }
    int r;
    const runner_t *k = NULL;
    for (size_t j = 0; j < sizeof RUNNERS / sizeof RUNNERS[0]; j++) {
        k = (strcmp(argv[1], RUNNERS[j].kind) == 0 && ncols == RUNNERS[j].ncols) ? &RUNNERS[j] : k;
    }
    if (k != NULL) {
        r = run_rows(f, k);
        if (k->setup == setup_anfis) {
            fprintf(stderr, "anfis: worst |C - model| = %lld LSB (%.6f A), tolerance %ld LSB\n", g_anfis_worst,
                    (double)g_anfis_worst / 65536.0, (long)g_anfis_tol);
        }
    } else if (strcmp(argv[1], "ecu") == 0 && ncols == 6) {
        r = run_ecu(f, MARK_PERIOD);
    } else if (strcmp(argv[1], "ecu-status") == 0 && ncols == 6) {
        r = run_ecu(f, MARK_STATUS);
    } else if (strcmp(argv[1], "ecu-force") == 0 && ncols == 6) {
        r = run_ecu(f, MARK_FORCE);
    } else if (strcmp(argv[1], "ecu-rx") == 0 && ncols == 6) {
        r = run_ecu(f, MARK_RX);
    } else if (strcmp(argv[1], "ecu-control") == 0 && ncols == 6) {
        r = run_ecu(f, MARK_CONTROL);
#ifdef MRS_TEST_SERVICE
    } else if (strcmp(argv[1], "ecu-service") == 0 && ncols == 6) {
        mrs_hal_init();
        r = run_ecu(f, SERVICE);
#endif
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
