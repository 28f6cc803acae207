/* Linker script: QEMU microbit (nRF51822, Cortex-M0, ARMv6-M), used to run the Cortex-M0+ build.
 * ARMv6-M is the instruction set of both the M0 and the M0+ (no divide, no DSP, no 32x32->64 multiply),
 * so the instructions executed, and counted, are those of an M0+. 256 KiB flash, 16 KiB RAM. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}
INCLUDE sections.ld
