//! Instruction counting. Under QEMU with `-icount shift=0` (`ICOUNT=1 ./qemu-run.sh`) every
//! instruction takes exactly 1 ns of virtual time, and on Arm SysTick, clocked by the core clock
//! of the MPS2 board model (25 MHz on the AN385 and AN386, 20 MHz on the AN505), ticks once per
//! 40 (50) instructions: a pair of readings counts the instructions between them to ±40 (±50);
//! on RISC-V `minstret` counts them exactly. Counts here are taken over many calls (a whole clip, or
//! repeated calls), so the error per call is a fraction of an instruction. On real hardware the
//! same readings count core cycles instead.

#[cfg(target_arch = "arm")]
pub use arm::Counter;
#[cfg(target_arch = "riscv32")]
pub use riscv::Counter;

#[cfg(target_arch = "arm")]
mod arm {
    use cortex_m::peripheral::SYST;
    use cortex_m::peripheral::syst::SystClkSource;

    /// Instructions per SysTick tick under `-icount shift=0` on `mps2-an385` and `mps2-an386`.
    #[cfg(not(board_an505))]
    const PER_TICK: u64 = 40;
    /// Instructions per SysTick tick under `-icount shift=0` on `mps2-an505`.
    #[cfg(board_an505)]
    const PER_TICK: u64 = 50;

    /// A free-running SysTick.
    pub struct Counter {
        _syst: SYST,
    }

    impl Counter {
        /// Starts SysTick counting down from 2²⁴ − 1 on the core clock, no interrupt (`None` if
        /// the core peripherals were taken already).
        pub fn start() -> Option<Counter> {
            let mut syst = cortex_m::Peripherals::take()?.SYST;
            syst.set_clock_source(SystClkSource::Core);
            syst.set_reload(0x00FF_FFFF);
            syst.clear_current();
            syst.disable_interrupt();
            syst.enable_counter();
            Some(Counter { _syst: syst })
        }

        /// A reading.
        #[inline(always)]
        pub fn now(&self) -> u32 {
            SYST::get_current()
        }

        /// Instructions from reading `start` to now (less than 2²⁴ ticks apart).
        pub fn since(&self, start: u32) -> u64 {
            self.between(start, self.now())
        }

        /// Instructions from reading `start` to reading `end` (less than 2²⁴ ticks apart).
        pub fn between(&self, start: u32, end: u32) -> u64 {
            u64::from(start.wrapping_sub(end) & 0x00FF_FFFF) * PER_TICK
        }
    }
}

/// RISC-V: `minstret`, the instructions retired, exactly (QEMU counts them under `-icount`).
#[cfg(target_arch = "riscv32")]
mod riscv {
    /// The instruction counter.
    pub struct Counter;

    impl Counter {
        /// The counter (always there).
        pub fn start() -> Option<Counter> {
            Some(Counter)
        }

        /// A reading: the low 32 bits of `minstret`.
        #[inline(always)]
        pub fn now(&self) -> u32 {
            ::riscv::register::minstret::read() as u32
        }

        /// Instructions from reading `start` to now (less than 2³² apart).
        pub fn since(&self, start: u32) -> u64 {
            self.between(start, self.now())
        }

        /// Instructions from reading `start` to reading `end` (less than 2³² apart).
        pub fn between(&self, start: u32, end: u32) -> u64 {
            u64::from(end.wrapping_sub(start))
        }
    }
}

/// 4000 `nop`s: a known count, to check [`PER_TICK`] on this machine.
#[inline(never)]
pub fn nops_4000() {
    // SAFETY: `nop` has no effect on memory, registers or flags.
    unsafe {
        core::arch::asm!(
            ".rept 4000",
            "nop",
            ".endr",
            options(nomem, nostack, preserves_flags)
        );
    }
}
