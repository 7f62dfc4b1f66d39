fn main() -> std::process::ExitCode {
    navrec::cli::main()
}
