/**
 * @file ecu.c
 * @brief One complete control period of the CAN-connected ECU; see ecu.h.
 */
#include "mrs/ecu.h"

#include <stddef.h>
#include <string.h>

#include "mrs/supervisor.h"
#include "mrs_frames.h"

mrs_status_t mrs_ecu_init(mrs_ecu_t *e, const mrs_controller_cfg_t *cfg, uint8_t max_delta, uint16_t status_every)
{
    if (e == NULL) {
        return MRS_ERR_NULL;
    }
    (void)memset(e, 0, sizeof *e);
    if (status_every == 0u) {
        return MRS_ERR_CONFIG;
    }
    e->status_every = status_every;
    e->status_countdown = 0u; /* the first STATUS in period 0 */
    mrs_canio_init(&e->io, max_delta);
    return mrs_controller_init(&e->ctrl, cfg);
}

mrs_e2e_status_t mrs_ecu_rx(mrs_ecu_t *e, uint32_t id, const uint8_t data[8])
{
    if ((e == NULL) || (data == NULL)) {
        return MRS_E2E_NO_NEW_DATA;
    }
    const mrs_e2e_status_t st = mrs_canio_rx_frame(&e->io, id, data);
    if ((id == MRS_FRAME_FORCE_ID) && mrs_e2e_usable(st)) {
        if (mrs_controller_monitor(&e->ctrl, &e->io.monitor) != MRS_OK) {
            return MRS_E2E_NO_NEW_DATA; /* not initialised: nothing taken */
        }
    }
    return st;
}

mrs_status_t mrs_ecu_period(mrs_ecu_t *e, mrs_ecu_tx_t *tx)
{
    if ((e == NULL) || (tx == NULL)) {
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
        e->status_countdown = e->status_every;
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
