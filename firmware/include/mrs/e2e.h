/**
 * @file e2e.h
 * @brief End-to-end protection of CAN frames, AUTOSAR E2E Profile 1 style (DOMAIN.md section 6).
 *
 * Frame layout (src/mrseat/data/mrseat.dbc): byte 0 the CRC, the low nibble of byte 1 the
 * alive counter 0..14, the rest data. CRC-8 SAE J1850 (polynomial 0x1D,
 * MSB first); Profile 1 runs it with start value 0x00 and no final XOR over
 * the Data ID's low byte, its high byte, then the frame bytes 1..len-1.
 * (Plain CRC-8 SAE J1850 with start and final XOR 0xFF has the check value 0x4B
 * for "123456789".) The receiver (DOMAIN.md section 9): MaxDeltaCounter that grows
 * with each check without new data, INITIAL, resynchronisation; on top of it the E2E state
 * machine (NODATA, INIT, VALID, INVALID over a window of recent checks) decides whether data
 * may be used: only OK and OK_SOME_LOST frames while VALID are (canio.h).
 */
#ifndef MRS_E2E_H
#define MRS_E2E_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "mrs/compiler.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Receiver outcomes of one check (AUTOSAR E2E_P01CheckStatusType, own values). */
typedef enum {
    MRS_E2E_OK = 0,             /**< valid, counter advanced by one */
    MRS_E2E_OK_SOME_LOST = 1,   /**< valid, counter advanced by 2..max_delta: frames were lost */
    MRS_E2E_REPEATED = 2,       /**< valid CRC, the counter of the last valid frame again: not new */
    MRS_E2E_WRONG_SEQUENCE = 3, /**< valid CRC, counter jumped beyond max_delta (or is 15): not used */
    MRS_E2E_WRONG_CRC = 4,      /**< corrupted, or another Data ID: not used */
    MRS_E2E_NO_NEW_DATA = 5,    /**< no frame arrived for this check */
    MRS_E2E_INITIAL = 6,        /**< the first valid frame: its counter is taken, its data not yet used */
    MRS_E2E_SYNC = 7            /**< resynchronised after a wrong sequence (see mrs_e2e_rx_cfg_t): not used */
} mrs_e2e_status_t;

/** Whether a frame with this outcome may be used (OK or OK-SOME-LOST; everything else is discarded). */
static inline bool mrs_e2e_usable(mrs_e2e_status_t st)
{
    return (st == MRS_E2E_OK) || (st == MRS_E2E_OK_SOME_LOST);
}

/** Highest alive-counter value of Profile 1 (the counter counts 0..14). */
#define MRS_E2E_COUNTER_MAX 14u

/** mrs_e2e_rx_t.next before a first frame: no received counter (0..15) equals it. */
#define MRS_E2E_NO_COUNTER 0xFFu

/**
 * Receiver configuration for one Data ID (DOMAIN.md section 9).
 *
 * MaxDeltaCounter (AUTOSAR E2E_P01Check): every check, with new data or without, first lets the allowed
 * counter jump grow by one (up to 14); a valid frame (INITIAL, OK, OK_SOME_LOST, SYNC) sets it back to
 * max_delta_init. So a check without data (mrs_e2e_rx_no_data(): a period without a frame) and a check of a
 * frame that is rejected (WRONG_CRC, REPEATED, WRONG_SEQUENCE, a frame too short) widen it alike: two
 * corrupted frames cost what two lost frames cost. With one check a period, the jump allowed at the first
 * frame after n periods without a valid one is max_delta_init + n + 1 (the configuration's 1: a gap of n
 * frames is OK_SOME_LOST up to 13).
 * Resynchronisation: after a wrong sequence the receiver keeps its last valid counter (a replayed old
 * frame cannot pull it away from the genuine stream) and takes a new one only after sync_frames frames in
 * sequence with each other and no valid frame between (a sender that restarted its counter).
 */
typedef struct {
    uint8_t max_delta_init; /**< MaxDeltaCounterInit: the allowed jump, less one, at the check after a valid
                                 frame, 1..14 */
    uint8_t sync_frames;    /**< in-sequence frames that resynchronise after a wrong sequence, 1..14 */
} mrs_e2e_rx_cfg_t;

/** Receiver state for one Data ID. */
typedef struct {
    uint8_t max_delta; /**< allowed counter jump now (max_delta_init .. 14) */
    uint8_t next;      /**< the counter after the last valid one (0..14); MRS_E2E_NO_COUNTER before a first
                            frame has been taken (INITIAL) */
    uint8_t cand;      /**< counter of the last out-of-sequence frame (resynchronisation candidate) */
    uint8_t cand_n;    /**< out-of-sequence frames in sequence with each other so far */
    uint16_t lost;     /**< frames counted lost (saturating) */
} mrs_e2e_rx_t;

/** The E2E state machine's states (AUTOSAR E2E_SMStateType). */
typedef enum {
    MRS_E2E_SM_NODATA = 0,  /**< nothing but missing or erroneous data yet */
    MRS_E2E_SM_INIT = 1,    /**< data arrives, not yet enough of it valid */
    MRS_E2E_SM_VALID = 2,   /**< the data may be used */
    MRS_E2E_SM_INVALID = 3  /**< too many errors or too few valid frames in the window */
} mrs_e2e_sm_state_t;

/** Largest window of the state machine. */
#define MRS_E2E_SM_WINDOW_MAX 16u

/** Classes of a check in the state machine's window. */
#define MRS_E2E_SM_CLASS_NONE 0u  /**< no new data */
#define MRS_E2E_SM_CLASS_OK 1u    /**< OK or OK_SOME_LOST */
#define MRS_E2E_SM_CLASS_ERROR 2u /**< WRONG_CRC, or a frame of the wrong form */
#define MRS_E2E_SM_CLASS_OTHER 3u /**< REPEATED, WRONG_SEQUENCE, INITIAL, SYNC */

/**
 * The state machine's configuration (AUTOSAR E2E_SMConfigType with one window for all states): over the
 * last `window` checks it counts the OK ones (OK, OK_SOME_LOST) and the errors (WRONG_CRC and frames of
 * the wrong form, canio.h); REPEATED, WRONG_SEQUENCE, NO_NEW_DATA, INITIAL and SYNC count as neither.
 * NODATA goes INIT with the first check that is neither an error nor without data; INIT goes VALID with at least min_ok_init OK and at most max_err_init errors, INVALID with more errors;
 * VALID stays with at least min_ok_valid and at most max_err_valid; INVALID goes VALID again with at least
 * min_ok_invalid and at most max_err_invalid.
 */
typedef struct {
    uint8_t window;         /**< checks in the window, 1..MRS_E2E_SM_WINDOW_MAX */
    uint8_t min_ok_init;    /**< INIT -> VALID: OK checks at least */
    uint8_t max_err_init;   /**< INIT -> VALID: errors at most (more: INVALID) */
    uint8_t min_ok_valid;   /**< VALID stays VALID: OK checks at least */
    uint8_t max_err_valid;  /**< VALID stays VALID: errors at most */
    uint8_t min_ok_invalid; /**< INVALID -> VALID: OK checks at least */
    uint8_t max_err_invalid; /**< INVALID -> VALID: errors at most */
} mrs_e2e_sm_cfg_t;

/**
 * The state machine's state: the window of the last checks as two bit histories in one word, and their
 * counts in another, each a pair of 16-bit lanes (OK in the low lane, errors in the high one) that one
 * shift, one mask and one add update together (the window is at most 16 checks).
 */
typedef struct {
    uint32_t hist;            /**< bit k (k < window): the check k back was OK; bit 16 + k: it was an error */
    uint32_t counts;          /**< OK checks in the window (bits 0..15), errors in it (bits 16..31) */
    mrs_e2e_sm_state_t state; /**< the state after the last check */
} mrs_e2e_sm_t;

/** OK checks in the state machine's window. */
static inline uint8_t mrs_e2e_sm_ok(const mrs_e2e_sm_t *sm)
{
    return (uint8_t)(sm->counts & 0xFFFFu);
}

/** Errors in the state machine's window. */
static inline uint8_t mrs_e2e_sm_err(const mrs_e2e_sm_t *sm)
{
    return (uint8_t)(sm->counts >> 16);
}

/** CRC-8 SAE J1850 over n bytes with the given start value and final XOR. */
uint8_t mrs_crc8_j1850(const uint8_t *d, size_t n, uint8_t start, uint8_t xorout);

/**
 * The Profile 1 CRC over data_id's low and high byte: the start of every frame's CRC for that Data ID.
 * The *_seeded calls take it instead of the Data ID (src/mrseat/data/mrseat.dbc's IDs have theirs generated as
 * MRS_FRAME_<F>_E2E_SEED): two table look-ups fewer per frame wherever the compiler cannot fold them
 * (the unity build on target does).
 */
uint8_t mrs_e2e_p01_seed(uint16_t data_id);

/** The Profile 1 CRC of a frame of len (2..8) bytes for data_id. */
uint8_t mrs_e2e_p01_crc(const uint8_t *frame, size_t len, uint16_t data_id);

/** mrs_e2e_p01_crc with the Data ID's seed (mrs_e2e_p01_seed). */
uint8_t mrs_e2e_p01_crc_seeded(const uint8_t *frame, size_t len, uint8_t seed);

/** Write *counter into the frame, then its CRC; advance *counter (0..14, wrapping). */
void mrs_e2e_p01_protect(uint8_t *frame, size_t len, uint16_t data_id, uint8_t *counter);

/** mrs_e2e_p01_protect with the Data ID's seed. */
void mrs_e2e_p01_protect_seeded(uint8_t *frame, size_t len, uint8_t seed, uint8_t *counter);

/** Whether a receiver configuration is usable (both counts in 1..14). */
bool mrs_e2e_rx_cfg_ok(const mrs_e2e_rx_cfg_t *c);

/** Reset a receiver: no frame yet, the allowed jump at its initial value. */
void mrs_e2e_rx_init(mrs_e2e_rx_t *s, const mrs_e2e_rx_cfg_t *c);

/** A check without new data: the allowed jump grows by one (to 14); NO_NEW_DATA. */
mrs_e2e_status_t mrs_e2e_rx_no_data(mrs_e2e_rx_t *s);

/** Check a received frame of len (2..8) bytes for data_id (new_data false: mrs_e2e_rx_no_data()); the allowed
 * jump grows by one first, as at every check. A frame shorter than 2 bytes (no CRC and counter) is WRONG_CRC,
 * its bytes not read. */
mrs_e2e_status_t mrs_e2e_p01_check(mrs_e2e_rx_t *s, const mrs_e2e_rx_cfg_t *c, const uint8_t *frame, size_t len,
                                   uint16_t data_id, bool new_data);

/** mrs_e2e_p01_check with the Data ID's seed. */
mrs_e2e_status_t mrs_e2e_p01_check_seeded(mrs_e2e_rx_t *s, const mrs_e2e_rx_cfg_t *c, const uint8_t *frame,
                                          size_t len, uint8_t seed, bool new_data);

/** Whether a state machine configuration is usable (window 1..MRS_E2E_SM_WINDOW_MAX, counts within it). */
bool mrs_e2e_sm_cfg_ok(const mrs_e2e_sm_cfg_t *c);

/** Reset the state machine to NODATA with an empty window. */
void mrs_e2e_sm_init(mrs_e2e_sm_t *sm);

/** Class of an outcome in the window (MRS_E2E_SM_CLASS_*; form_error: a frame of the wrong form). */
uint8_t mrs_e2e_sm_class(mrs_e2e_status_t st, bool form_error);

/** One check's class (mrs_e2e_sm_class) into the window; returns the new state. */
mrs_e2e_sm_state_t mrs_e2e_sm_check(mrs_e2e_sm_t *sm, const mrs_e2e_sm_cfg_t *c, uint8_t cls);

#ifdef __cplusplus
}
#endif

#endif /* MRS_E2E_H */
