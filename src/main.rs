fn main() -> std::process::ExitCode {
    inbetween::cli::main()
}
