/**
 * @file e2e.c
 * @brief E2E Profile 1 protection; see e2e.h.
 */
#include "mrs/e2e.h"

#include "mrs_tables.h"

/* One byte of CRC-8 SAE J1850: a lookup in the generated 256-byte table (tools/gen_tables.py). */
static inline uint8_t crc8_step(uint8_t crc, uint8_t byte)
{
    return mrs_tab_crc8_j1850[(uint8_t)(crc ^ byte)];
}

uint8_t mrs_crc8_j1850(const uint8_t *d, size_t n, uint8_t start, uint8_t xorout)
{
    uint8_t c = start;
    for (size_t k = 0u; k < n; k++) {
        c = crc8_step(c, d[k]);
    }
    return (uint8_t)(c ^ xorout);
}

uint8_t mrs_e2e_p01_seed(uint16_t data_id)
{
    return crc8_step(crc8_step(0x00u, (uint8_t)(data_id & 0xFFu)), (uint8_t)(data_id >> 8));
}

uint8_t mrs_e2e_p01_crc_seeded(const uint8_t *frame, size_t len, uint8_t seed)
{
    uint8_t c = seed;
    if (len == 8u) { /* every frame of the ECU: straight-line, the same value as the loop */
        c = crc8_step(c, frame[1]);
        c = crc8_step(c, frame[2]);
        c = crc8_step(c, frame[3]);
        c = crc8_step(c, frame[4]);
        c = crc8_step(c, frame[5]);
        c = crc8_step(c, frame[6]);
        return crc8_step(c, frame[7]);
    }
    for (size_t k = 1u; k < len; k++) {
        c = crc8_step(c, frame[k]);
    }
    return c;
}

uint8_t mrs_e2e_p01_crc(const uint8_t *frame, size_t len, uint16_t data_id)
{
    return mrs_e2e_p01_crc_seeded(frame, len, mrs_e2e_p01_seed(data_id));
}

void mrs_e2e_p01_protect_seeded(uint8_t *frame, size_t len, uint8_t seed, uint8_t *counter)
{
    uint8_t ctr = *counter;
    if (ctr > MRS_E2E_COUNTER_MAX) {
        ctr = 0u;
    }
    frame[1] = (uint8_t)((frame[1] & 0xF0u) | ctr);
    frame[0] = mrs_e2e_p01_crc_seeded(frame, len, seed);
    if (ctr >= MRS_E2E_COUNTER_MAX) {
        *counter = 0u;
    } else {
        *counter = (uint8_t)(ctr + 1u);
    }
}

void mrs_e2e_p01_protect(uint8_t *frame, size_t len, uint16_t data_id, uint8_t *counter)
{
    mrs_e2e_p01_protect_seeded(frame, len, mrs_e2e_p01_seed(data_id), counter);
}

void mrs_e2e_rx_init(mrs_e2e_rx_t *s, uint8_t max_delta)
{
    s->max_delta = max_delta;
    if (max_delta == 0u) {
        s->max_delta = 1u;
    }
    s->last = 0u;
    s->synced = false;
    s->lost = 0u;
}

mrs_e2e_status_t mrs_e2e_p01_check_seeded(mrs_e2e_rx_t *s, const uint8_t *frame, size_t len, uint8_t seed,
                                          bool new_data)
{
    if (!new_data) {
        return MRS_E2E_NO_NEW_DATA;
    }
    if (frame[0] != mrs_e2e_p01_crc_seeded(frame, len, seed)) {
        return MRS_E2E_WRONG_CRC;
    }
    const uint8_t ctr = (uint8_t)(frame[1] & 0x0Fu);
    if (ctr > MRS_E2E_COUNTER_MAX) {
        return MRS_E2E_WRONG_SEQUENCE;
    }
    if (!s->synced) {
        s->synced = true;
        s->last = ctr;
        return MRS_E2E_OK;
    }
    /* (ctr - last) mod 15: both are in 0..14 */
    const uint8_t delta = (ctr >= s->last) ? (uint8_t)(ctr - s->last)
                                           : (uint8_t)((ctr + (MRS_E2E_COUNTER_MAX + 1u)) - s->last);
    mrs_e2e_status_t st;
    if (delta == 0u) {
        return MRS_E2E_REPEATED;
    } else if (delta == 1u) {
        st = MRS_E2E_OK;
    } else if (delta <= s->max_delta) {
        st = MRS_E2E_OK_SOME_LOST;
        const uint32_t sum = (uint32_t)s->lost + (uint32_t)delta - 1u;
        s->lost = (sum > 0xFFFFu) ? (uint16_t)0xFFFFu : (uint16_t)sum;
    } else {
        st = MRS_E2E_WRONG_SEQUENCE;
    }
    s->last = ctr; /* resynchronise: the next consecutive frame is OK again */
    return st;
}

mrs_e2e_status_t mrs_e2e_p01_check(mrs_e2e_rx_t *s, const uint8_t *frame, size_t len, uint16_t data_id,
                                   bool new_data)
{
    return mrs_e2e_p01_check_seeded(s, frame, len, mrs_e2e_p01_seed(data_id), new_data);
}
