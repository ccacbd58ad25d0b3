fn main() -> std::process::ExitCode {
    mps::cli::main()
}
