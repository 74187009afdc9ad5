/* QEMU mps2-an386 (Cortex-M4F): 4 MiB SSRAM1 at 0x0 holds the image, 4 MiB SSRAM2/3 at
   0x20000000 the data. Smaller lengths are declared so that the linker checks a budget closer to
   a real microcontroller (256 KiB flash, 64 KiB RAM). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 64K
}
