/* Output sections shared by the QEMU boards' linker scripts (mps2-an386.ld, microbit.ld). */
ENTRY(Reset_Handler)

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH

  /* the firmware core and the libgcc/libc routines it calls: one address range for the trace filter */
  .text.mrs :
  {
    __mrs_text_start = .;
    *libmrs_firmware.a:*(.text .text.*)
    *libgcc.a:*(.text .text.*)
    *libc*.a:*memset*(.text .text.*)
    *libc*.a:*memcpy*(.text .text.*)
    __mrs_text_end = .;
  } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    KEEP(*(.init)) KEEP(*(.fini))
    . = ALIGN(4);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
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

  /* the heap (newlib's _sbrk, the test programs' stdio only) grows up from end, the stack down from the top */
  . = ALIGN(8);
  end = .;
  __end__ = .;
  __stack_top = ORIGIN(RAM) + LENGTH(RAM);
  __stack_limit = __stack_top - 0x1000;
  __HeapLimit = __stack_limit;
}
