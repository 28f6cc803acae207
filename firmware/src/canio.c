/**
 * @file canio.c
 * @brief The ECU's CAN side; see canio.h.
 */
#include "mrs/canio.h"

#include <stddef.h>
#include <string.h>

#include "mrs/assert.h"
#include "mrs/fixed.h"
#include "mrs_frames.h"

#if !defined(MRS_FRAMES_API) || (MRS_FRAMES_API != 1)
#error "mrs_frames.h has another codec interface: regenerate it (python -m mrseat.gen.dbc)"
#endif

bool mrs_canio_cfg_ok(const mrs_canio_cfg_t *cfg)
{
    return (cfg != NULL) && mrs_e2e_rx_cfg_ok(&cfg->rx) && mrs_e2e_sm_cfg_ok(&cfg->sm);
}

void mrs_canio_init(mrs_canio_t *io, const mrs_canio_cfg_t *cfg)
{
    (void)memset(io, 0, sizeof *io);
    io->cfg = cfg;
    mrs_e2e_rx_init(&io->rx_sensor, &cfg->rx);
    mrs_e2e_rx_init(&io->rx_force, &cfg->rx);
    mrs_e2e_sm_init(&io->sm_sensor);
    mrs_e2e_sm_init(&io->sm_force);
    io->age = UINT16_MAX;
    io->last.cmd_age = 0u; /* the CAN ECU has no command path of its own, and is always enabled: */
    io->last.enable = true; /* constant for every sample, set once */
    io->st_sensor = (mrs_rx_status_t)MRS_E2E_NO_NEW_DATA;
    io->st_force = (mrs_rx_status_t)MRS_E2E_NO_NEW_DATA;
}

static void count_form_error(mrs_canio_t *io)
{
    if (io->form_errors < UINT16_MAX) {
        io->form_errors++;
    }
}

/* The form of a frame: 0 for an 11-bit data frame of 8 bytes, else its MRS_RX_* outcome. */
static mrs_rx_status_t form(const mrs_can_frame_t *f)
{
    mrs_rx_status_t st = 0u;
    if ((f->id & MRS_CAN_RTR_FLAG) != 0u) {
        st = (mrs_rx_status_t)MRS_RX_REMOTE;
    } else if ((f->id & MRS_CAN_EFF_FLAG) != 0u) {
        st = (mrs_rx_status_t)MRS_RX_EXTENDED;
    } else if ((f->id != MRS_FRAME_SENSOR_ID) && (f->id != MRS_FRAME_FORCE_ID)) {
        st = (mrs_rx_status_t)MRS_RX_UNKNOWN_ID;
    } else if (f->dlc != 8u) {
        st = (mrs_rx_status_t)MRS_RX_WRONG_DLC;
    } else {
        /* an 11-bit data frame of 8 bytes on one of the ECU's identifiers */
    }
    return st;
}

/* A frame of the wrong form (remote, extended, unknown identifier, wrong DLC): counted; on one of the ECU's
 * identifiers, an error of that stream for its state machine. */
static mrs_rx_status_t rx_malformed(mrs_canio_t *io, const mrs_can_frame_t *f)
{
    const uint32_t id = f->id & ~MRS_CAN_RTR_FLAG; /* a remote frame on an 11-bit identifier still names it */
    const bool sensor = id == MRS_FRAME_SENSOR_ID;
    const mrs_rx_status_t bad = form(f);
    MRS_ASSERT(bad != 0u); /* the well-formed frames took the paths of mrs_canio_rx_frame */
    count_form_error(io);
    if (sensor || (id == MRS_FRAME_FORCE_ID)) { /* remote or short: a broken frame of that stream */
        mrs_e2e_sm_t *sm = sensor ? &io->sm_sensor : &io->sm_force;
        /* a check of that stream's receiver without valid new data: the allowed jump widens, as for a
         * corrupted frame */
        (void)mrs_e2e_rx_no_data(sensor ? &io->rx_sensor : &io->rx_force);
        (void)mrs_e2e_sm_check(sm, &io->cfg->sm, mrs_e2e_sm_class(MRS_E2E_WRONG_CRC, true));
        if (sensor) {
            io->period = (uint8_t)(io->period | MRS_CANIO_SEEN);
            io->st_sensor = bad;
        } else {
            io->st_force = bad;
        }
    }
    return bad;
}

static mrs_rx_status_t rx_sensor(mrs_canio_t *io, const uint8_t data[8])
{
    uint32_t seen = MRS_CANIO_SEEN;
    const mrs_e2e_status_t st =
        mrs_e2e_p01_check_seeded(&io->rx_sensor, &io->cfg->rx, data, 8u, MRS_FRAME_SENSOR_E2E_SEED, true);
    io->st_sensor = (mrs_rx_status_t)st;
    const bool valid = mrs_e2e_sm_check(&io->sm_sensor, &io->cfg->sm, mrs_e2e_sm_class(st, false)) ==
                       MRS_E2E_SM_VALID;
    if (mrs_e2e_usable(st)) {
        seen |= MRS_CANIO_USABLE;
        if (valid) {
            mrs_frame_sensor_t fs;
            mrs_frame_sensor_unpack(&fs, data);
            io->last.x_rel = mrs_frame_sensor_x_rel_to_q(fs.x_rel);
            io->last.v_rel = mrs_frame_sensor_v_rel_to_q(fs.v_rel);
            io->last.a_floor = mrs_frame_sensor_a_floor_to_q(fs.a_floor);
            io->last.a_seat = mrs_frame_sensor_a_seat_to_q(fs.a_seat);
            seen |= MRS_CANIO_TAKEN;
            io->have_sensor = true;
        }
    }
    io->period = (uint8_t)(io->period | seen);
    return (mrs_rx_status_t)st;
}

static mrs_rx_status_t rx_force(mrs_canio_t *io, const uint8_t data[8])
{
    const mrs_e2e_status_t st =
        mrs_e2e_p01_check_seeded(&io->rx_force, &io->cfg->rx, data, 8u, MRS_FRAME_FORCE_E2E_SEED, true);
    io->st_force = (mrs_rx_status_t)st;
    const bool valid = mrs_e2e_sm_check(&io->sm_force, &io->cfg->sm, mrs_e2e_sm_class(st, false)) ==
                       MRS_E2E_SM_VALID;
    if (mrs_e2e_usable(st) && valid) { /* a rejected frame widened the allowed jump in its check */
        mrs_frame_force_t ff;
        mrs_frame_force_unpack(&ff, data);
        io->monitor.force = mrs_frame_force_force_to_q(ff.force);
        io->monitor.weight = (uint8_t)ff.w_setting;
        io->fresh_force = true;
    } else {
        /* valid frame, the state machine not (yet) VALID: not taken */
    }
    return (mrs_rx_status_t)st;
}

mrs_rx_status_t mrs_canio_rx_frame(mrs_canio_t *io, const mrs_can_frame_t *f)
{
    /* an identifier equal to one of the ECU's has neither the extended nor the remote flag set: with DLC 8,
     * these two tests are form() finding nothing */
    if (MRS_LIKELY(f->dlc == 8u)) {
        if (MRS_LIKELY(f->id == MRS_FRAME_SENSOR_ID)) {
            return rx_sensor(io, f->data);
        }
        if (f->id == MRS_FRAME_FORCE_ID) {
            return rx_force(io, f->data);
        }
    }
    return rx_malformed(io, f);
}

const mrs_sensors_t *mrs_canio_sample_in_place(mrs_canio_t *io)
{
    const uint32_t seen = io->period;
    if ((seen & MRS_CANIO_SEEN) == 0u) {
        /* nothing arrived: a check without new data for the receiver and the state machine */
        io->st_sensor = (mrs_rx_status_t)mrs_e2e_rx_no_data(&io->rx_sensor);
        (void)mrs_e2e_sm_check(&io->sm_sensor, &io->cfg->sm, MRS_E2E_SM_CLASS_NONE);
    } else {
        /* frames arrived: each one's check widened the allowed jump or took a valid counter */
    }
    if ((seen & MRS_CANIO_TAKEN) != 0u) {
        io->age = 0u;
    } else if (io->age < UINT16_MAX) {
        io->age++;
    } else {
        /* saturated: stays stale */
    }
    io->last.sample_age = io->have_sensor ? io->age : UINT16_MAX;
    io->period = 0u;
    return &io->last;
}

void mrs_canio_sample(mrs_canio_t *io, mrs_sensors_t *out)
{
    *out = *mrs_canio_sample_in_place(io);
}

void mrs_canio_current_frame(mrs_canio_t *io, int32_t current_q16, uint8_t mode, uint8_t out[8])
{
    mrs_frame_current_t f;
    (void)memset(&f, 0, sizeof f);
    f.i_cmd = (uint32_t)mrs_clamp_s32(mrs_mul_coef(current_q16, MRS_FRAME_CURRENT_I_CMD_FROM_Q),
                                      MRS_FRAME_CURRENT_I_CMD_RAW_MIN, MRS_FRAME_CURRENT_I_CMD_RAW_MAX);
    f.mode = (uint32_t)(mode & 0x0Fu);
    mrs_frame_current_pack(out, &f);
    mrs_e2e_p01_protect_seeded(out, 8u, MRS_FRAME_CURRENT_E2E_SEED, &io->ctr_current);
}

void mrs_canio_status_frame(mrs_canio_t *io, const mrs_output_t *o, uint8_t out[8])
{
    mrs_frame_status_t f;
    (void)memset(&f, 0, sizeof f);
    f.state = (uint32_t)(o->state & 0x0Fu);
    f.faults = (uint32_t)o->faults;
    f.e2e_sensor = (uint32_t)io->st_sensor;
    f.e2e_force = (uint32_t)io->st_force;
    f.sm_sensor = (uint32_t)io->sm_sensor.state;
    f.sm_force = (uint32_t)io->sm_force.state;
    f.rx_errors = (io->form_errors > 15u) ? 15u : (uint32_t)io->form_errors;
    const uint32_t lost = (uint32_t)io->rx_sensor.lost + (uint32_t)io->rx_force.lost;
    f.lost_frames = (lost > 0xFFFFu) ? 0xFFFFu : lost;
    mrs_frame_status_pack(out, &f);
    mrs_e2e_p01_protect_seeded(out, 8u, MRS_FRAME_STATUS_E2E_SEED, &io->ctr_status);
}
