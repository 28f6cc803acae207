/**
 * @file semihost.h
 * @brief Arm semihosting calls the QEMU board port uses: console output, command line and exit status.
 *
 * Semihosting traps to the debugger (here QEMU, run with
 * `-semihosting-config enable=on,target=native`) with `bkpt 0xab`. On a real
 * board without a debugger attached the same instruction faults, so these
 * calls belong to the emulated port only; a real port prints over a UART or
 * not at all. File I/O for the C test programs goes through newlib's rdimon
 * library, which uses the same mechanism.
 */
#ifndef MRS_SEMIHOST_H
#define MRS_SEMIHOST_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Write a NUL-terminated string to the host console (SYS_WRITE0). */
void mrs_sh_write0(const char *s);

/** Copy the command line QEMU was given (`-semihosting-config ...,arg=...`) into buf; returns its length or -1. */
int mrs_sh_cmdline(char *buf, size_t size);

/** End the emulation with an exit status the host sees as QEMU's own (SYS_EXIT_EXTENDED). */
void mrs_sh_exit(int status) __attribute__((noreturn));

#ifdef __cplusplus
}
#endif

#endif /* MRS_SEMIHOST_H */
