//! `swarm completions SHELL` and `swarm man`: generated from the arguments themselves, so
//! they never drift from `--help`.

use clap::CommandFactory;

use crate::args::Cli;
use crate::error::CliError;

/// Prints the completion script of `shell` (hidden subcommands left out).
pub fn completions(shell: clap_complete::Shell) -> Result<(), CliError> {
    let mut cmd = Cli::command();
    let mut out = Vec::new();
    clap_complete::generate(shell, &mut cmd, "swarm", &mut out);
    super::write_output("completions", std::path::Path::new(crate::args::STDOUT), &out)
}

/// Prints the manual page, roff, with a section per subcommand.
pub fn man() -> Result<(), CliError> {
    let cmd = Cli::command();
    let mut out = Vec::new();
    let io = |e: std::io::Error| CliError::Run(format!("cannot render the manual page: {e}"));
    let man = clap_mangen::Man::new(cmd.clone());
    man.render_title(&mut out).map_err(io)?;
    man.render_name_section(&mut out).map_err(io)?;
    man.render_synopsis_section(&mut out).map_err(io)?;
    man.render_description_section(&mut out).map_err(io)?;
    man.render_options_section(&mut out).map_err(io)?;
    for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
        // clap names take 'static text; a page is printed once per process
        let name: &'static str = Box::leak(format!("swarm {}", sub.get_name()).into_boxed_str());
        let sub = sub.clone().name(name).bin_name(name);
        let page = clap_mangen::Man::new(sub);
        page.render_synopsis_section(&mut out).map_err(io)?;
        page.render_description_section(&mut out).map_err(io)?;
        page.render_options_section(&mut out).map_err(io)?;
    }
    man.render_version_section(&mut out).map_err(io)?;
    super::write_output("man", std::path::Path::new(crate::args::STDOUT), &out)
}
