/**
 * @file hal_stm32g4.c
 * @brief hal.h for the STM32G474: clocks, FDCAN1 (classic CAN), TIM6 control tick, DAC1 current reference,
 * IWDG, DWT cycle counter. Registers from RM0440 (regs.h); no vendor HAL.
 * The inputs arrive as CAN frames: the input reads are port/common/mrs_hal_can_inputs.c's.
 *
 * CAN: one dual-ID standard filter puts SENSOR and FORCE into RX FIFO 0 (3 frames, in arrival order; a
 * frame that finds it full is lost and counted by the controller, IR.RF0L); every other identifier, every
 * extended and every remote frame is rejected in hardware. Transmission through the 3-deep TX FIFO, no
 * automatic retransmission (a CURRENT frame that lost arbitration too long is stale: the next period sends
 * a new one). Bus-off: the controller sets CCCR.INIT; mrs_hal_can_state() clears it, which starts the
 * recovery ISO 11898-1 allows (128 occurrences of 11 recessive bits), and reports MRS_BUS_OFF meanwhile.
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "board.h"
#include "mrs/assert.h"
#include "mrs/hal.h"
#include "mrs_cortexm.h"
#include "mrs_frames.h"
#include "regs.h"

#define CAN_INIT_SPINS 100000u /* polls of a CCCR/RCC/IWDG flag before giving up (a dead peripheral) */

static uint32_t g_hal_bus_offs; /* bus-off events seen */

/* Wait until (reg & mask) == want, a bounded number of polls; false if it never came. */
static bool wait_flag(volatile uint32_t *reg, uint32_t mask, uint32_t want)
{
    for (uint32_t k = 0u; k < CAN_INIT_SPINS; k++) {
        if ((*reg & mask) == want) {
            return true;
        }
    }
    return false;
}

/* A failed assertion: the coil to 0 A, then a system reset (the watchdog would, later). */
static __attribute__((noreturn)) void board_assert(const char *file, uint32_t line)
{
    (void)file;
    (void)line;
    DAC1_DHR12R1 = 0u;
    SCB_AIRCR = SCB_AIRCR_RESET;
    for (;;) {
    }
}

/* A peripheral that never answered (a dead crystal, a CAN controller that never left INIT): the same as a
 * failed assertion, also in a release build. */
static void need(bool ok, uint32_t line)
{
    if (!ok) {
        board_assert(__FILE__, line);
    }
}

static void clock_init(void)
{
    RCC_APB1ENR1 |= RCC_APB1ENR1_PWREN;
    PWR_CR5 &= ~PWR_CR5_R1MODE; /* range 1 boost: needed above 150 MHz */
    FLASH_ACR = (FLASH_ACR & ~FLASH_ACR_LATENCY_MASK) | MRS_BOARD_FLASH_WS | FLASH_ACR_PRFTEN | FLASH_ACR_ICEN |
                FLASH_ACR_DCEN;
    RCC_CR |= RCC_CR_HSEON;
    need(wait_flag(&RCC_CR, RCC_CR_HSERDY, RCC_CR_HSERDY), __LINE__);
    RCC_PLLCFGR = RCC_PLLCFGR_SRC_HSE | (MRS_U32(MRS_BOARD_PLL_M - 1u) << RCC_PLLCFGR_M_SHIFT) |
                  (MRS_U32(MRS_BOARD_PLL_N) << RCC_PLLCFGR_N_SHIFT) | RCC_PLLCFGR_REN; /* PLLR = 0: R = 2 */
    RCC_CR |= RCC_CR_PLLON;
    need(wait_flag(&RCC_CR, RCC_CR_PLLRDY, RCC_CR_PLLRDY), __LINE__);
    /* above 80 MHz through an AHB / 2 step (RM0440 6.1.5), then / 1 */
    RCC_CFGR = (RCC_CFGR & ~(RCC_CFGR_HPRE_MASK | MRS_U32(3u))) | RCC_CFGR_HPRE_DIV2 | RCC_CFGR_SW_PLL;
    need(wait_flag(&RCC_CFGR, RCC_CFGR_SWS_MASK, RCC_CFGR_SWS_PLL), __LINE__);
    for (volatile uint32_t k = 0u; k < 200u; k++) { /* >= 1 us at 85 MHz */
    }
    RCC_CFGR &= ~RCC_CFGR_HPRE_MASK;
}

static void can_init(void)
{
    RCC_CCIPR = (RCC_CCIPR & ~RCC_CCIPR_FDCANSEL_MASK) | RCC_CCIPR_FDCANSEL_PCLK1;
    RCC_APB1ENR1 |= RCC_APB1ENR1_FDCANEN;
    /* PA11 = FDCAN1_RX, PA12 = FDCAN1_TX, alternate function 9 */
    GPIOA_MODER = (GPIOA_MODER & ~((MRS_U32(3u) << 22) | (MRS_U32(3u) << 24))) | (MRS_U32(GPIO_MODE_AF) << 22) |
                  (MRS_U32(GPIO_MODE_AF) << 24);
    GPIOA_AFRH = (GPIOA_AFRH & ~((MRS_U32(0xFu) << 12) | (MRS_U32(0xFu) << 16))) | (MRS_U32(9u) << 12) |
                 (MRS_U32(9u) << 16);
    FDCAN_CCCR |= FDCAN_CCCR_INIT;
    need(wait_flag(&FDCAN_CCCR, FDCAN_CCCR_INIT, FDCAN_CCCR_INIT), __LINE__);
    FDCAN_CCCR |= FDCAN_CCCR_CCE;
    FDCAN_CCCR = (FDCAN_CCCR & ~FDCAN_CCCR_FDOE) | FDCAN_CCCR_DAR; /* classic CAN, no retransmission */
    FDCAN_NBTP = (MRS_U32(MRS_BOARD_CAN_SJW - 1u) << 25) | (MRS_U32(MRS_BOARD_CAN_PRESCALER - 1u) << 16) |
                 (MRS_U32(MRS_BOARD_CAN_TSEG1 - 1u) << 8) | MRS_U32(MRS_BOARD_CAN_TSEG2 - 1u);
    volatile uint32_t *ram = (volatile uint32_t *)(uintptr_t)SRAMCAN_BASE;
    for (uint32_t k = 0u; k < (SRAMCAN_SIZE / 4u); k++) {
        ram[k] = 0u;
    }
    /* filter 0: SENSOR or FORCE -> RX FIFO 0 */
    MRS_REG(SRAMCAN_FLSSA) = SRAMCAN_SFT_DUAL | SRAMCAN_SFEC_FIFO0 |
                             (MRS_U32(MRS_FRAME_SENSOR_ID) << SRAMCAN_SFID1_SHIFT) | MRS_U32(MRS_FRAME_FORCE_ID);
    FDCAN_RXGFC = (MRS_U32(1u) << FDCAN_RXGFC_LSS_SHIFT) | FDCAN_RXGFC_ANFS_REJECT | FDCAN_RXGFC_ANFE_REJECT |
                  FDCAN_RXGFC_RRFS | FDCAN_RXGFC_RRFE;
    FDCAN_TXBC = 0u; /* TX FIFO mode (TFQM = 0) */
    FDCAN_IR = MRS_U32(0xFFFFFFFFu);
    FDCAN_CCCR &= ~(FDCAN_CCCR_CCE | FDCAN_CCCR_INIT);
    need(wait_flag(&FDCAN_CCCR, FDCAN_CCCR_INIT, 0u), __LINE__);
}

void mrs_hal_init(void)
{
    mrs_assert_set_handler(board_assert);
    /* the current driver's reference first, at 0 A: PA4 analog, DAC1 channel 1 on */
    RCC_AHB2ENR |= RCC_AHB2ENR_GPIOAEN | RCC_AHB2ENR_DAC1EN;
    GPIOA_MODER |= MRS_U32(GPIO_MODE_ANALOG) << 8;
    DAC1_DHR12R1 = 0u;
    DAC1_CR |= DAC_CR_EN1;
    clock_init();
    can_init();
    DEMCR |= DEMCR_TRCENA;
    DWT_CYCCNT = 0u;
    DWT_CTRL |= DWT_CTRL_CYCCNTENA;
    g_hal_bus_offs = 0u;
}

void mrs_hal_set_current(int32_t current_q16)
{
    int64_t code = (((int64_t)current_q16 * 4095) + (MRS_BOARD_DAC_FULL_SCALE_Q16 / 2)) / MRS_BOARD_DAC_FULL_SCALE_Q16;
    code = (code < 0) ? 0 : ((code > 4095) ? 4095 : code);
    DAC1_DHR12R1 = (uint32_t)code;
}

void mrs_hal_start_tick(uint32_t period_us)
{
    TIM6_CR1 = 0u;
    if (period_us == 0u) {
        return; /* stopped */
    }
    RCC_APB1ENR1 |= RCC_APB1ENR1_TIM6EN;
    TIM6_PSC = (MRS_BOARD_CPU_HZ / 1000000u) - 1u; /* 1 MHz */
    TIM6_ARR = period_us - 1u;
    TIM6_CR1 = TIM_CR1_URS | TIM_CR1_ARPE;
    TIM6_EGR = TIM_EGR_UG; /* load PSC and ARR */
    TIM6_SR = 0u;
    TIM6_DIER = TIM_DIER_UIE;
    NVIC_IPR(TIM6_DAC_IRQN / 4u) |= MRS_U32(MRS_BOARD_TICK_PRIORITY) << (8u * (TIM6_DAC_IRQN % 4u));
    NVIC_ISER(TIM6_DAC_IRQN / 32u) = MRS_U32(1u) << (TIM6_DAC_IRQN % 32u);
    /* the watchdog starts with the periods: from now on only completed periods keep the part running */
    IWDG_KR = IWDG_KR_START;
    IWDG_KR = IWDG_KR_ACCESS;
    IWDG_PR = MRS_BOARD_IWDG_PR;
    IWDG_RLR = MRS_BOARD_IWDG_RELOAD;
    need(wait_flag(&IWDG_SR, 0x7u, 0u), __LINE__);
    IWDG_KR = IWDG_KR_RELOAD;
    TIM6_CR1 |= TIM_CR1_CEN;
}

bool mrs_hal_can_receive(mrs_can_frame_t *f)
{
    const uint32_t s = FDCAN_RXF0S;
    if ((s & FDCAN_RXFS_FL_MASK) == 0u) {
        return false;
    }
    const uint32_t gi = (s >> FDCAN_RXFS_GI_SHIFT) & 3u;
    const uintptr_t el = (uintptr_t)SRAMCAN_RF0SA + ((uintptr_t)gi * SRAMCAN_ELEMENT_BYTES);
    const uint32_t r0 = MRS_REG(el);
    const uint32_t r1 = MRS_REG(el + 4u);
    const uint32_t d0 = MRS_REG(el + 8u);
    const uint32_t d1 = MRS_REG(el + 12u);
    f->id = (r0 >> SRAMCAN_ID_STD_SHIFT) & MRS_CAN_SFF_MASK; /* the filters pass standard data frames only */
    const uint32_t dlc = (r1 >> SRAMCAN_DLC_SHIFT) & 0xFu;
    f->dlc = (uint8_t)((dlc > 8u) ? 8u : dlc);
    const uint32_t words[2] = {d0, d1}; /* the message RAM is little-endian, as the Cortex-M4: byte 0 in bits 7:0 */
    (void)memcpy(f->data, words, sizeof words);
    FDCAN_RXF0A = gi;
    return true;
}

bool mrs_hal_can_transmit(const mrs_can_frame_t *f)
{
    const uint32_t q = FDCAN_TXFQS;
    if ((q & FDCAN_TXFQS_TFQF) != 0u) {
        return false;
    }
    const uint32_t pi = (q >> FDCAN_TXFQS_PI_SHIFT) & 3u;
    const uintptr_t el = (uintptr_t)SRAMCAN_TBSA + ((uintptr_t)pi * SRAMCAN_ELEMENT_BYTES);
    uint32_t words[2];
    (void)memcpy(words, f->data, sizeof words);
    MRS_REG(el) = (f->id & MRS_CAN_SFF_MASK) << SRAMCAN_ID_STD_SHIFT;
    MRS_REG(el + 4u) = MRS_U32(f->dlc & 0xFu) << SRAMCAN_DLC_SHIFT;
    MRS_REG(el + 8u) = words[0];
    MRS_REG(el + 12u) = words[1];
    FDCAN_TXBAR = MRS_U32(1u) << pi;
    return true;
}

uint32_t mrs_hal_cycles(void)
{
    return DWT_CYCCNT;
}

uint32_t mrs_hal_irq_save(void)
{
    return mrs_cortexm_irq_save();
}

void mrs_hal_irq_restore(uint32_t saved)
{
    mrs_cortexm_irq_restore(saved);
}

void mrs_hal_watchdog_kick(void)
{
    IWDG_KR = IWDG_KR_RELOAD;
}

mrs_bus_state_t mrs_hal_can_state(void)
{
    const uint32_t psr = FDCAN_PSR;
    if ((psr & FDCAN_PSR_BO) != 0u) {
        if ((FDCAN_CCCR & FDCAN_CCCR_INIT) != 0u) { /* the controller stopped itself: start the recovery */
            g_hal_bus_offs++;
            FDCAN_CCCR &= ~FDCAN_CCCR_INIT;
        }
        return MRS_BUS_OFF;
    }
    if ((psr & FDCAN_PSR_EP) != 0u) {
        return MRS_BUS_PASSIVE;
    }
    return ((psr & FDCAN_PSR_EW) != 0u) ? MRS_BUS_WARNING : MRS_BUS_ACTIVE;
}
