//! Stack high-water mark: the free RAM below the stack is painted with a pattern at start-up;
//! the lowest word the stack has overwritten since tells how deep it went.

use core::ptr::{addr_of, read_volatile, write_volatile};

const PAINT: u32 = 0x5AFE_57AC;

unsafe extern "C" {
    /// Bottom of the stack region (end of `.bss` and `.uninit`), from cortex-m-rt's `link.x`.
    #[cfg(target_arch = "arm")]
    static _stack_end: u32;
    /// End of `.bss` (the heap, of size 0, and then the stack follow), from riscv-rt's `link.x`.
    #[cfg(target_arch = "riscv32")]
    static __ebss: u32;
    /// Top of the stack (its first push goes just below).
    static _stack_start: u32;
}

fn bounds() -> (usize, usize) {
    #[cfg(target_arch = "arm")]
    let bottom = addr_of!(_stack_end) as usize;
    #[cfg(target_arch = "riscv32")]
    let bottom = addr_of!(__ebss) as usize;
    (bottom, addr_of!(_stack_start) as usize)
}

/// The stack pointer.
#[inline(always)]
fn stack_pointer() -> usize {
    #[cfg(target_arch = "arm")]
    {
        cortex_m::register::msp::read() as usize
    }
    #[cfg(target_arch = "riscv32")]
    {
        let sp: usize;
        // SAFETY: reads the stack pointer into a register; touches nothing else.
        unsafe { core::arch::asm!("mv {}, sp", out(reg) sp, options(nomem, nostack)) };
        sp
    }
}

/// Paints the unused stack, from its bottom to a little below the current stack pointer.
pub fn paint() {
    let (bottom, _) = bounds();
    let sp = stack_pointer();
    let mut p = bottom;
    while p + 64 < sp {
        // SAFETY: `p` is word-aligned (both runtimes align the bottom to 4) and lies between
        // the end of all statics and 64 bytes below the live stack: RAM nobody uses yet.
        unsafe { write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }
}

/// Bytes of stack used at most since [`paint`].
pub fn high_water() -> usize {
    let (bottom, top) = bounds();
    let mut p = bottom;
    // SAFETY: reads aligned words of the stack region, which is ordinary RAM.
    while p < top && unsafe { read_volatile(p as *const u32) } == PAINT {
        p += 4;
    }
    top - p
}

/// Bytes of the stack region (RAM left after the statics).
pub fn size() -> usize {
    let (bottom, top) = bounds();
    top - bottom
}
