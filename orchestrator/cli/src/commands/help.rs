//! `swarm completions SHELL` and `swarm man`: generated from the arguments themselves, so
//! they never drift from `--help`.

use crate::error::CliError;

/// The command line without its hidden subcommands (the ipc transport's processes),
/// rebuilt from the visible ones: clap's scripts would offer hidden ones too.
fn public_command() -> clap::Command {
    let cmd = crate::args::command();
    let mut public = clap::Command::new("swarm")
        .version(cmd.get_version().unwrap_or_default().to_string())
        .about(cmd.get_about().cloned().unwrap_or_default())
        .subcommand_required(true);
    for a in cmd.get_arguments().filter(|a| !matches!(a.get_id().as_str(), "help" | "version")) {
        public = public.arg(a.clone());
    }
    public.subcommands(cmd.get_subcommands().filter(|s| !s.is_hide_set()).cloned())
}

/// Prints the completion script of `shell` (hidden subcommands left out).
pub fn completions(shell: clap_complete::Shell) -> Result<(), CliError> {
    let mut cmd = public_command();
    let mut out = Vec::new();
    clap_complete::generate(shell, &mut cmd, "swarm", &mut out);
    super::write_output("completions", std::path::Path::new(crate::args::STDOUT), &out)
}

/// Prints the manual page, roff, with a section per subcommand.
pub fn man() -> Result<(), CliError> {
    let cmd = public_command();
    let mut out = Vec::new();
    let io = |e: std::io::Error| CliError::Run(format!("cannot render the manual page: {e}"));
    let man = clap_mangen::Man::new(cmd.clone());
    man.render_title(&mut out).map_err(io)?;
    man.render_name_section(&mut out).map_err(io)?;
    man.render_synopsis_section(&mut out).map_err(io)?;
    man.render_description_section(&mut out).map_err(io)?;
    man.render_options_section(&mut out).map_err(io)?;
    for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
        let name = format!("swarm {}", sub.get_name());
        let sub = sub.clone().name(name.clone()).bin_name(name);
        let page = clap_mangen::Man::new(sub);
        page.render_synopsis_section(&mut out).map_err(io)?;
        page.render_description_section(&mut out).map_err(io)?;
        page.render_options_section(&mut out).map_err(io)?;
    }
    man.render_version_section(&mut out).map_err(io)?;
    super::write_output("man", std::path::Path::new(crate::args::STDOUT), &out)
}
