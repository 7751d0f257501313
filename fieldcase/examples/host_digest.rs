//! The host twin of the firmware in `embedded/`: runs [`seaband_fieldcase::run`] for the same
//! number of steps and prints the same digest lines (`scripts/qemu/run-firmware.sh` compares
//! them). Usage: `cargo run -p seaband-fieldcase --example host_digest -- [STEPS]`.

fn main() {
    let steps = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("STEPS is a whole number"))
        .unwrap_or(seaband_fieldcase::DEFAULT_STEPS);
    let digest = seaband_fieldcase::run(steps, |_, _| {}).expect("the field case builds");
    for line in digest.lines() {
        println!("{line}");
    }
}
