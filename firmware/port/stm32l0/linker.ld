/* STM32L073RZ: 192 KiB flash, 20 KiB RAM (the 6 KiB data EEPROM is addressed directly). */
MEMORY
{
  FLASH (rx) : ORIGIN = 0x08000000, LENGTH = 192K
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 20K
}
_estack = ORIGIN(RAM) + LENGTH(RAM);
ENTRY(Reset_Handler)
SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
  .text : { *(.text*) *(.rodata*) . = ALIGN(4); } > FLASH
  .ARM.exidx : { *(.ARM.exidx*) } > FLASH
  /* At the bottom of RAM, below .data and .bss, so that a stack overflowing downwards
   * reaches .bss first, not the crash record. Never initialised by start-up: it keeps
   * what a fault handler wrote across the system reset that follows. */
  .noinit (NOLOAD) : { . = ALIGN(4); _snoinit = .; KEEP(*(.noinit*)) . = ALIGN(4); _enoinit = .; } > RAM
  _sidata = LOADADDR(.data);
  .data : { _sdata = .; *(.data*) . = ALIGN(4); _edata = .; } > RAM AT > FLASH
  .bss (NOLOAD) : { _sbss = .; *(.bss*) *(COMMON) . = ALIGN(4); _ebss = .; } > RAM
  /* at least 2 KiB left for the stack */
  ASSERT(_ebss + 2048 <= _estack, "RAM overflow: no room for the stack")
  ASSERT(_enoinit - _snoinit >= 24, "the crash record is missing from .noinit")
}
