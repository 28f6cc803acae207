/**
 * @file controller.c
 * @brief The controller step; see controller.h.
 */
#include "mrs/controller.h"

#include "mrs/assert.h"

#include <stddef.h>

static bool config_ok(const mrs_controller_cfg_t *cfg)
{
    const bool law_ok = (cfg->law == MRS_LAW_PASSIVE) || (cfg->law == MRS_LAW_ADRC) || (cfg->law == MRS_LAW_PID) ||
                        ((cfg->law == MRS_LAW_COMFORT) && mrs_comfort_coeffs_ok(&cfg->comfort)) ||
                        ((cfg->law == MRS_LAW_SKY) && mrs_sky_coeffs_ok(&cfg->sky));
    const bool inv_ok = (cfg->idle <= 1u) && ((cfg->inverse == MRS_INVERSE_ANALYTIC) ||
                        ((cfg->inverse == MRS_INVERSE_ANFIS) && (cfg->anfis != NULL)) ||
                        ((cfg->inverse == MRS_INVERSE_LOOKUP) && (cfg->lookup != NULL) && (cfg->lookup->n_u >= 2u) &&
                         (cfg->lookup->n_rho >= 2u)));
    const bool lim_ok = (cfg->sup.i_max > 0) && (cfg->sup.i_failsafe >= 0) &&
                        (cfg->sup.i_failsafe <= cfg->sup.i_max) && (cfg->sup.slew > 0) &&
                        (cfg->damper.i_max == cfg->sup.i_max) && (cfg->sup.v_max >= 0) && (cfg->sup.a_max >= 0) &&
                        (cfg->sup.f_max >= 0) && (cfg->sup.dx_max >= 0) && (cfg->hyst.rho > 0) && (cfg->hyst.play >= 0) &&
                        mrs_damper_coeffs_ok(&cfg->damper) && mrs_driver_coeffs_ok(&cfg->driver) &&
                        ((cfg->law != MRS_LAW_ADRC) || mrs_adrc_coeffs_ok(&cfg->adrc)) &&
                        mrs_absmotion_coeffs_ok(&cfg->est);
    return law_ok && inv_ok && lim_ok;
}

mrs_status_t mrs_controller_reset(mrs_controller_t *c)
{
    if ((c == NULL) || (c->cfg == NULL)) {
        return MRS_ERR_NULL;
    }
    mrs_adrc_reset(&c->adrc);
    mrs_pid_reset(&c->pid);
    mrs_comfort_reset(&c->comfort);
    mrs_sky_reset(&c->sky, &c->cfg->sky);
    mrs_absmotion_reset(&c->est);
    mrs_hyst_reset(&c->hyst);
    mrs_supervisor_reset(&c->sup, &c->cfg->sup);
    c->f_desired = 0;
    c->i_model = c->sup.i_out; /* the driver starts at the supervisor's first output */
    c->pending = false;
    c->v_prev = 0;
    c->f_prev = 0;
    c->have_prev = false;
    return MRS_OK;
}

static int32_t inverse(mrs_controller_t *c, const mrs_damper_quad_t *q, const mrs_damper_range_t *rg, int32_t x,
                       int32_t v, int32_t zeta, int32_t f_des)
{
    const mrs_controller_cfg_t *cfg = c->cfg;
    if (cfg->inverse == MRS_INVERSE_ANALYTIC) {
        return mrs_damper_inverse_in(&cfg->damper, q, rg, f_des);
    }
    if (cfg->inverse == MRS_INVERSE_LOOKUP) {
        MRS_ASSERT(cfg->lookup != NULL); /* mrs_controller_init admits the lookup inverse only with its table */
        /* the envelope's ends explicitly, the table strictly inside (lookup.h) */
        if (f_des <= rg->lo) {
            return rg->i_lo;
        }
        if (f_des >= rg->hi) {
            return rg->i_hi;
        }
        return mrs_lookup_inverse(cfg->lookup, q, rg->f_imax, cfg->damper.i_max, f_des);
    }
    MRS_ASSERT((cfg->inverse == MRS_INVERSE_ANFIS) && (cfg->anfis != NULL));
    /* the ANFIS inputs include v(k-1) and f(k-1) */
    if (!c->have_prev) {
        c->v_prev = v;
        c->f_prev = f_des;
        c->have_prev = true;
    }
    int32_t in[MRS_ANFIS_INPUTS];
    in[0] = x;
    in[1] = v;
    in[2] = (cfg->anfis->third_is_zeta != 0u) ? zeta : c->v_prev;
    in[3] = f_des;
    in[4] = c->f_prev;
    const int32_t i = mrs_anfis_eval(cfg->anfis, in);
    c->v_prev = v;
    c->f_prev = f_des;
    return i;
}

mrs_status_t mrs_controller_init(mrs_controller_t *c, const mrs_controller_cfg_t *cfg)
{
    if ((c == NULL) || (cfg == NULL)) {
        return MRS_ERR_NULL;
    }
    if (!config_ok(cfg)) {
        return MRS_ERR_CONFIG;
    }
    c->cfg = cfg;
    return mrs_controller_reset(c);
}

/* The idle rule (cfg.idle): the demand f_dem is not dissipative at velocity v, or the force at 0 A, f0, is at
 * least as much in its direction (all Q15.16 N but v, Q11.20 m/s). */
static bool idles(int32_t v, int32_t f_dem, int32_t f0)
{
    bool idle = true;
    if (v > 0) {
        idle = (f_dem <= 0) || (f0 >= f_dem);
    } else if (v < 0) {
        idle = (f_dem >= 0) || (f0 <= f_dem);
    } else {
        /* at rest nothing dissipates */
    }
    return idle;
}

/* The sample's work on a checked controller (c and its configuration, in and out not NULL). */
static void sample_in(mrs_controller_t *c, const mrs_controller_cfg_t *cfg, const mrs_sensors_t *in,
                      mrs_output_t *out)
{
    bool restart = false;
    const uint16_t raised = mrs_supervisor_check(&c->sup, &cfg->sup, in, &restart);
    int32_t f_dem = 0;
    int32_t f_des = 0;
    int32_t i_req = cfg->sup.i_failsafe;
    c->pending = false;
    if ((raised & MRS_FAULT_SENSOR_MASK) == 0u) {
        /* the sample is usable: keep the estimators tracking even while not in RUN */
        mrs_absmotion_update(&c->est, &cfg->est, in->v_rel, in->a_floor);
        const int32_t zeta = mrs_hyst_update(&c->hyst, &cfg->hyst, in->x_rel);
        if (c->sup.state == MRS_STATE_RUN) {
            if (restart) {
                mrs_adrc_reset(&c->adrc); /* bumpless (re)start */
                mrs_pid_reset(&c->pid);
                mrs_comfort_reset(&c->comfort);
            }
            if (cfg->law == MRS_LAW_PASSIVE) {
                i_req = cfg->passive_current;
            } else {
                const mrs_damper_quad_t q = mrs_damper_motion(&cfg->damper, in->x_rel, in->v_rel, zeta);
                if (cfg->law == MRS_LAW_COMFORT) {
                    f_dem = mrs_comfort_update(&c->comfort, &cfg->comfort, in->x_rel, in->v_rel, in->a_seat,
                                               in->a_floor, c->est.v0, mrs_damper_force(&q, c->i_model));
                } else if (cfg->law == MRS_LAW_SKY) {
                    f_dem = mrs_sky_update(&c->sky, &cfg->sky, in->x_rel, in->v_rel, c->est.v0);
                } else if (cfg->law == MRS_LAW_ADRC) {
                    f_dem = mrs_adrc_update(&c->adrc, &cfg->adrc, c->est.zs, 0);
                } else {
                    MRS_ASSERT(cfg->law == MRS_LAW_PID); /* the four laws init admits */
                    f_dem = mrs_pid_update(&c->pid, &cfg->pid, c->est.zs);
                }
                int32_t i_des = 0;
                if ((cfg->idle != 0u) && idles(in->v_rel, f_dem, q.c)) {
                    f_des = q.c; /* 0 A, and the force it gives */
                } else {
                    mrs_damper_range_t rg;
                    mrs_damper_range(&cfg->damper, &q, &rg);
                    f_des = mrs_damper_clip(&rg, in->v_rel, f_dem);
                    i_des = inverse(c, &q, &rg, in->x_rel, in->v_rel, zeta, f_des);
                }
                i_req = mrs_driver_command(&cfg->driver, c->i_model, i_des, cfg->sup.i_max);
                c->pending = (cfg->law < MRS_LAW_COMFORT); /* ADRC and PID predict with the limited force */
            }
        }
    }
    c->f_desired = f_des;
    out->current = mrs_supervisor_output(&c->sup, &cfg->sup, i_req);
    MRS_ASSERT((out->current >= 0) && (out->current <= cfg->sup.i_max)); /* the supervisor's clamp */
    c->i_model = mrs_driver_model(&cfg->driver, c->i_model, out->current);
    out->f_demand = f_dem;
    out->f_desired = f_des;
    out->faults = c->sup.faults;
    out->state = c->sup.state;
}

/* The background part on a checked controller. */
static void background_in(mrs_controller_t *c, const mrs_controller_cfg_t *cfg)
{
    if (c->pending) {
        if (cfg->law == MRS_LAW_ADRC) {
            mrs_adrc_predict(&c->adrc, &cfg->adrc, c->f_desired);
        } else if (cfg->law == MRS_LAW_PID) {
            mrs_pid_commit(&c->pid, &cfg->pid, c->f_desired);
        } else {
            /* passive: nothing to predict */
        }
        c->pending = false;
    }
}

mrs_status_t mrs_controller_sample(mrs_controller_t *c, const mrs_sensors_t *in, mrs_output_t *out)
{
    if ((c == NULL) || (c->cfg == NULL) || (in == NULL) || (out == NULL)) {
        return MRS_ERR_NULL;
    }
    sample_in(c, c->cfg, in, out);
    return MRS_OK;
}

mrs_status_t mrs_controller_monitor(mrs_controller_t *c, const mrs_monitor_t *m)
{
    if ((c == NULL) || (c->cfg == NULL) || (m == NULL)) {
        return MRS_ERR_NULL;
    }
    mrs_supervisor_monitor(&c->sup, &c->cfg->sup, m);
    if ((m->weight != 0u) && (c->cfg->law == MRS_LAW_SKY)) {
        mrs_sky_weight(&c->sky, &c->cfg->sky, m->weight); /* the law follows who sits on the seat */
    }
    return MRS_OK;
}

mrs_status_t mrs_controller_background(mrs_controller_t *c)
{
    if ((c == NULL) || (c->cfg == NULL)) {
        return MRS_ERR_NULL;
    }
    background_in(c, c->cfg);
    return MRS_OK;
}

mrs_status_t mrs_controller_step(mrs_controller_t *c, const mrs_sensors_t *in, mrs_output_t *out)
{
    if ((c == NULL) || (c->cfg == NULL) || (in == NULL) || (out == NULL)) {
        return MRS_ERR_NULL;
    }
    sample_in(c, c->cfg, in, out);
    background_in(c, c->cfg);
    return MRS_OK;
}
