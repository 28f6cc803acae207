/**
 * @file regs.h
 * @brief The STM32G474's registers this port touches, from the reference manual RM0440 (facts only: base
 * addresses, offsets, bit positions), and the Cortex-M4's from the ARMv7-M Architecture Reference Manual.
 *
 * No vendor header: each register is a volatile uint32_t at its address, each field a mask or a shift.
 * Only what the port uses is here; the emulator's peripheral models (mrseat.fw.pil) use the same facts.
 */
#ifndef MRS_STM32G4_REGS_H
#define MRS_STM32G4_REGS_H

#include <stdint.h>

#define MRS_REG(addr) (*(volatile uint32_t *)(uintptr_t)(addr))
#define MRS_U32(x) ((uint32_t)(x)) /**< a constant as uint32_t: shifts of it stay in its width (MISRA 12.2) */

/* ---- Cortex-M4 system control space ---- */
#define SCB_VTOR MRS_REG(0xE000ED08u)   /* vector table offset */
#define SCB_AIRCR MRS_REG(0xE000ED0Cu)  /* application interrupt and reset control */
#define SCB_AIRCR_RESET 0x05FA0004u     /* VECTKEY | SYSRESETREQ */
#define NVIC_ISER(n) MRS_REG(0xE000E100u + (4u * (n))) /* interrupt set-enable */
#define NVIC_IPR(n) MRS_REG(0xE000E400u + (4u * (n)))  /* interrupt priority, four 8-bit fields a word */
#define DEMCR MRS_REG(0xE000EDFCu)      /* debug exception and monitor control */
#define DEMCR_TRCENA ((uint32_t)1u << 24)
#define DWT_CTRL MRS_REG(0xE0001000u)
#define DWT_CTRL_CYCCNTENA ((uint32_t)1u << 0)
#define DWT_CYCCNT MRS_REG(0xE0001004u)

/* ---- RCC (0x4002 1000) ---- */
#define RCC_BASE 0x40021000u
#define RCC_CR MRS_REG(RCC_BASE + 0x00u)
#define RCC_CR_HSION ((uint32_t)1u << 8)
#define RCC_CR_HSIRDY ((uint32_t)1u << 10)
#define RCC_CR_HSEON ((uint32_t)1u << 16)
#define RCC_CR_HSERDY ((uint32_t)1u << 17)
#define RCC_CR_PLLON ((uint32_t)1u << 24)
#define RCC_CR_PLLRDY ((uint32_t)1u << 25)
#define RCC_CFGR MRS_REG(RCC_BASE + 0x08u)
#define RCC_CFGR_SW_PLL 3u              /* SW[1:0] = PLLRCLK */
#define RCC_CFGR_SWS_MASK ((uint32_t)3u << 2)
#define RCC_CFGR_SWS_PLL ((uint32_t)3u << 2)
#define RCC_CFGR_HPRE_MASK ((uint32_t)0xFu << 4)
#define RCC_CFGR_HPRE_DIV2 ((uint32_t)8u << 4)    /* AHB = SYSCLK / 2 while the clock rises above 80 MHz */
#define RCC_PLLCFGR MRS_REG(RCC_BASE + 0x0Cu)
#define RCC_PLLCFGR_SRC_HSE 3u          /* PLLSRC[1:0] */
#define RCC_PLLCFGR_M_SHIFT 4u          /* PLLM[7:4] = M - 1 */
#define RCC_PLLCFGR_N_SHIFT 8u          /* PLLN[14:8] = N */
#define RCC_PLLCFGR_REN ((uint32_t)1u << 24)      /* PLLR output enable; PLLR[26:25] = 0: R = 2 */
#define RCC_AHB2ENR MRS_REG(RCC_BASE + 0x4Cu)
#define RCC_AHB2ENR_GPIOAEN ((uint32_t)1u << 0)
#define RCC_AHB2ENR_DAC1EN ((uint32_t)1u << 16)
#define RCC_APB1ENR1 MRS_REG(RCC_BASE + 0x58u)
#define RCC_APB1ENR1_TIM6EN ((uint32_t)1u << 4)
#define RCC_APB1ENR1_FDCANEN ((uint32_t)1u << 25)
#define RCC_APB1ENR1_PWREN ((uint32_t)1u << 28)
#define RCC_CCIPR MRS_REG(RCC_BASE + 0x88u)
#define RCC_CCIPR_FDCANSEL_MASK ((uint32_t)3u << 24)
#define RCC_CCIPR_FDCANSEL_PCLK1 ((uint32_t)2u << 24)
#define RCC_CSR MRS_REG(RCC_BASE + 0x94u)
#define RCC_CSR_LSION ((uint32_t)1u << 0)
#define RCC_CSR_LSIRDY ((uint32_t)1u << 1)
#define RCC_CSR_RMVF ((uint32_t)1u << 23)         /* clear the reset flags */
#define RCC_CSR_IWDGRSTF ((uint32_t)1u << 29)     /* the last reset was the independent watchdog's */

/* ---- FLASH interface (0x4002 2000) ---- */
#define FLASH_ACR MRS_REG(0x40022000u)
#define FLASH_ACR_LATENCY_MASK 0xFu
#define FLASH_ACR_PRFTEN ((uint32_t)1u << 8)
#define FLASH_ACR_ICEN ((uint32_t)1u << 9)
#define FLASH_ACR_DCEN ((uint32_t)1u << 10)

/* ---- PWR (0x4000 7000) ---- */
#define PWR_CR5 MRS_REG(0x40007080u)
#define PWR_CR5_R1MODE ((uint32_t)1u << 8)        /* 1: range 1 normal; 0: range 1 boost (needed above 150 MHz) */

/* ---- GPIOA (0x4800 0000) ---- */
#define GPIOA_BASE 0x48000000u
#define GPIOA_MODER MRS_REG(GPIOA_BASE + 0x00u)
#define GPIOA_AFRH MRS_REG(GPIOA_BASE + 0x24u)
#define GPIO_MODE_AF 2u
#define GPIO_MODE_ANALOG 3u

/* ---- TIM6, basic timer (0x4000 1000) ---- */
#define TIM6_BASE 0x40001000u
#define TIM6_CR1 MRS_REG(TIM6_BASE + 0x00u)
#define TIM_CR1_CEN ((uint32_t)1u << 0)
#define TIM_CR1_URS ((uint32_t)1u << 2)           /* only an overflow raises the update interrupt */
#define TIM_CR1_ARPE ((uint32_t)1u << 7)
#define TIM6_DIER MRS_REG(TIM6_BASE + 0x0Cu)
#define TIM_DIER_UIE ((uint32_t)1u << 0)
#define TIM6_SR MRS_REG(TIM6_BASE + 0x10u)
#define TIM_SR_UIF ((uint32_t)1u << 0)
#define TIM6_EGR MRS_REG(TIM6_BASE + 0x14u)
#define TIM_EGR_UG ((uint32_t)1u << 0)
#define TIM6_CNT MRS_REG(TIM6_BASE + 0x24u)
#define TIM6_PSC MRS_REG(TIM6_BASE + 0x28u)
#define TIM6_ARR MRS_REG(TIM6_BASE + 0x2Cu)
#define TIM6_DAC_IRQN 54u

/* ---- DAC1 (0x5000 0800, AHB2) ---- */
#define DAC1_BASE 0x50000800u
#define DAC1_CR MRS_REG(DAC1_BASE + 0x00u)
#define DAC_CR_EN1 ((uint32_t)1u << 0)
#define DAC1_DHR12R1 MRS_REG(DAC1_BASE + 0x08u)
#define DAC1_DOR1 MRS_REG(DAC1_BASE + 0x2Cu)

/* ---- IWDG (0x4000 3000), clocked by the LSI (32 kHz) ---- */
#define IWDG_BASE 0x40003000u
#define IWDG_KR MRS_REG(IWDG_BASE + 0x00u)
#define IWDG_KR_START 0xCCCCu
#define IWDG_KR_RELOAD 0xAAAAu
#define IWDG_KR_ACCESS 0x5555u
#define IWDG_PR MRS_REG(IWDG_BASE + 0x04u)
#define IWDG_RLR MRS_REG(IWDG_BASE + 0x08u)
#define IWDG_SR MRS_REG(IWDG_BASE + 0x0Cu)

/* ---- FDCAN1 (0x4000 6400) and its message RAM (0x4000 A400, 212 words, fixed layout) ---- */
#define FDCAN1_BASE 0x40006400u
#define FDCAN_CCCR MRS_REG(FDCAN1_BASE + 0x018u)
#define FDCAN_CCCR_INIT ((uint32_t)1u << 0)
#define FDCAN_CCCR_CCE ((uint32_t)1u << 1)
#define FDCAN_CCCR_DAR ((uint32_t)1u << 6)        /* no automatic retransmission: a late CURRENT is worse than none */
#define FDCAN_CCCR_FDOE ((uint32_t)1u << 8)
#define FDCAN_NBTP MRS_REG(FDCAN1_BASE + 0x01Cu)
#define FDCAN_ECR MRS_REG(FDCAN1_BASE + 0x040u)
#define FDCAN_PSR MRS_REG(FDCAN1_BASE + 0x044u)
#define FDCAN_PSR_EP ((uint32_t)1u << 5)
#define FDCAN_PSR_EW ((uint32_t)1u << 6)
#define FDCAN_PSR_BO ((uint32_t)1u << 7)
#define FDCAN_IR MRS_REG(FDCAN1_BASE + 0x050u)
#define FDCAN_IR_RF0L ((uint32_t)1u << 2)         /* a frame was lost: RX FIFO 0 was full */
#define FDCAN_IR_RF1L ((uint32_t)1u << 5)
#define FDCAN_IR_BO ((uint32_t)1u << 19)
#define FDCAN_RXGFC MRS_REG(FDCAN1_BASE + 0x080u)
#define FDCAN_RXGFC_ANFS_REJECT ((uint32_t)2u << 4) /* reject standard frames no filter accepts */
#define FDCAN_RXGFC_ANFE_REJECT ((uint32_t)2u << 2) /* reject every extended frame */
#define FDCAN_RXGFC_RRFS ((uint32_t)1u << 1)      /* reject remote standard frames */
#define FDCAN_RXGFC_RRFE ((uint32_t)1u << 0)
#define FDCAN_RXGFC_LSS_SHIFT 16u       /* LSS[20:16]: standard filter elements in use */
#define FDCAN_RXF0S MRS_REG(FDCAN1_BASE + 0x090u)
#define FDCAN_RXF1S MRS_REG(FDCAN1_BASE + 0x098u)
#define FDCAN_RXFS_FL_MASK 0xFu         /* FxFL[3:0]: fill level */
#define FDCAN_RXFS_GI_SHIFT 8u          /* FxGI[9:8]: get index */
#define FDCAN_RXF0A MRS_REG(FDCAN1_BASE + 0x094u)
#define FDCAN_RXF1A MRS_REG(FDCAN1_BASE + 0x09Cu)
#define FDCAN_TXBC MRS_REG(FDCAN1_BASE + 0x0C0u)
#define FDCAN_TXFQS MRS_REG(FDCAN1_BASE + 0x0C4u)
#define FDCAN_TXFQS_TFQF ((uint32_t)1u << 21)     /* TX FIFO full */
#define FDCAN_TXFQS_PI_SHIFT 16u        /* TFQPI[17:16]: put index */
#define FDCAN_TXBAR MRS_REG(FDCAN1_BASE + 0x0CCu)
#define SRAMCAN_BASE 0x4000A400u
#define SRAMCAN_FLSSA (SRAMCAN_BASE + 0x000u) /* 28 standard filter elements, 1 word each */
#define SRAMCAN_RF0SA (SRAMCAN_BASE + 0x0B0u) /* RX FIFO 0: 3 elements of 18 words */
#define SRAMCAN_RF1SA (SRAMCAN_BASE + 0x188u) /* RX FIFO 1: 3 elements of 18 words */
#define SRAMCAN_TBSA (SRAMCAN_BASE + 0x278u)  /* TX buffers: 3 elements of 18 words */
#define SRAMCAN_SIZE 0x350u
#define SRAMCAN_ELEMENT_BYTES 72u       /* 18 words: 2 header words, 64 data bytes */
#define SRAMCAN_SFT_DUAL ((uint32_t)1u << 30)     /* SFT[31:30] = 1: dual ID filter (SFID1 or SFID2) */
#define SRAMCAN_SFEC_FIFO0 ((uint32_t)1u << 27)   /* SFEC[29:27] = 1: store in RX FIFO 0 */
#define SRAMCAN_SFEC_FIFO1 ((uint32_t)2u << 27)   /* SFEC = 2: store in RX FIFO 1 */
#define SRAMCAN_SFID1_SHIFT 16u
#define SRAMCAN_ID_STD_SHIFT 18u        /* an 11-bit identifier sits in header word 0, bits 28:18 */
#define SRAMCAN_DLC_SHIFT 16u           /* header word 1: DLC[19:16] */
#define FDCAN1_IT0_IRQN 21u

#endif /* MRS_STM32G4_REGS_H */
