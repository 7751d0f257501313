/* QEMU's mps2-an500 (Cortex-M7): ZBT SSRAM1 at 0 (4 MiB, code), ZBT SSRAM2&3 at
   0x2000_0000 (4 MiB, data, heap and stack). See QEMU's hw/arm/mps2.c. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
