/* Start-up for the C firmware example (Cortex-M4F): the vector table, the reset handler (data
 * copied, bss zeroed, FPU on, main called) and the semihosting calls QEMU answers (text to its
 * standard output, the exit status). Part of speechface's C examples; MIT OR Apache-2.0. */
#include <stdint.h>

#include "semihosting.h"

extern uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[], _stack_top[];
int main(void);
void reset_handler(void);
static void fault_handler(void);

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))_stack_top, reset_handler, fault_handler, fault_handler, fault_handler,
    fault_handler, fault_handler, 0, 0, 0, 0, fault_handler, fault_handler, 0, fault_handler,
    fault_handler,
};

int semihost(int op, const void *arg) {
    register int r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

/* Standard output: ":tt" opened for writing (SYS_OPEN, mode "w"), then SYS_WRITE to it. */
void sh_puts(const char *s) {
    static int out = -1;
    uint32_t len = 0;
    if (out < 0) {
        uint32_t open[3] = {(uint32_t)(uintptr_t)":tt", 4, 3};
        out = semihost(0x01, open);
    }
    while (s[len]) len++;
    {
        uint32_t write[3] = {(uint32_t)out, (uint32_t)(uintptr_t)s, len};
        semihost(0x05, write);
    }
}

void sh_exit(int status) {
    /* SYS_EXIT_EXTENDED with ADP_Stopped_ApplicationExit and the status; then plain SYS_EXIT
     * (application exit = 0, run-time error = 1) for hosts without the extension. */
    uint32_t block[2] = {0x20026u, (uint32_t)status};
    semihost(0x20, block);
    semihost(0x18, (const void *)(uintptr_t)(status == 0 ? 0x20026u : 0x20023u));
    for (;;) {
    }
}

void reset_handler(void) {
    uint32_t *src = _sidata, *dst = _sdata;
    while (dst < _edata) *dst++ = *src++;
    for (dst = _sbss; dst < _ebss;) *dst++ = 0;
    /* CPACR: full access to CP10 and CP11 (the FPU) before any floating-point instruction. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n isb" ::: "memory");
    sh_exit(main());
}

static void fault_handler(void) {
    sh_puts("failed: fault\n");
    sh_exit(102);
}
