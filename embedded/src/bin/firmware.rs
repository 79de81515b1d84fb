//! The firmware of the microcontroller check: a bare-metal Cortex-M4F program
//! (`thumbv7em-none-eabihf`, hard-float FPv4-SP) that replays the drive compiled into it
//! (`DEKF_DRIVE`, the path of a drive written by `host drive`) through the f32 estimator and
//! prints, over semihosting, the same `result` lines as `host replay`, then the RAM it used:
//! the estimator's size and the peak of the stack, measured by painting the free stack with
//! a pattern before the replay and finding the deepest word the replay overwrote; and the
//! instructions per step. QEMU is not cycle-accurate, but with `-icount shift=0` its virtual
//! clock advances one nanosecond per guest instruction, so the SysTick timer (on the
//! processor clock) counts instructions at a fixed ratio, which the firmware calibrates on a
//! block of `nop`s. Run by scripts/embedded.sh under QEMU.
#![no_std]
#![no_main]

use core::fmt::Write;
use core::ptr::{addr_of, addr_of_mut};
use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use cortex_m_rt::{entry, exception, ExceptionFrame};
use cortex_m_semihosting::{debug, hio};
use dekf_core::filter::VehicleEstimator;
use dekf_embedded::{replay, write_outcome, Drive};

/// The drive, compiled in (flash).
static DRIVE: &[u8] = include_bytes!(env!("DEKF_DRIVE"));

/// The word painted over the free stack.
const PAINT: u32 = 0xDEC0_ADDE;
/// Bytes below the current stack pointer left unpainted (the painting loop's own frame).
const PAINT_MARGIN: usize = 256;

/// SysTick's reload: the longest period of its 24-bit counter.
const RELOAD: u32 = 0x00FF_FFFF;
/// SysTick periods elapsed (the `SysTick` exception counts them).
static WRAPS: AtomicU32 = AtomicU32::new(0);
/// `nop`s in the calibration block, and the block's repetitions.
const NOPS: u64 = 1000;
const NOP_BLOCKS: u32 = 1000;

/// SysTick on the processor clock, extended to 64 bits by its wrap count.
struct Ticker;

impl Ticker {
    fn start(mut syst: SYST) -> Self {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_interrupt();
        syst.enable_counter();
        // The counter reads 0 until its first tick loads the reload value.
        while SYST::get_current() == 0 {}
        Ticker
    }

    /// Ticks since `start`.
    fn now(&self) -> u64 {
        loop {
            let before = WRAPS.load(Ordering::Acquire);
            let current = SYST::get_current();
            if WRAPS.load(Ordering::Acquire) == before {
                return u64::from(before) * (u64::from(RELOAD) + 1) + u64::from(RELOAD - current);
            }
        }
    }
}

#[exception]
fn SysTick() {
    WRAPS.fetch_add(1, Ordering::AcqRel);
}

/// `NOP_BLOCKS` blocks of `NOPS` `nop`s (the loop adds about 3 instructions a block).
#[inline(never)]
fn nops() {
    for _ in 0..NOP_BLOCKS {
        // SAFETY: `nop` does nothing.
        unsafe { core::arch::asm!(".rept 1000", "nop", ".endr", options(nomem, nostack)) };
    }
}

extern "C" {
    /// The start of the free RAM between the statics and the stack (cortex-m-rt's `link.x`).
    static mut __sheap: u32;
    /// The top of the stack (cortex-m-rt's `link.x`).
    static _stack_start: u32;
}

/// Paints `[__sheap, sp - PAINT_MARGIN)` and returns its bounds.
#[inline(never)]
fn paint_stack() -> (usize, usize) {
    let bottom = addr_of_mut!(__sheap) as usize;
    let top = cortex_m::register::msp::read() as usize - PAINT_MARGIN;
    let mut p = bottom;
    while p < top {
        // SAFETY: `[__sheap, sp)` is RAM that nothing uses yet: the statics end at `__sheap`
        // (there is no heap), and the stack has not grown below `sp`.
        unsafe { core::ptr::write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }
    (bottom, top)
}

/// The lowest address in `[bottom, top)` whose word is no longer the paint.
#[inline(never)]
fn deepest_write(bottom: usize, top: usize) -> usize {
    let mut p = bottom;
    // SAFETY: the same RAM as in `paint_stack`, read back.
    while p < top && unsafe { core::ptr::read_volatile(p as *const u32) } == PAINT {
        p += 4;
    }
    p
}

fn run(out: &mut hio::HostStream, ticker: &Ticker) -> Result<(), core::fmt::Error> {
    let t0 = ticker.now();
    nops();
    let nop_ticks = ticker.now() - t0;
    let (bottom, top) = paint_stack();
    let drive = match Drive::parse(DRIVE) {
        Ok(d) => d,
        Err(e) => {
            writeln!(out, "error: the compiled-in drive: {e}")?;
            return Err(core::fmt::Error);
        }
    };
    let t0 = ticker.now();
    let outcome = match replay(&drive) {
        Ok(o) => o,
        Err(e) => {
            writeln!(out, "error: the estimator: {e}")?;
            return Err(core::fmt::Error);
        }
    };
    let replay_ticks = ticker.now() - t0;
    let deepest = deepest_write(bottom, top);
    write_outcome(&outcome, out)?;
    let stack_top = addr_of!(_stack_start) as usize;
    writeln!(out, "target records {}", drive.len())?;
    writeln!(out, "target estimator_bytes {}", core::mem::size_of::<VehicleEstimator<f32>>())?;
    writeln!(out, "target stack_peak_bytes {}", stack_top - deepest)?;
    // Instructions per tick, from the calibration (0.025 ticks per instruction: QEMU's MPS2
    // clock of 25 MHz against one instruction a nanosecond under `-icount shift=0`).
    let nop_instructions = NOPS * u64::from(NOP_BLOCKS);
    if nop_ticks > 0 && outcome.steps > 0 {
        let per_step = replay_ticks * nop_instructions / nop_ticks / u64::from(outcome.steps);
        writeln!(out, "target calibration {nop_ticks} ticks for {nop_instructions} nops")?;
        writeln!(out, "target instructions_per_step {per_step}")?;
    }
    if deepest == bottom {
        writeln!(out, "target warning: the stack reached the end of the painted RAM")?;
    }
    Ok(())
}

#[entry]
fn main() -> ! {
    // SAFETY: the only use of the core peripherals in this program.
    let core = unsafe { cortex_m::Peripherals::steal() };
    let ticker = Ticker::start(core.SYST);
    let ok = match hio::hstdout() {
        Ok(mut out) => run(&mut out, &ticker).is_ok(),
        Err(()) => false,
    };
    debug::exit(if ok { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE });
    loop {
        cortex_m::asm::wfi();
    }
}

/// A fault ends the run with a failure instead of hanging QEMU.
#[exception]
unsafe fn HardFault(ef: &ExceptionFrame) -> ! {
    if let Ok(mut err) = hio::hstderr() {
        let _ = writeln!(err, "error: hard fault at pc {:#010x}", ef.pc());
    }
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo<'_>) -> ! {
    if let Ok(mut err) = hio::hstderr() {
        let _ = writeln!(err, "error: panic: {info}");
    }
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
