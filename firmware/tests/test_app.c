/**
 * @file test_app.c
 * @brief The control-rate task through the host port: samples in, current out, stale samples to fail-safe.
 */
#include <stdio.h>
#include <string.h>

#include "hal_host.h"
#include "mrs/app.h"

static int g_fail;

#define CHECK(cond)                                                        \
    do {                                                                   \
        if (!(cond)) {                                                     \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            g_fail++;                                                      \
        }                                                                  \
    } while (0)

int main(void)
{
    static mrs_controller_cfg_t cfg;
    (void)memset(&cfg, 0, sizeof cfg);
    cfg.law = MRS_LAW_PASSIVE;
    cfg.inverse = MRS_INVERSE_ANALYTIC;
    cfg.passive_current = 65536; /* 1 A */
    cfg.damper.i_max = 98304;    /* 1.5 A */
    cfg.hyst.rho = 1 << 30;      /* the observer runs in every law: rho = 1 */
    cfg.sup.x_min = -(1 << 24) / 10;
    cfg.sup.x_max = (1 << 24) / 10;
    cfg.sup.v_max = 10 << 20;
    cfg.sup.a_max = 30000 << 16;
    cfg.sup.f_max = 20000 << 16;
    cfg.sup.dx_max = (1 << 24) / 200;
    cfg.sup.stale_limit = 2u;
    cfg.sup.cmd_timeout = 100u;
    cfg.sup.recover_count = 3u;
    cfg.sup.monitor_limit = 12u;
    cfg.sup.i_max = 98304;
    cfg.sup.i_failsafe = 19661; /* 0.3 A */
    cfg.sup.slew = 98304;

    mrs_hal_init();
    mrs_app_t app;
    CHECK(mrs_app_init(&app, &cfg) == MRS_OK);
    CHECK(mrs_app_tick(&app) == MRS_OK); /* no sample yet */
    CHECK(mrs_host_current() == cfg.sup.i_failsafe);

    mrs_sensors_t s;
    (void)memset(&s, 0, sizeof s);
    s.enable = true;
    mrs_monitor_t m;
    (void)memset(&m, 0, sizeof m);
    for (int k = 0; k < 5; k++) {
        mrs_host_put_sensors(&s);
        CHECK(mrs_app_tick(&app) == MRS_OK);
    }
    CHECK(mrs_host_current() == 65536);
    CHECK(app.out.state == MRS_STATE_RUN);

    /* samples stop: after stale_limit periods the fail-safe current */
    for (int k = 0; k < 3; k++) {
        CHECK(mrs_app_tick(&app) == MRS_OK);
    }
    CHECK((app.out.faults & MRS_FAULT_STALE) != 0u);
    CHECK(mrs_host_current() == cfg.sup.i_failsafe);

    /* samples return: recovery after recover_count good samples */
    for (int k = 0; k < 3; k++) {
        mrs_host_put_sensors(&s);
        CHECK(mrs_app_tick(&app) == MRS_OK);
    }
    CHECK(app.out.state == MRS_STATE_RUN && mrs_host_current() == 65536);

    /* no monitor readings since reset: on the 14th tick, past monitor_limit (12), the fail-safe current */
    CHECK(app.ticks == 12u);
    for (int k = 0; k < 2; k++) {
        mrs_host_put_sensors(&s);
        CHECK(mrs_app_tick(&app) == MRS_OK);
    }
    CHECK((app.out.faults & MRS_FAULT_MONITOR_STALE) != 0u);
    CHECK(mrs_host_current() == cfg.sup.i_failsafe);
    /* readings return every 4 ticks: recovery after recover_count good samples */
    for (int k = 0; k < 8; k++) {
        if ((k % 4) == 0) {
            mrs_host_put_monitor(&m);
        }
        mrs_host_put_sensors(&s);
        CHECK(mrs_app_tick(&app) == MRS_OK);
    }
    CHECK(app.out.state == MRS_STATE_RUN && mrs_host_current() == 65536);
    /* an implausible force is raised each tick until plausible readings come */
    m.force = cfg.sup.f_max + 1;
    mrs_host_put_monitor(&m);
    mrs_host_put_sensors(&s);
    CHECK(mrs_app_tick(&app) == MRS_OK); /* taken after this tick's current */
    mrs_host_put_sensors(&s);
    CHECK(mrs_app_tick(&app) == MRS_OK);
    CHECK((app.out.faults & MRS_FAULT_F_RANGE) != 0u && mrs_host_current() == cfg.sup.i_failsafe);
    m.force = 0;
    mrs_host_put_monitor(&m);
    for (int k = 0; k < 5; k++) {
        mrs_host_put_sensors(&s);
        CHECK(mrs_app_tick(&app) == MRS_OK);
    }
    CHECK(app.out.state == MRS_STATE_RUN && app.out.faults == 0u);
    CHECK(mrs_host_current_writes() == app.ticks);
    CHECK(mrs_app_init(NULL, &cfg) == MRS_ERR_NULL);

    printf("%d passed, %d failed\n", g_fail == 0 ? 1 : 0, g_fail == 0 ? 0 : 1);
    return g_fail == 0 ? 0 : 1;
}
