//! The host twin of the firmware in `embedded/`: runs [`seaband_fieldcase::run`] for the same
//! number of steps, replays the same recorded states, and prints the same digest lines (`scripts/qemu/run-firmware.sh` compares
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
    let states = seaband_fieldcase::parse_recording(seaband_fieldcase::RECORDED_NAV_CSV)
        .expect("the recording parses");
    let replay = seaband_fieldcase::replay(&states, |_, _| {}).expect("the replay builds");
    for line in replay.lines() {
        println!("{line}");
    }
}
