/**
 * @file e2e.h
 * @brief End-to-end protection of CAN frames, AUTOSAR E2E Profile 1 style (DOMAIN.md section 6).
 *
 * Frame layout (hil/mrseat.dbc): byte 0 the CRC, the low nibble of byte 1 the
 * alive counter 0..14, the rest data. CRC-8 SAE J1850 (polynomial 0x1D,
 * MSB first); Profile 1 runs it with start value 0x00 and no final XOR over
 * the Data ID's low byte, its high byte, then the frame bytes 1..len-1.
 * (Plain CRC-8 SAE J1850 with start and final XOR 0xFF has the check value 0x4B
 * for "123456789".) The receiver's outcomes drive what the ECU does: only OK
 * and OK_SOME_LOST frames are used.
 */
#ifndef MRS_E2E_H
#define MRS_E2E_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Receiver outcomes. */
typedef enum {
    MRS_E2E_OK = 0,             /**< valid, counter advanced by one (or the first frame) */
    MRS_E2E_OK_SOME_LOST = 1,   /**< valid, counter jumped by 2..max_delta: frames were lost */
    MRS_E2E_REPEATED = 2,       /**< valid CRC, same counter again: not new */
    MRS_E2E_WRONG_SEQUENCE = 3, /**< valid CRC, counter jumped too far (or is 15): not used */
    MRS_E2E_WRONG_CRC = 4,      /**< corrupted, or another Data ID: not used */
    MRS_E2E_NO_NEW_DATA = 5     /**< no frame arrived this period */
} mrs_e2e_status_t;

/** Whether a frame with this outcome may be used (OK or OK-SOME-LOST; everything else is discarded). */
static inline bool mrs_e2e_usable(mrs_e2e_status_t st)
{
    return (st == MRS_E2E_OK) || (st == MRS_E2E_OK_SOME_LOST);
}

/** Highest alive-counter value of Profile 1 (the counter counts 0..14). */
#define MRS_E2E_COUNTER_MAX 14u

/** Receiver state for one Data ID. */
typedef struct {
    uint8_t max_delta; /**< largest accepted counter jump (>= 1) */
    uint8_t last;      /**< last accepted counter */
    bool synced;       /**< a frame has been accepted */
    uint16_t lost;     /**< frames counted lost (saturating) */
} mrs_e2e_rx_t;

/** CRC-8 SAE J1850 over n bytes with the given start value and final XOR. */
uint8_t mrs_crc8_j1850(const uint8_t *d, size_t n, uint8_t start, uint8_t xorout);

/**
 * The Profile 1 CRC over data_id's low and high byte: the start of every frame's CRC for that Data ID.
 * The *_seeded calls take it instead of the Data ID (hil/mrseat.dbc's IDs have theirs generated as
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

void mrs_e2e_rx_init(mrs_e2e_rx_t *s, uint8_t max_delta);

/** Check a received frame (new_data false: none arrived this period). */
mrs_e2e_status_t mrs_e2e_p01_check(mrs_e2e_rx_t *s, const uint8_t *frame, size_t len, uint16_t data_id,
                                   bool new_data);

/** mrs_e2e_p01_check with the Data ID's seed. */
mrs_e2e_status_t mrs_e2e_p01_check_seeded(mrs_e2e_rx_t *s, const uint8_t *frame, size_t len, uint8_t seed,
                                          bool new_data);

#ifdef __cplusplus
}
#endif

#endif /* MRS_E2E_H */
