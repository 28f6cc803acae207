/**
 * @file twin.h
 * @brief The offline twin of the HIL's CAN hop, in one call a period (host port, not flashed).
 *
 * What mrseat's frames path does each control period (mrseat.controllers.c_chain.FirmwareController
 * .step_frames, the readable reference in Python), for the compiled closed loop (mrseat.kernel):
 *
 *  1. the FORCE frame made after the previous period's CURRENT (when one was due) goes to the ECU;
 *  2. the plant's readings [SI] become SENSOR's integers (round half away from zero, saturated to each
 *     field's range, each saturation counted), E2E Profile 1 protected with SENSOR's alive counter;
 *  3. the ECU takes SENSOR and runs its period (mrs_ecu_rx, mrs_ecu_period): the CURRENT frame;
 *  4. every mon_every periods the FORCE frame (force, measured current, weight setting) is made;
 *  5. the damper driver checks CURRENT (its own E2E receiver and state machine, the ones it is given) and
 *     applies the last usable command, or after timeout periods without one its safe current.
 *
 * The ECU and the driver's receiver are not owned: the twin points at the objects the Python side made
 * (mrseat.fw.binding.Ecu, mrseat.fw.binding.E2EReceiver), so their state after a compiled run is the state a
 * reference run leaves. The signal table comes from the DBC (mrseat.can.frames), filled in by the caller.
 */
#ifndef MRS_PORT_HOST_TWIN_H
#define MRS_PORT_HOST_TWIN_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/e2e.h"
#include "mrs/ecu.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A frame field: raw = clamp(round_half_away((phys - offset) / scale), lo, hi); phys = raw * scale + offset. */
typedef struct {
    double offset; /**< the DBC's offset, physical units */
    double scale;  /**< the DBC's factor, physical units per step */
    int32_t lo;    /**< the smallest raw value (the DBC's minimum) */
    int32_t hi;    /**< the largest raw value (the DBC's maximum) */
} mrs_twin_signal_t;

/** The physical readings mrs_twin_step reads (X_REL..W_SETTING), and the twin's signal table (same order). */
enum mrs_twin_field {
    MRS_TWIN_X_REL = 0, /**< SENSOR.X_rel, m */
    MRS_TWIN_V_REL,     /**< SENSOR.V_rel, m/s */
    MRS_TWIN_A_SEAT,    /**< SENSOR.A_seat, m/s^2 */
    MRS_TWIN_A_FLOOR,   /**< SENSOR.A_floor, m/s^2 */
    MRS_TWIN_FORCE,     /**< FORCE.Force, N */
    MRS_TWIN_I_MEAS,    /**< FORCE.I_meas, A */
    MRS_TWIN_W_SETTING, /**< FORCE.W_setting, kg */
    MRS_TWIN_I_CMD,     /**< CURRENT.I_cmd, A (table only) */
    MRS_TWIN_SIGNALS    /**< length of the table */
};
/** What mrs_twin_step writes (doubles). */
enum mrs_twin_out {
    MRS_TWIN_CURRENT = 0, /**< the current the driver applies, A */
    MRS_TWIN_F_DEMAND,    /**< the ECU's law demand, Q15.16 N (an integer) */
    MRS_TWIN_F_DESIRED,   /**< after the limiter, Q15.16 N (an integer) */
    MRS_TWIN_FAULTS,      /**< MRS_FAULT_* flags */
    MRS_TWIN_STATE,       /**< MRS_STATE_* */
    MRS_TWIN_CLIPPED,     /**< bit 0..3: SENSOR's X_rel, V_rel, A_seat, A_floor saturated this period */
    MRS_TWIN_OUT          /**< length of the output */
};

/** The twin's state. */
typedef struct {
    mrs_ecu_t *ecu;                     /**< the ECU (not owned) */
    mrs_e2e_rx_t *drv_rx;               /**< the driver's E2E receiver of CURRENT (not owned) */
    const mrs_e2e_rx_cfg_t *drv_rx_cfg; /**< its configuration (not owned) */
    mrs_e2e_sm_t *drv_sm;               /**< the driver's E2E state machine (not owned) */
    const mrs_e2e_sm_cfg_t *drv_sm_cfg; /**< its configuration (not owned) */
    mrs_twin_signal_t sig[MRS_TWIN_SIGNALS]; /**< the frames' fields (the DBC) */
    double safe_current;                /**< the driver's own current without a valid command, A */
    double last_valid;                  /**< the last usable command, A */
    uint32_t timeout;                   /**< periods without a usable command before the safe current */
    uint32_t missing;                   /**< periods since the last usable command */
    uint32_t mon_every;                 /**< FORCE frame interval, periods (>= 1) */
    uint32_t k;                         /**< periods run */
    uint32_t clipped[4];                /**< saturations of SENSOR's X_rel, V_rel, A_seat, A_floor */
    uint32_t outcomes[8];               /**< the driver's E2E outcomes by mrs_e2e_status_t (0..7) */
    uint8_t ctr_sensor;                 /**< SENSOR's alive counter */
    uint8_t ctr_force;                  /**< FORCE's alive counter */
    bool mon_pending;                   /**< a FORCE frame waits for the next period */
    bool applied_safe;                  /**< the last period applied the safe current */
    uint8_t mon[8];                     /**< that FORCE frame */
} mrs_twin_t;

/** One period (the file comment) from the readings in[0..MRS_TWIN_W_SETTING] [SI] into out[MRS_TWIN_OUT]; returns the
 * ECU period's status (MRS_OK, else out is not written). */
mrs_status_t mrs_twin_step(mrs_twin_t *t, const double *in, double *out);

#ifdef __cplusplus
}
#endif

#endif /* MRS_PORT_HOST_TWIN_H */
