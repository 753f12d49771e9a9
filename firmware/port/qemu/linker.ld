/* nRF51822 as QEMU's microbit has it: 256 KiB flash at 0, 16 KiB RAM. */
MEMORY
{
  FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 256K
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 16K
}
/* the crash note sits above the stack, outside every section: a system reset (which
 * reloads the ELF's sections) keeps it */
_crash_note = ORIGIN(RAM) + LENGTH(RAM) - 8;
_estack = _crash_note;
ENTRY(Reset_Handler)
SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
  .text : { *(.text*) *(.rodata*) . = ALIGN(4); } > FLASH
  .ARM.exidx : { *(.ARM.exidx*) } > FLASH
  _sidata = LOADADDR(.data);
  .data : { _sdata = .; *(.data*) . = ALIGN(4); _edata = .; } > RAM AT > FLASH
  .bss (NOLOAD) : { _sbss = .; *(.bss*) *(COMMON) . = ALIGN(4); _ebss = .; } > RAM
  /* the deepest call chain, a PC frame (bt_device_step 176 + serve_pc 1112 +
   * bt_frame_decode 1048 bytes by -fstack-usage) plus an exception frame, is ~2.4 KiB */
  ASSERT(_ebss + 4096 <= _estack, "RAM overflow: no room for the stack")
}
