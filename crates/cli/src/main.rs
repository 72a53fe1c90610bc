//! `exploder`: simulate, render, view and benchmark exploding meshes.

fn main() -> std::process::ExitCode {
    exploder::main()
}
