/* QEMU's MPS2 AN386 (ARM Application Note 386, Cortex-M4): 4 MiB of ZBT SSRAM at 0x0 for the
   code and 4 MiB at 0x20000000 for data. The firmware uses far less of both: scripts/embedded.sh
   prints its section sizes and its peak stack. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
