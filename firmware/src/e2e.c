/**
 * @file e2e.c
 * @brief E2E Profile 1 protection; see e2e.h.
 */
#include "mrs/e2e.h"

#include "mrs/assert.h"

#include "mrs_tables.h"

/* One byte of CRC-8 SAE J1850: a lookup in the generated 256-byte table (src/mrseat/gen/tables.py). */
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

bool mrs_e2e_rx_cfg_ok(const mrs_e2e_rx_cfg_t *c)
{
    return (c->max_delta_init >= 1u) && (c->max_delta_init <= MRS_E2E_COUNTER_MAX) && (c->sync_frames >= 1u) &&
           (c->sync_frames <= MRS_E2E_COUNTER_MAX);
}

void mrs_e2e_rx_init(mrs_e2e_rx_t *s, const mrs_e2e_rx_cfg_t *c)
{
    s->max_delta = c->max_delta_init;
    s->next = MRS_E2E_NO_COUNTER;
    s->cand = 0u;
    s->cand_n = 0u;
    s->lost = 0u;
}

/* Every check, new data or not, first widens the allowed jump (AUTOSAR E2E_P01Check: MaxDeltaCounter). */
static inline void widen(mrs_e2e_rx_t *s)
{
    if (s->max_delta < MRS_E2E_COUNTER_MAX) {
        s->max_delta++;
    }
}

mrs_e2e_status_t mrs_e2e_rx_no_data(mrs_e2e_rx_t *s)
{
    widen(s);
    return MRS_E2E_NO_NEW_DATA;
}

/* A valid counter: taken, the allowed jump back at its initial value, no resynchronisation pending. */
static void take(mrs_e2e_rx_t *s, const mrs_e2e_rx_cfg_t *c, uint8_t ctr)
{
    s->next = (ctr >= MRS_E2E_COUNTER_MAX) ? 0u : (uint8_t)(ctr + 1u);
    s->max_delta = c->max_delta_init;
    s->cand_n = 0u;
}

MRS_ALWAYS_INLINE mrs_e2e_status_t mrs_e2e_p01_check_seeded(mrs_e2e_rx_t *s, const mrs_e2e_rx_cfg_t *c,
                                                            const uint8_t *frame, size_t len, uint8_t seed,
                                                            bool new_data)
{
    if (!new_data) {
        return mrs_e2e_rx_no_data(s);
    }
    if (MRS_UNLIKELY((len < 2u) || (frame[0] != mrs_e2e_p01_crc_seeded(frame, len, seed)))) {
        widen(s);
        return MRS_E2E_WRONG_CRC;
    }
    const uint8_t ctr = (uint8_t)(frame[1] & 0x0Fu);
    if (MRS_LIKELY(ctr == s->next)) { /* the frame after the last: nothing lost (the common case, one test) */
        take(s, c, ctr); /* the allowed jump back at its initial value: the check's widening is moot */
        return MRS_E2E_OK;
    }
    widen(s); /* every other outcome sees (and keeps) the widened jump, as the specification's check does */
    if (ctr > MRS_E2E_COUNTER_MAX) {
        return MRS_E2E_WRONG_SEQUENCE;
    }
    if (s->next == MRS_E2E_NO_COUNTER) { /* the first frame */
        take(s, c, ctr);
        return MRS_E2E_INITIAL;
    }
    /* (ctr - last) mod 15, the last valid counter one before next: both are in 0..14 */
    const uint8_t last = (s->next == 0u) ? (uint8_t)MRS_E2E_COUNTER_MAX : (uint8_t)(s->next - 1u);
    const uint8_t delta = (ctr >= last) ? (uint8_t)(ctr - last)
                                        : (uint8_t)((ctr + (MRS_E2E_COUNTER_MAX + 1u)) - last);
    MRS_ASSERT(delta != 1u); /* ctr == next: taken above */
    if (delta == 0u) {
        return MRS_E2E_REPEATED;
    }
    if (delta <= s->max_delta) {
        const uint32_t sum = (uint32_t)s->lost + (uint32_t)delta - 1u;
        s->lost = (sum > 0xFFFFu) ? (uint16_t)0xFFFFu : (uint16_t)sum;
        take(s, c, ctr);
        return MRS_E2E_OK_SOME_LOST;
    }
    /* out of sequence: the last valid counter stays; a run of frames in sequence with each other (and no
     * valid frame between, take() clears the run) is a sender that restarted: resynchronise to it */
    const uint8_t next = (s->cand >= MRS_E2E_COUNTER_MAX) ? 0u : (uint8_t)(s->cand + 1u);
    s->cand_n = ((s->cand_n > 0u) && (ctr == next)) ? (uint8_t)(s->cand_n + 1u) : 1u;
    s->cand = ctr;
    if (s->cand_n >= c->sync_frames) {
        take(s, c, ctr);
        return MRS_E2E_SYNC;
    }
    return MRS_E2E_WRONG_SEQUENCE;
}

mrs_e2e_status_t mrs_e2e_p01_check(mrs_e2e_rx_t *s, const mrs_e2e_rx_cfg_t *c, const uint8_t *frame, size_t len,
                                   uint16_t data_id, bool new_data)
{
    return mrs_e2e_p01_check_seeded(s, c, frame, len, mrs_e2e_p01_seed(data_id), new_data);
}

bool mrs_e2e_sm_cfg_ok(const mrs_e2e_sm_cfg_t *c)
{
    const uint8_t w = c->window;
    return (w >= 1u) && (w <= MRS_E2E_SM_WINDOW_MAX) && (c->min_ok_init <= w) && (c->min_ok_valid <= w) &&
           (c->min_ok_invalid <= w) && (c->max_err_init <= w) && (c->max_err_valid <= w) && (c->max_err_invalid <= w);
}

void mrs_e2e_sm_init(mrs_e2e_sm_t *sm)
{
    sm->hist = 0u;
    sm->counts = 0u;
    sm->state = MRS_E2E_SM_NODATA;
}

MRS_ALWAYS_INLINE uint8_t mrs_e2e_sm_class(mrs_e2e_status_t st, bool form_error)
{
    /* the class of each check outcome, in mrs_e2e_status_t order (a form error is an error too) */
    static const uint8_t sm_class_of[8] = {
        MRS_E2E_SM_CLASS_OK,    /* OK */
        MRS_E2E_SM_CLASS_OK,    /* OK_SOME_LOST */
        MRS_E2E_SM_CLASS_OTHER, /* REPEATED */
        MRS_E2E_SM_CLASS_OTHER, /* WRONG_SEQUENCE */
        MRS_E2E_SM_CLASS_ERROR, /* WRONG_CRC */
        MRS_E2E_SM_CLASS_NONE,  /* NO_NEW_DATA */
        MRS_E2E_SM_CLASS_OTHER, /* INITIAL */
        MRS_E2E_SM_CLASS_OTHER, /* SYNC */
    };
    MRS_ASSERT((uint32_t)st < 8u);
    return form_error ? (uint8_t)MRS_E2E_SM_CLASS_ERROR : sm_class_of[(uint32_t)st & 7u];
}

MRS_ALWAYS_INLINE mrs_e2e_sm_state_t mrs_e2e_sm_check(mrs_e2e_sm_t *sm, const mrs_e2e_sm_cfg_t *c, uint8_t cls)
{
    /* the check entering the window, as lane bits: OK in the low lane, an error in the high one */
    static const uint32_t lanes_of[4] = {0u, 1u, 0x10000u, 0u}; /* NONE, OK, ERROR, OTHER */
    const uint32_t in = lanes_of[cls & 3u];
    /* the check leaving it is bit window - 1 of each lane (the bits above it are never read; the shift's
     * carry from the low lane into the high one is masked off) */
    const uint32_t oldest = (uint32_t)c->window - 1u;
    const uint32_t h = sm->hist;
    const uint32_t out = (h >> oldest) & 0x00010001u;
    sm->hist = ((h << 1) & 0xFFFEFFFEu) | in;
    const uint32_t counts = (sm->counts + in) - out; /* a lane's count holds every bit that leaves it */
    sm->counts = counts;
    const uint32_t ok = counts & 0xFFFFu;
    const uint32_t err = counts >> 16;
    /* VALID, where the machine stays while the stream is healthy, tested first */
    const mrs_e2e_sm_state_t state = sm->state;
    if (MRS_LIKELY(state == MRS_E2E_SM_VALID)) {
        if ((err > c->max_err_valid) || (ok < c->min_ok_valid)) {
            sm->state = MRS_E2E_SM_INVALID;
        }
    } else if (state == MRS_E2E_SM_NODATA) {
        if ((cls == MRS_E2E_SM_CLASS_OK) || (cls == MRS_E2E_SM_CLASS_OTHER)) {
            sm->state = MRS_E2E_SM_INIT;
        }
    } else if (state == MRS_E2E_SM_INIT) {
        if ((err <= c->max_err_init) && (ok >= c->min_ok_init)) {
            sm->state = MRS_E2E_SM_VALID;
        } else if (err > c->max_err_init) {
            sm->state = MRS_E2E_SM_INVALID;
        } else {
            /* stays INIT */
        }
    } else {
        MRS_ASSERT(state == MRS_E2E_SM_INVALID);
        if ((err <= c->max_err_invalid) && (ok >= c->min_ok_invalid)) {
            sm->state = MRS_E2E_SM_VALID;
        }
    }
    return sm->state;
}
