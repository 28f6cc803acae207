/**
 * @file test_e2e.c
 * @brief E2E Profile 1 in C: the CRC check value and the receiver's outcomes.
 * The cross-check against the autosar-e2e package is tests/test_hil_frames.py.
 */
#include <stdio.h>
#include <string.h>

#include "mrs/e2e.h"

static int g_fail;
static int g_pass;

#define CHECK(cond)                                                                 \
    do {                                                                            \
        if (cond) {                                                                 \
            g_pass++;                                                               \
        } else {                                                                    \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            g_fail++;                                                               \
        }                                                                           \
    } while (0)

int main(void)
{
    const uint8_t check[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
    CHECK(mrs_crc8_j1850(check, sizeof check, 0xFFu, 0xFFu) == 0x4Bu);

    uint8_t tx[20][8];
    uint8_t ctr = 0u;
    for (int k = 0; k < 20; k++) {
        (void)memset(tx[k], 0, 8);
        tx[k][2] = (uint8_t)k;
        mrs_e2e_p01_protect(tx[k], 8u, 0x0110u, &ctr);
    }
    mrs_e2e_rx_t rx;
    mrs_e2e_rx_init(&rx, 2u);
    CHECK(mrs_e2e_p01_check(&rx, tx[0], 8u, 0x0110u, true) == MRS_E2E_OK);
    CHECK(mrs_e2e_p01_check(&rx, tx[1], 8u, 0x0110u, true) == MRS_E2E_OK);
    CHECK(mrs_e2e_p01_check(&rx, tx[1], 8u, 0x0110u, true) == MRS_E2E_REPEATED);
    CHECK(mrs_e2e_p01_check(&rx, tx[3], 8u, 0x0110u, true) == MRS_E2E_OK_SOME_LOST);
    CHECK(rx.lost == 1u);
    CHECK(mrs_e2e_p01_check(&rx, tx[9], 8u, 0x0110u, true) == MRS_E2E_WRONG_SEQUENCE);
    CHECK(mrs_e2e_p01_check(&rx, tx[10], 8u, 0x0110u, true) == MRS_E2E_OK);
    tx[11][4] ^= 0x01u;
    CHECK(mrs_e2e_p01_check(&rx, tx[11], 8u, 0x0110u, true) == MRS_E2E_WRONG_CRC);
    CHECK(mrs_e2e_p01_check(&rx, tx[12], 8u, 0x0111u, true) == MRS_E2E_WRONG_CRC); /* wrong Data ID */
    CHECK(mrs_e2e_p01_check(&rx, tx[12], 8u, 0x0110u, false) == MRS_E2E_NO_NEW_DATA);
    /* the counter wraps after 14 */
    CHECK((tx[14][1] & 0x0Fu) == 14u && (tx[15][1] & 0x0Fu) == 0u);
    /* across the wrap: 14 -> 0 is one step, 13 -> 1 is three */
    mrs_e2e_rx_t rw;
    mrs_e2e_rx_init(&rw, 3u);
    CHECK(mrs_e2e_p01_check(&rw, tx[14], 8u, 0x0110u, true) == MRS_E2E_OK);
    CHECK(mrs_e2e_p01_check(&rw, tx[15], 8u, 0x0110u, true) == MRS_E2E_OK);
    CHECK(mrs_e2e_p01_check(&rw, tx[13], 8u, 0x0110u, true) == MRS_E2E_WRONG_SEQUENCE); /* 0 -> 13: 13 */
    CHECK(mrs_e2e_p01_check(&rw, tx[16], 8u, 0x0110u, true) == MRS_E2E_OK_SOME_LOST);   /* 13 -> 1: 3 */
    CHECK(rw.lost == 2u);
    /* the seeded calls are the Data ID calls with the Data ID's CRC precomputed */
    const uint8_t seed = mrs_e2e_p01_seed(0x0110u);
    uint8_t a[8] = {0u, 0u, 1u, 2u, 3u, 4u, 5u, 6u};
    uint8_t b[8] = {0u, 0u, 1u, 2u, 3u, 4u, 5u, 6u};
    uint8_t ca = 7u;
    uint8_t cb = 7u;
    mrs_e2e_p01_protect(a, 8u, 0x0110u, &ca);
    mrs_e2e_p01_protect_seeded(b, 8u, seed, &cb);
    CHECK(memcmp(a, b, 8) == 0 && ca == cb);
    CHECK(mrs_e2e_p01_crc_seeded(a, 8u, seed) == mrs_e2e_p01_crc(a, 8u, 0x0110u));
    CHECK(mrs_e2e_p01_crc_seeded(a, 5u, seed) == mrs_e2e_p01_crc(a, 5u, 0x0110u));
    mrs_e2e_rx_t rs;
    mrs_e2e_rx_init(&rs, 2u);
    CHECK(mrs_e2e_p01_check_seeded(&rs, a, 8u, seed, true) == MRS_E2E_OK);
    CHECK(mrs_e2e_p01_check_seeded(&rs, a, 8u, (uint8_t)(seed ^ 1u), true) == MRS_E2E_WRONG_CRC);
    printf("%d passed, %d failed\n", g_pass, g_fail);
    return g_fail == 0 ? 0 : 1;
}
