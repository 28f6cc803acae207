/**
 * @file semihost.c
 * @brief Arm semihosting calls; see semihost.h.
 */
#include "semihost.h"

#include <stdint.h>

#define SYS_WRITE0 0x04u
#define SYS_GET_CMDLINE 0x15u
#define SYS_EXIT 0x18u
#define SYS_EXIT_EXTENDED 0x20u
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u

/* r0 = operation, r1 = parameter; the result comes back in r0. */
static int32_t sh_call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return (int32_t)r0;
}

void mrs_sh_write0(const char *s)
{
    (void)sh_call(SYS_WRITE0, s);
}

int mrs_sh_cmdline(char *buf, size_t size)
{
    uint32_t block[2];
    block[0] = (uint32_t)(uintptr_t)buf;
    block[1] = (uint32_t)size;
    if (sh_call(SYS_GET_CMDLINE, block) != 0) {
        return -1;
    }
    return (int)block[1];
}

void mrs_sh_exit(int status)
{
    uint32_t block[2];
    block[0] = ADP_STOPPED_APPLICATION_EXIT;
    block[1] = (uint32_t)status;
    (void)sh_call(SYS_EXIT_EXTENDED, block);
    /* a debugger without SYS_EXIT_EXTENDED: the plain exit (status 0 or 1 only) */
    (void)sh_call(SYS_EXIT, (const void *)(uintptr_t)((status == 0) ? ADP_STOPPED_APPLICATION_EXIT : 0x20024u));
    for (;;) {
    }
}
