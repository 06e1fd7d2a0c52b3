//! Stack high-water mark: the free RAM below the stack is painted with a pattern at start-up;
//! the lowest word the stack has overwritten since tells how deep it went.

use core::ptr::{addr_of, read_volatile, write_volatile};

const PAINT: u32 = 0x5AFE_57AC;

unsafe extern "C" {
    /// Bottom of the stack region (end of `.bss` and `.uninit`), from cortex-m-rt's `link.x`.
    static _stack_end: u32;
    /// Top of the stack (its first push goes just below).
    static _stack_start: u32;
}

fn bounds() -> (usize, usize) {
    (
        addr_of!(_stack_end) as usize,
        addr_of!(_stack_start) as usize,
    )
}

/// Paints the unused stack, from its bottom to a little below the current stack pointer.
pub fn paint() {
    let (bottom, _) = bounds();
    let sp = cortex_m::register::msp::read() as usize;
    let mut p = bottom;
    while p + 64 < sp {
        // SAFETY: `p` is word-aligned (cortex-m-rt aligns `_stack_end` to 4) and lies between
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
