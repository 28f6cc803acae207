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
    printf("%d passed, %d failed\n", g_pass, g_fail);
    return g_fail == 0 ? 0 : 1;
}
