/* QEMU's mps2-an500 board (ARM's MPS2 with the AN500 Cortex-M7 image): the image runs
   from SSRAM1 at 0 (where the core fetches its vector table) and keeps its data in
   SSRAM2/3. The `qemu` feature's memory map. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4096K
  RAM   : ORIGIN = 0x20000000, LENGTH = 4096K
}
