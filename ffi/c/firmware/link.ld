/* The C firmware example on QEMU's mps2-an386 (Cortex-M4F): code from address 0, data at
 * 0x2000_0000. The lengths are budgets, not the board's: the link fails if the firmware (both
 * models included) outgrows 512 KiB of flash or leaves less than 20 KiB of its 48 KiB of RAM
 * for the stack. On a real part put its flash and RAM here. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 512K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 48K
}

ENTRY(reset_handler)

SECTIONS
{
  .vectors : { KEEP(*(.vectors)) } > FLASH
  .text : { *(.text .text.*) } > FLASH
  .rodata : ALIGN(8) { *(.rodata .rodata.*) } > FLASH
  .ARM.exidx : { *(.ARM.exidx .ARM.exidx.*) } > FLASH
  .data : ALIGN(8)
  {
    _sdata = .;
    *(.data .data.*)
    . = ALIGN(8);
    _edata = .;
  } > RAM AT > FLASH
  _sidata = LOADADDR(.data);
  .bss (NOLOAD) : ALIGN(8)
  {
    _sbss = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(8);
    _ebss = .;
  } > RAM
  _stack_top = ORIGIN(RAM) + LENGTH(RAM);
  ASSERT(_stack_top - _ebss >= 20K, "less than 20 KiB of RAM left for the stack")
  /DISCARD/ : { *(.ARM.attributes) }
}
