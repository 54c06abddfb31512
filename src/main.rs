use std::process::ExitCode;

/// Exit code after Ctrl-C or SIGTERM (128 + SIGINT, as shells report it).
const INTERRUPTED: u8 = 130;

/// On SIGINT, SIGTERM or SIGHUP: ask every computation to stop, which unwinds through the
/// code that owns the temporary files (removing them). If that takes more than a second, or on
/// a second signal, remove them here and exit.
fn install_signal_handler() {
    let result = ctrlc::set_handler(|| {
        if teq::cancel::requested() {
            teq::report::output::remove_temporary_files();
            std::process::exit(INTERRUPTED.into());
        }
        teq::cancel::request();
        std::thread::spawn(|| {
            std::thread::sleep(std::time::Duration::from_millis(800));
            teq::report::output::remove_temporary_files();
            eprintln!("{} interrupted", teq::cli::ui::error_prefix());
            std::process::exit(INTERRUPTED.into());
        });
    });
    if let Err(e) = result {
        eprintln!(
            "{} Ctrl-C will not clean up: {e}",
            teq::cli::ui::warning_prefix()
        );
    }
}

fn main() -> ExitCode {
    teq::report::output::note_closed_stdout();
    let cli = teq::cli::Cli::parse_args();
    teq::cli::set_command_line(teq::cli::process_args());
    install_signal_handler();
    match teq::cli::run(cli) {
        Ok(code) => code,
        // The reader of our output went away (`teq sweep | head`): stop quietly.
        Err(e) if teq::report::is_broken_pipe(&e) => ExitCode::SUCCESS,
        // Any error after a stop was asked for (a read cut short, a case restated around the
        // stop) is the stop: exit 130, as every command does.
        Err(e)
            if matches!(e.downcast_ref(), Some(teq::Error::Interrupted))
                || teq::cancel::requested() =>
        {
            eprintln!("{} interrupted", teq::cli::ui::error_prefix());
            ExitCode::from(INTERRUPTED)
        }
        Err(e) => {
            let e = teq::cli::Given::from_env().restate(e);
            let text = teq::text::message(&format!("{e:#}"));
            eprintln!("{} {text}", teq::cli::ui::error_prefix());
            ExitCode::from(2)
        }
    }
}
