/**
 * @file twin.c
 * @brief The offline twin of the HIL's CAN hop; see twin.h.
 */
#include "twin.h"

#include <string.h>

#include "mrs_frames.h"

/** mrseat.can.frames._round_half_away: int(x + 0.5) for x >= 0, else -int(-x + 0.5) (int: toward zero). */
static int64_t round_half_away(double x)
{
    return (x >= 0.0) ? (int64_t)(x + 0.5) : -(int64_t)(-x + 0.5);
}

/** mrseat.can.frames.to_raw for one field; *clipped set when the value reached an end of the range. */
static int32_t to_raw(const mrs_twin_signal_t *s, double phys, bool *clipped)
{
    const int64_t r = round_half_away((phys - s->offset) / s->scale);
    int64_t v = r;
    if (v < (int64_t)s->lo) {
        v = s->lo;
    }
    if (v > (int64_t)s->hi) {
        v = s->hi;
    }
    *clipped = (v != r);
    return (int32_t)v;
}

static void ecu_rx(mrs_ecu_t *e, uint32_t id, const uint8_t data[8])
{
    mrs_can_frame_t f;
    f.id = id;
    f.dlc = 8u;
    (void)memcpy(f.data, data, 8u);
    (void)mrs_ecu_rx(e, &f);
}

static void sensor_frame(mrs_twin_t *t, const double *in, uint8_t data[8], uint32_t *clip)
{
    mrs_frame_sensor_t s = {0};
    int32_t raw[4];
    *clip = 0u;
    for (uint32_t j = 0u; j < 4u; j++) {
        bool c = false;
        raw[j] = to_raw(&t->sig[j], in[j], &c);
        if (c) {
            t->clipped[j]++;
            *clip |= (1u << j);
        }
    }
    s.x_rel = raw[MRS_TWIN_X_REL];
    s.v_rel = raw[MRS_TWIN_V_REL];
    s.a_seat = raw[MRS_TWIN_A_SEAT];
    s.a_floor = raw[MRS_TWIN_A_FLOOR];
    mrs_frame_sensor_pack(data, &s);
    mrs_e2e_p01_protect(data, 8u, MRS_FRAME_SENSOR_ID, &t->ctr_sensor);
}

static void force_frame(mrs_twin_t *t, const double *in)
{
    mrs_frame_force_t f = {0};
    bool c = false;
    f.force = to_raw(&t->sig[MRS_TWIN_FORCE], in[MRS_TWIN_FORCE], &c);
    f.i_meas = (uint32_t)to_raw(&t->sig[MRS_TWIN_I_MEAS], in[MRS_TWIN_I_MEAS], &c);
    f.w_setting = (uint32_t)to_raw(&t->sig[MRS_TWIN_W_SETTING], in[MRS_TWIN_W_SETTING], &c);
    mrs_frame_force_pack(t->mon, &f);
    mrs_e2e_p01_protect(t->mon, 8u, MRS_FRAME_FORCE_ID, &t->ctr_force);
    t->mon_pending = true;
}

/** mrseat.actuator.driver.DamperDriver: take() of the period's CURRENT frame, then period(). */
static double driver(mrs_twin_t *t, const uint8_t cur[8])
{
    const mrs_e2e_status_t st = mrs_e2e_p01_check(t->drv_rx, t->drv_rx_cfg, cur, 8u, MRS_FRAME_CURRENT_ID, true);
    const mrs_e2e_sm_state_t sm = mrs_e2e_sm_check(t->drv_sm, t->drv_sm_cfg, mrs_e2e_sm_class(st, false));
    t->outcomes[(uint32_t)st & 7u]++;
    if (mrs_e2e_usable(st) && (sm == MRS_E2E_SM_VALID)) {
        mrs_frame_current_t c;
        mrs_frame_current_unpack(&c, cur);
        const mrs_twin_signal_t *s = &t->sig[MRS_TWIN_I_CMD];
        t->last_valid = (c.mode != 0u) ? ((double)c.i_cmd * s->scale + s->offset) : 0.0;
        t->missing = 0u;
    } else {
        t->missing++;
    }
    t->applied_safe = t->missing > t->timeout;
    return t->applied_safe ? t->safe_current : t->last_valid;
}

mrs_status_t mrs_twin_step(mrs_twin_t *t, const double *in, double *out)
{
    uint8_t data[8];
    uint32_t clip = 0u;
    mrs_ecu_tx_t tx;
    if (t->mon_pending) {
        ecu_rx(t->ecu, MRS_FRAME_FORCE_ID, t->mon);
        t->mon_pending = false;
    }
    sensor_frame(t, in, data, &clip);
    ecu_rx(t->ecu, MRS_FRAME_SENSOR_ID, data);
    const mrs_status_t st = mrs_ecu_period(t->ecu, &tx);
    if (st != MRS_OK) {
        return st;
    }
    if ((t->k % t->mon_every) == 0u) {
        force_frame(t, in);
    }
    t->k++;
    const mrs_output_t *o = &t->ecu->out;
    out[MRS_TWIN_CURRENT] = driver(t, tx.current);
    out[MRS_TWIN_F_DEMAND] = (double)o->f_demand;
    out[MRS_TWIN_F_DESIRED] = (double)o->f_desired;
    out[MRS_TWIN_FAULTS] = (double)o->faults;
    out[MRS_TWIN_STATE] = (double)o->state;
    out[MRS_TWIN_CLIPPED] = (double)clip;
    return MRS_OK;
}
