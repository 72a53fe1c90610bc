//! The `exploder` command line, built inside the test package so that the end-to-end
//! tests can run the real binary (`CARGO_BIN_EXE_exploder-e2e`): Cargo only gives that
//! path to tests of the package that owns the binary.

fn main() -> std::process::ExitCode {
    exploder::main()
}
