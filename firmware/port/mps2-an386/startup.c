/**
 * @file startup.c
 * @brief Reset and exception handling for the QEMU Cortex-M boards (mps2-an386: Cortex-M4; microbit: Cortex-M0).
 *
 * The vector table: initial stack pointer, reset, the Cortex-M system
 * exceptions and 32 external interrupts. Reset copies .data from flash,
 * zeroes .bss, opens newlib's semihosted stdio when the program links
 * librdimon (the C test programs), splits the semihosting command line into
 * argv, calls main(argc, argv) and ends the emulation with main's return
 * value as QEMU's exit status. A fault prints its name and exits with
 * status 3, so a crash on target is a failing test, not a hang.
 * Written in C with no ARMv7-M-only instruction, so the same file serves the
 * ARMv6-M (Cortex-M0/M0+) build.
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "mrs_startup.h"
#include "semihost.h"

int main(int argc, char **argv);
void NMI_Handler(void);
void HardFault_Handler(void);
void Default_Handler(void);
void SVC_Handler(void) __attribute__((weak, alias("Default_Handler")));
void PendSV_Handler(void) __attribute__((weak, alias("Default_Handler")));
void SysTick_Handler(void) __attribute__((weak, alias("Default_Handler")));

/* newlib's semihosted stdio (librdimon); absent from the flashable image */
extern void initialise_monitor_handles(void) __attribute__((weak));

#define MRS_N_VECTORS (16 + 32)

extern const mrs_vector_t mrs_vectors[MRS_N_VECTORS];
__attribute__((section(".isr_vector"), used)) const mrs_vector_t mrs_vectors[MRS_N_VECTORS] = {
    (mrs_vector_t)(uintptr_t)__stack_top, /* initial SP */
    Reset_Handler,     NMI_Handler,     HardFault_Handler,
    Default_Handler, /* MemManage (ARMv7-M) */
    Default_Handler, /* BusFault (ARMv7-M) */
    Default_Handler, /* UsageFault (ARMv7-M) */
    NULL,            NULL, NULL, NULL,
    SVC_Handler,
    Default_Handler, /* DebugMon (ARMv7-M) */
    NULL,
    PendSV_Handler,    SysTick_Handler,
    /* external interrupts 0..31: none used by this port */
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler,
};

#define MRS_MAX_ARGS 16
#define MRS_CMDLINE 512

static char g_cmdline[MRS_CMDLINE];
static char *g_argv[MRS_MAX_ARGS + 1];

/* Split the command line at spaces (QEMU joins its arg= values with single spaces). */
static int split_args(void)
{
    int argc = 0;
    if (mrs_sh_cmdline(g_cmdline, sizeof g_cmdline) < 0) {
        g_argv[0] = NULL;
        return 0;
    }
    char *p = g_cmdline;
    while ((*p != '\0') && (argc < MRS_MAX_ARGS)) {
        while (*p == ' ') {
            p++;
        }
        if (*p == '\0') {
            break;
        }
        g_argv[argc] = p;
        argc++;
        while ((*p != ' ') && (*p != '\0')) {
            p++;
        }
        if (*p == ' ') {
            *p = '\0';
            p++;
        }
    }
    g_argv[argc] = NULL;
    return argc;
}

void Reset_Handler(void)
{
    const size_t n_data = (size_t)((uintptr_t)__data_end - (uintptr_t)__data_start);
    (void)memcpy(__data_start, __data_load, n_data);
    (void)memset(__bss_start, 0, (size_t)((uintptr_t)__bss_end - (uintptr_t)__bss_start));
    if (initialise_monitor_handles != NULL) {
        initialise_monitor_handles();
    }
    const int argc = split_args();
    mrs_sh_exit(main(argc, g_argv));
}

void NMI_Handler(void)
{
    mrs_sh_write0("NMI\n");
    mrs_sh_exit(3);
}

void HardFault_Handler(void)
{
    mrs_sh_write0("HardFault\n");
    mrs_sh_exit(3);
}

void Default_Handler(void)
{
    mrs_sh_write0("unexpected exception\n");
    mrs_sh_exit(3);
}
