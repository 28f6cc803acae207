/* Linker script: STM32G474xE (RM0440 section 2.3): 512 KiB flash at 0x0800 0000; SRAM1 (80 KiB) and SRAM2
 * (16 KiB) contiguous at 0x2000 0000; CCM SRAM (32 KiB) at 0x1000 0000, on the I-Code and D-Code buses with
 * no wait state. All code and constants but the startup file and main (.text.mrs: the firmware core, its
 * tables and configuration, the ECU service, the port's HAL and handlers, the run-time helpers) are copied
 * from flash into CCM SRAM at reset and run there: the control step never waits for flash (4 wait states
 * at 170 MHz), which makes its worst-case time a sum over its instructions (docs/target.md). The stack
 * (MRS_STACK bytes) sits right after .bss, so the image's RAM is what it uses, not the part's 96 KiB; an
 * overflow would write into .bss, so tools/stm32_bounds.py checks the worst call chain against MRS_STACK. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 512K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 96K
  CCM   (rwx) : ORIGIN = 0x10000000, LENGTH = 32K
}
ENTRY(Reset_Handler)
MRS_STACK = 2048;

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH

  /* what runs before the copy into CCM SRAM (the reset handler and the startup file's data) and main, which
   * runs once: in flash. The startup file is compiled outside the link-time optimisation, so it keeps its
   * own object; main is in .text.startup */
  .text.boot :
  {
    *startup.c.obj(.text .text.* .rodata .rodata.*)
    *(.text.startup .text.startup.*)
  } > FLASH

  /* all other code and constants, run from CCM SRAM: the control step (one link-time-optimised unit: the
   * core, the port's HAL and handlers, the run-time helpers) never waits for flash */
  .text.mrs :
  {
    . = ALIGN(4);
    __mrs_text_start = .;
    KEEP(*(.rodata.mrs_board_out)) /* where the ECU's output is: for the emulator and a debugger */
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __mrs_text_end = .;
  } > CCM AT > FLASH
  __mrs_text_load = LOADADDR(.text.mrs);

  .text :
  {
    *(.text .text.*) /* the linker's veneers */
    KEEP(*(.init)) KEEP(*(.fini))
    . = ALIGN(4);
  } > FLASH

  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > FLASH


  .data :
  {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    __stack_limit = .;
    . = . + MRS_STACK;
    __stack_top = .;
  } > RAM
}
