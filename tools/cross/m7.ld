/* Linker script of the freestanding Cortex-M7 test image (make cortex-m7): the memory map
 * of ARM's MPS2 AN500 board (Cortex-M7 with a double-precision FPU), which QEMU emulates
 * as -M mps2-an500; a real board needs only other ORIGIN/LENGTH values here. */
ENTRY(Reset_Handler)

MEMORY
{
    CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M   /* ZBT SSRAM1, boot memory */
    RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M   /* ZBT SSRAM2/3 */
}

/* 16 KiB of stack: the callgraph bound of hpfc_step is printed by make cortex-m7. */
_stack_size = 16K;

SECTIONS
{
    .text :
    {
        KEEP(*(.isr_vector))
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(8);
    } > CODE

    /* unwinding tables that libgcc's objects may carry */
    .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > CODE

    _sidata = LOADADDR(.data);
    .data :
    {
        . = ALIGN(8);
        _sdata = .;
        *(.data .data.*)
        . = ALIGN(8);
        _edata = .;
    } > RAM AT > CODE

    .bss (NOLOAD) :
    {
        . = ALIGN(8);
        _sbss = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(8);
        _ebss = .;
    } > RAM

    .stack (NOLOAD) :
    {
        . = ALIGN(8);
        . = . + _stack_size;
        _estack = .;
    } > RAM

    /* newlib-nano's sbrk is never linked (nothing allocates); end marks the heap start
     * for any library that asks */
    end = _estack;
}
