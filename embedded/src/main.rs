//! # seaband-firmware
//!
//! `seaband_gnc::Pilot` on a Cortex-M7 (`thumbv7em-none-eabihf`, QEMU's `mps2-an500`): the
//! 6.2.2 field case of `seaband-fieldcase`, run for `seaband_fieldcase::DEFAULT_STEPS` GNC
//! steps, its digest printed over semihosting, then exit status 0 (1 on a panic or a pilot
//! that cannot be built). The host runs the same `seaband_fieldcase` functions (the example
//! `host_digest`); `scripts/qemu/run-firmware.sh` checks that the two printouts agree.
//!
//! Then it replays `seaband_fieldcase::RECORDED_NAV_CSV` (300 navigation states recorded
//! from the simulator's run of 6.2.2) through a fresh pilot and prints that digest too.
//!
//! Besides the digests (lines as `key=value`) it prints, as `# ` lines, what it measured:
//! * the heap high-water mark of each run, before its printout (a counting wrapper around
//!   the global allocator),
//! * the stack used (the stack is painted before the run and scanned after it),
//! * instructions per step, from SysTick under `qemu-system-arm -icount shift=0` (one
//!   instruction per nanosecond of virtual time), calibrated against a loop of known length.
//!   Without `-icount` the figure is host time and means nothing.

#![no_std]
#![no_main]

extern crate alloc;

use core::alloc::{GlobalAlloc, Layout};
use core::mem::MaybeUninit;
use core::sync::atomic::{AtomicUsize, Ordering};

use cortex_m::peripheral::{SYST, syst::SystClkSource};
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use embedded_alloc::LlffHeap;
use seaband_fieldcase::seaband_gnc::PilotStatus;

/// Heap for the pilot (the band, the fallback's search): 1 MiB of the 4 MiB SSRAM2&3.
const HEAP_BYTES: usize = 1 << 20;

/// The global allocator: a linked-list heap over a static array, counting the bytes in use
/// and their high-water mark.
struct CountingHeap {
    heap: LlffHeap,
    used: AtomicUsize,
    peak: AtomicUsize,
}

// SAFETY: every call is forwarded to `LlffHeap`, a correct allocator (behind a critical
// section); the counters only observe the sizes.
unsafe impl GlobalAlloc for CountingHeap {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract is passed on unchanged.
        let p = unsafe { self.heap.alloc(layout) };
        if !p.is_null() {
            let now = self.used.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            self.peak.fetch_max(now, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { self.heap.dealloc(ptr, layout) };
        self.used.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static HEAP: CountingHeap = CountingHeap {
    heap: LlffHeap::empty(),
    used: AtomicUsize::new(0),
    peak: AtomicUsize::new(0),
};

/// What the painted stack holds where it was never written.
const PAINT: u32 = 0x5eab_a4d5;

unsafe extern "C" {
    /// End of the statics in RAM (cortex-m-rt's `link.x`): the stack may grow down to here.
    static mut __sheap: u32;
    /// Top of the stack (end of RAM).
    static _stack_start: u32;
}

/// Paints the stack from the end of the statics up to a little below the current stack
/// pointer.
fn paint_stack() {
    let bottom = &raw mut __sheap;
    let sp = cortex_m::register::msp::read() as usize - 64;
    let mut p = bottom;
    while (p as usize) < sp {
        // SAFETY: between the end of the statics and (below) the stack pointer: free RAM.
        unsafe { p.write_volatile(PAINT) };
        p = p.wrapping_add(1);
    }
}

/// Bytes of stack ever used: from the top of RAM down to the lowest word not painted.
fn stack_used() -> usize {
    let mut p = (&raw mut __sheap) as *const u32;
    // SAFETY: reads words of RAM between the statics and the stack pointer, all initialised
    // by `paint_stack` or by the stack itself.
    while unsafe { p.read_volatile() } == PAINT {
        p = p.wrapping_add(1);
    }
    (&raw const _stack_start) as usize - p as usize
}

/// SysTick ticks elapsed from `earlier` to `later` (a 24-bit down-counter, at most one wrap).
fn ticks_between(earlier: u32, later: u32) -> u32 {
    earlier.wrapping_sub(later) & 0x00ff_ffff
}

/// Instructions per SysTick tick, measured on a loop of two instructions per turn.
fn instructions_per_tick() -> f64 {
    const TURNS: u32 = 1_000_000;
    let before = SYST::get_current();
    // SAFETY: a register-only loop (`subs` + `bne`), no memory touched.
    unsafe {
        core::arch::asm!(
            "1:",
            "subs {n}, {n}, #1",
            "bne 1b",
            n = inout(reg) TURNS => _,
            options(nomem, nostack),
        );
    }
    let ticks = ticks_between(before, SYST::get_current());
    f64::from(2 * TURNS) / f64::from(ticks.max(1))
}

#[entry]
fn main() -> ! {
    paint_stack();
    {
        static mut MEMORY: [MaybeUninit<u8>; HEAP_BYTES] = [MaybeUninit::uninit(); HEAP_BYTES];
        // SAFETY: called once, before any allocation; MEMORY is used by nothing else.
        unsafe { HEAP.heap.init((&raw mut MEMORY) as usize, HEAP_BYTES) }
    }
    let Some(mut core) = cortex_m::Peripherals::take() else {
        hprintln!("error: the core peripherals are taken");
        exit(debug::EXIT_FAILURE)
    };
    core.SYST.set_clock_source(SystClkSource::Core);
    core.SYST.set_reload(0x00ff_ffff);
    core.SYST.clear_current();
    core.SYST.enable_counter();
    let per_tick = instructions_per_tick();

    // Ticks between consecutive steps' callbacks: one `Pilot::step` plus the kinematic
    // vehicle and the digest's bookkeeping (a few hundred instructions).
    let mut last = SYST::get_current();
    let (mut sum, mut max, mut max_at, mut counted) = (0u64, 0u32, 0usize, 0u64);
    let mut flying_until = None;
    let result = seaband_fieldcase::run(seaband_fieldcase::DEFAULT_STEPS, |k, out| {
        let now = SYST::get_current();
        let ticks = ticks_between(last, now);
        last = now;
        if flying_until.is_none() && matches!(out.plan.status, PilotStatus::Done) {
            flying_until = Some(k);
        }
        // Step 0 also builds the band; the steps after the mission are holds.
        if k > 0 && flying_until.is_none() {
            sum += u64::from(ticks);
            if ticks > max {
                (max, max_at) = (ticks, k);
            }
            counted += 1;
        }
    });
    let digest = match result {
        Ok(d) => d,
        Err(e) => {
            hprintln!("error: {}", e);
            exit(debug::EXIT_FAILURE)
        }
    };
    for line in digest.lines() {
        hprintln!("{}", line);
    }
    let heap_run = HEAP.peak.load(Ordering::Relaxed);
    // The recorded 6.2.2 input (open loop), timed the same way, its heap counted afresh.
    HEAP.peak
        .store(HEAP.used.load(Ordering::Relaxed), Ordering::Relaxed);
    let Ok(states) = seaband_fieldcase::parse_recording(seaband_fieldcase::RECORDED_NAV_CSV) else {
        hprintln!("error: the recorded input does not parse");
        exit(debug::EXIT_FAILURE)
    };
    let mut last = SYST::get_current();
    let (mut replay_sum, mut replay_max) = (0u64, 0u32);
    let replay = seaband_fieldcase::replay(&states, |k, _| {
        let now = SYST::get_current();
        let ticks = ticks_between(last, now);
        last = now;
        if k > 0 {
            replay_sum += u64::from(ticks);
            replay_max = replay_max.max(ticks);
        }
    });
    let heap_replay = HEAP.peak.load(Ordering::Relaxed);
    match replay {
        Ok(d) => {
            for line in d.lines() {
                hprintln!("{}", line);
            }
        }
        Err(e) => {
            hprintln!("error: {}", e);
            exit(debug::EXIT_FAILURE)
        }
    }
    let replay_mean = replay_sum as f64 / (states.len().max(2) - 1) as f64;

    let mean = sum as f64 / counted.max(1) as f64;
    hprintln!(
        "# heap high-water mark: {} B in the closed-loop run, {} B in the replay (its 300 inputs and outputs included), of {} B",
        heap_run,
        heap_replay,
        HEAP_BYTES
    );
    hprintln!("# stack used: {} B", stack_used());
    hprintln!(
        "# instructions per step (steps 1 to {}, while flying): mean {:.0}, max {:.0} at step {} ({:.3} per SysTick tick)",
        counted,
        mean * per_tick,
        f64::from(max) * per_tick,
        max_at,
        per_tick
    );
    hprintln!(
        "# instructions per step of the recorded input (steps 1 to {}): mean {:.0}, max {:.0}",
        states.len().saturating_sub(1),
        replay_mean * per_tick,
        f64::from(replay_max) * per_tick
    );
    exit(debug::EXIT_SUCCESS)
}

/// Ends the run with `status` (semihosting SYS_EXIT: QEMU exits with it).
fn exit(status: debug::ExitStatus) -> ! {
    debug::exit(status);
    // Not reached under QEMU; a debugger-less board sleeps.
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("panic: {}", info);
    exit(debug::EXIT_FAILURE)
}
