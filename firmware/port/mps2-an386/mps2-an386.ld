/* Linker script: QEMU mps2-an386 (Arm MPS2 FPGA image AN386, Cortex-M4).
 * Code in ZBT SSRAM1 at 0x00000000 (the board's "flash"), data in SSRAM2/3 at 0x20000000.
 * The memory sizes are the board's; the firmware's own budget (32 KiB flash, 2 KiB RAM) is checked on the
 * map file by tools/target_cost.py. The firmware library and the run-time helpers it calls are kept
 * together in .text.mrs so the instruction trace can be limited to them. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
INCLUDE sections.ld
