//! Puts the board's memory map (`memory/`: the AN505's for Armv8-M, QEMU `virt`'s for RISC-V, the
//! AN500's with more RAM for the `paper` build, the AN385/AN386's for the others) where cortex-m-rt's `link.x` finds it, as `memory.x`, and rebuilds when it changes.
//! (No `memory.x` lies in the package root: the linker would take it before this one.)

use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let target = std::env::var("TARGET").unwrap_or_default();
    let paper = std::env::var_os("CARGO_FEATURE_PAPER").is_some();
    let map = if paper {
        "memory/mps2-an500-paper.x"
    } else if target.starts_with("thumbv8m") {
        "memory/mps2-an505.x"
    } else if target.starts_with("riscv32") {
        "memory/qemu-virt-riscv32.x"
    } else {
        "memory/mps2-an385-an386.x"
    };
    std::fs::copy(map, out.join("memory.x")).expect("the memory map is readable");
    // The AN505's core clock is 20 MHz (AN385/AN386: 25 MHz): SysTick's ticks per instruction
    // under `-icount shift=0` differ (count.rs).
    println!("cargo::rustc-check-cfg=cfg(board_an505)");
    if target.starts_with("thumbv8m") {
        println!("cargo::rustc-cfg=board_an505");
    }
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory");
    println!("cargo:rerun-if-changed=build.rs");
}
