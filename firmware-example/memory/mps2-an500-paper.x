/* Arm MPS2+ AN500 (Cortex-M7) as QEMU's `mps2-an500` models it, for the `paper` build: code in
 * ZBT SSRAM1 at 0x0000_0000, data in ZBT SSRAM2/3 at 0x2000_0000, and the model, loaded by QEMU
 * beside the firmware, in the 16 MiB of external RAM at 0x6000_0000 (QEMU's `mps.ram`) (src/paper.rs).
 *
 * The lengths are budgets: the paper preset's workspace is 19.1 KiB and its animator state 10.2
 * KiB, so RAM is 64 KiB here (an STM32H743 has 128 KiB of DTCM and 512 KiB of AXI SRAM; its
 * 4.7 MB of weights would sit in memory-mapped QSPI flash or SDRAM). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 512K
  RAM   : ORIGIN = 0x20000000, LENGTH = 64K
}
