/* Arm MPS2+ AN505 (Cortex-M33), as QEMU's `mps2-an505` models it: the core starts in the secure
 * state with its vector table at 0x1000_0000, the secure alias of SSRAM1 (code); data lives in
 * the secure alias of SSRAM2 at 0x3800_0000.
 *
 * The lengths are not the board's: they are the budgets the firmware must fit for the tiny
 * preset (512 KiB of flash including the model, 32 KiB of RAM including the stack), so the link
 * fails if it outgrows them. On a real board, put its flash and RAM here (e.g. an STM32F405:
 * FLASH 0x0800_0000 1024K, RAM 0x2000_0000 128K). */
MEMORY
{
  FLASH : ORIGIN = 0x10000000, LENGTH = 512K
  RAM   : ORIGIN = 0x38000000, LENGTH = 32K
}
