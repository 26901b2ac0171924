/* Reset handler and vector table of the freestanding Cortex-M7 test image: no operating
 * system, no C runtime beyond copying .data and clearing .bss; it enables the FPU (the
 * core's code uses the double-precision FPU) and calls main. */
#include <stdint.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
int main(void);
void Reset_Handler(void);
void Default_Handler(void);

/* CPACR: full access to coprocessors 10 and 11 (the FPU). */
#define SCB_CPACR (*(volatile uint32_t *)0xE000ED88u)

void Reset_Handler(void)
{
    uint32_t *src = &_sidata, *dst;
    /* Before any floating-point instruction: an FPU access while disabled faults. */
    SCB_CPACR |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    for (dst = &_sdata; dst < &_edata;) *dst++ = *src++;
    for (dst = &_sbss; dst < &_ebss;) *dst++ = 0u;
    (void)main();
    for (;;) {
    }
}

void Default_Handler(void)
{
    for (;;) {
    }
}

typedef void (*m7_handler)(void);

/* The initial stack pointer is data, the rest are handlers: a struct keeps the types
 * apart (ISO C has no conversion between object and function pointers). */
struct m7_vectors {
    uint32_t *sp;
    m7_handler h[15];
};

__attribute__((section(".isr_vector"), used)) const struct m7_vectors m7_vector_table = {
    &_estack,
    {Reset_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, 0, 0, 0, 0, Default_Handler, Default_Handler, 0, Default_Handler,
     Default_Handler}};
