/**
 * @file fuzz_canio.c
 * @brief libFuzzer target: random CAN frames into the ECU's CAN side and the controller step.
 *
 * The input is a sequence of 10-byte records: a selector byte, a flags byte
 * and 8 payload bytes. The selector picks the identifier (SENSOR, FORCE,
 * CURRENT or any other) and, in its high nibble, the data length (0..15,
 * 8 and above: 8); flag 0x04 sets the extended-identifier flag, 0x08 the
 * remote flag, 0x20 keeps the length (else 8); flag 0x40 makes the frame's
 * E2E header valid first (so the payload's values reach the controller
 * instead of stopping at the CRC); flag 0x80 ends a period (sample,
 * controller step, output frames).
 * Any sanitizer finding, a failing status, or a current outside [0, I_max] aborts.
 *
 * Build (tests/firmware/test_fuzz.py does): clang -fsanitize=fuzzer,address,undefined ...
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_config.h"
#include "mrs/canio.h"
#include "mrs/controller.h"
#include "mrs/e2e.h"
#include "mrs_frames.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    mrs_controller_t c;
    mrs_canio_t io;
    if (mrs_controller_init(&c, &MRS_FUZZ_CFG) != MRS_OK) {
        abort();
    }
    mrs_canio_init(&io, &MRS_FUZZ_CAN_CFG);
    uint8_t ctr[2] = {0u, 0u};
    for (size_t k = 0; k + 10u <= size; k += 10u) {
        const uint8_t sel = data[k];
        const uint8_t flags = data[k + 1u];
        mrs_can_frame_t f;
        uint8_t *frame = f.data;
        memcpy(frame, &data[k + 2u], 8u);
        uint32_t id;
        switch (sel & 3u) {
        case 0u: id = MRS_FRAME_SENSOR_ID; break;
        case 1u: id = MRS_FRAME_FORCE_ID; break;
        case 2u: id = MRS_FRAME_CURRENT_ID; break;
        default: id = (uint32_t)sel << 3; break;
        }
        if (((flags & 0x40u) != 0u) && (id == MRS_FRAME_SENSOR_ID || id == MRS_FRAME_FORCE_ID)) {
            mrs_e2e_p01_protect(frame, 8u, (uint16_t)id, &ctr[id == MRS_FRAME_FORCE_ID ? 1 : 0]);
        }
        const uint8_t dlc = (uint8_t)(sel >> 4);
        f.dlc = ((flags & 0x20u) != 0u) ? ((dlc > 8u) ? 8u : dlc) : 8u;
        f.id = id | (((flags & 0x04u) != 0u) ? MRS_CAN_EFF_FLAG : 0u) | (((flags & 0x08u) != 0u) ? MRS_CAN_RTR_FLAG : 0u);
        const mrs_rx_status_t st = mrs_canio_rx_frame(&io, &f);
        if (st > MRS_RX_UNKNOWN_ID) {
            abort();
        }
        if (io.fresh_force) {
            io.fresh_force = false;
            if (mrs_controller_monitor(&c, &io.monitor) != MRS_OK) {
                abort();
            }
        }
        if ((flags & 0x80u) != 0u) {
            mrs_sensors_t s;
            mrs_output_t out;
            mrs_canio_sample(&io, &s);
            if (mrs_controller_step(&c, &s, &out) != MRS_OK) {
                abort();
            }
            if ((out.current < 0) || (out.current > MRS_FUZZ_CFG.sup.i_max)) {
                abort();
            }
            uint8_t tx[8];
            mrs_canio_current_frame(&io, out.current, (uint8_t)(flags & 3u), tx);
            mrs_canio_status_frame(&io, &out, tx);
        }
    }
    return 0;
}
