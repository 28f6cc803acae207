/**
 * @file service.c
 * @brief One control period through the HAL; see service.h.
 */
#include "mrs/service.h"

#include <stddef.h>
#include <string.h>

#include "mrs/supervisor.h"
#include "mrs_frames.h"

static void service_send(mrs_service_t *sv, uint32_t id, const uint8_t data[8])
{
    mrs_can_frame_t f;
    f.id = id;
    f.dlc = 8u;
    (void)memcpy(f.data, data, 8u);
    if (!mrs_hal_can_transmit(&f)) {
        sv->tx_refused++;
    }
}

mrs_status_t mrs_ecu_service(mrs_ecu_t *e, mrs_service_t *sv)
{
    if ((e == NULL) || (sv == NULL)) {
        return MRS_ERR_NULL;
    }
    mrs_can_frame_t f;
    /* bounded: a controller that never runs empty cannot hold the period (and its time bound holds) */
    for (uint32_t k = 0u; (k < MRS_SERVICE_RX_MAX) && mrs_hal_can_receive(&f); k++) {
        sv->rx_frames++;
        (void)mrs_ecu_rx(e, &f); /* every outcome is counted by the receivers and reported in STATUS */
    }
    mrs_ecu_tx_t tx;
    const mrs_status_t st = mrs_ecu_period(e, &tx);
    sv->periods++;
    if (st != MRS_OK) {
        mrs_hal_set_current(0);
        sv->failed++;
        return st;
    }
    mrs_hal_set_current(e->out.current);
    service_send(sv, MRS_FRAME_CURRENT_ID, tx.current);
    sv->bus = mrs_hal_can_state();
    uint16_t bus_fault = 0u;
    if (sv->bus == MRS_BUS_OFF) {
        bus_fault = MRS_FAULT_BUS_OFF;
    } else if (sv->bus != MRS_BUS_ACTIVE) {
        bus_fault = MRS_FAULT_BUS_PASSIVE;
    } else {
        /* error active: nothing to report */
    }
    sv->bus_faults = (uint16_t)(sv->bus_faults | bus_fault);
    e->out.faults = (uint16_t)(e->out.faults | bus_fault);
    if (tx.status_due) { /* what the bus did since the last STATUS, not only now */
        uint8_t status[8];
        e->out.faults = (uint16_t)(e->out.faults | sv->bus_faults);
        if (mrs_ecu_status(e, status) == MRS_OK) {
            service_send(sv, MRS_FRAME_STATUS_ID, status);
            sv->bus_faults = 0u;
        }
    }
    mrs_hal_watchdog_kick();
    return MRS_OK;
}
