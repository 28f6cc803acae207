/**
 * @file ecu.c
 * @brief One complete control period of the CAN-connected ECU; see ecu.h.
 */
#include "mrs/ecu.h"

#include <stddef.h>
#include <string.h>

#include "mrs/supervisor.h"
#include "mrs_frames.h"

mrs_status_t mrs_ecu_init(mrs_ecu_t *e, const mrs_ecu_cfg_t *cfg)
{
    if (e == NULL) {
        return MRS_ERR_NULL;
    }
    (void)memset(e, 0, sizeof *e);
    if (cfg == NULL) {
        return MRS_ERR_NULL;
    }
    if ((cfg->status_every == 0u) || !mrs_canio_cfg_ok(&cfg->can)) {
        return MRS_ERR_CONFIG;
    }
    e->cfg = cfg;
    e->status_countdown = 0u; /* the first STATUS in period 0 */
    mrs_canio_init(&e->io, &cfg->can);
    return mrs_controller_init(&e->ctrl, cfg->ctrl);
}

mrs_rx_status_t mrs_ecu_rx(mrs_ecu_t *e, const mrs_can_frame_t *f)
{
    if ((e == NULL) || (f == NULL) || (e->cfg == NULL)) {
        return (mrs_rx_status_t)MRS_E2E_NO_NEW_DATA;
    }
    const mrs_rx_status_t st = mrs_canio_rx_frame(&e->io, f);
    if (e->io.fresh_force) {
        e->io.fresh_force = false; /* handed on once */
        if (mrs_controller_monitor(&e->ctrl, &e->io.monitor) != MRS_OK) {
            return (mrs_rx_status_t)MRS_E2E_NO_NEW_DATA; /* not initialised: nothing taken */
        }
    }
    return st;
}

mrs_status_t mrs_ecu_period(mrs_ecu_t *e, mrs_ecu_tx_t *tx)
{
    if ((e == NULL) || (tx == NULL) || (e->cfg == NULL)) {
        return MRS_ERR_NULL;
    }
    const mrs_status_t st = mrs_controller_step(&e->ctrl, mrs_canio_sample_in_place(&e->io), &e->out);
    if (st != MRS_OK) {
        return st;
    }
    const uint8_t mode = (e->out.state == MRS_STATE_RUN) ? MRS_ECU_MODE_RUN : MRS_ECU_MODE_FAILSAFE;
    mrs_canio_current_frame(&e->io, e->out.current, mode, tx->current);
    tx->status_due = e->status_countdown == 0u;
    if (tx->status_due) {
        e->status_countdown = e->cfg->status_every;
    }
    e->status_countdown--;
    e->period++;
    return MRS_OK;
}

mrs_status_t mrs_ecu_status(mrs_ecu_t *e, uint8_t out[8])
{
    if ((e == NULL) || (out == NULL)) {
        return MRS_ERR_NULL;
    }
    mrs_canio_status_frame(&e->io, &e->out, out);
    return MRS_OK;
}
