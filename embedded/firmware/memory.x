/* An STM32H743 (Cortex-M7 at 480 MHz): 2 MiB of flash, 128 KiB of DTCM RAM for the stack
   and the statics. Any Cortex-M4F/M7 with this much flash runs the image; only these two
   lines change. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 2048K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
