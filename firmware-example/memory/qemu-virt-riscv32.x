/* QEMU's RISC-V `virt` board, 32-bit (`qemu-system-riscv32 -machine virt -bios none`): the core
 * starts at 0x8000_0000, the start of DRAM; code and data both live in DRAM.
 *
 * The lengths are not the board's: they are the budgets the firmware must fit for the tiny
 * preset (512 KiB of code and read-only data including the models, 32 KiB of RAM including the
 * stack), so the link fails if it outgrows them. On an ESP32-C3, use esp-hal's memory map. */
MEMORY
{
  FLASH : ORIGIN = 0x80000000, LENGTH = 512K
  RAM   : ORIGIN = 0x80080000, LENGTH = 32K
}

REGION_ALIAS("REGION_TEXT", FLASH);
REGION_ALIAS("REGION_RODATA", FLASH);
REGION_ALIAS("REGION_DATA", RAM);
REGION_ALIAS("REGION_BSS", RAM);
REGION_ALIAS("REGION_HEAP", RAM);
REGION_ALIAS("REGION_STACK", RAM);
