/* Arm MPS2+ AN386 (Cortex-M4F) and AN385 (Cortex-M3, which also runs the Armv6-M build), as
 * QEMU's `mps2-an386` and `mps2-an385` model them: code runs from ZBT SSRAM1 at 0x0000_0000
 * (4 MiB), data lives in ZBT SSRAM2/3 at 0x2000_0000 (4 MiB).
 *
 * The lengths are not the board's: they are the budgets the firmware must fit for the tiny
 * preset (512 KiB of flash including the model, 32 KiB of RAM including the stack), so the link
 * fails if it outgrows them. On a real board, put its flash and RAM here (e.g. an STM32F405:
 * FLASH 0x0800_0000 1024K, RAM 0x2000_0000 128K). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 512K
  RAM   : ORIGIN = 0x20000000, LENGTH = 32K
}
