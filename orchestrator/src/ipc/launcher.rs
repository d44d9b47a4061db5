//! The orchestrator's side of an ipc run: check that the machine can hold it, start the
//! world and the agents (the `swarm` executable itself, with hidden subcommands), hand
//! them the scenario, supervise them, collect their reports, and leave nothing of the
//! run behind.
//!
//! A run fails loudly, never with an idle result: an agent that fails (an error exit,
//! or a crash signal such as SIGBUS) stops the run at once; agents that never took part
//! (dead before tick 0) fail it; a world that dies fails it. An agent killed from
//! outside by SIGKILL or SIGTERM is its robot's failure, which the world records and the
//! run survives.

use std::io::Write;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

mod failure;
mod gateways;

use super::assemble::communication;
use super::children::{signal_name, Exit, Proc};
use super::control::{read_frame, Handoff, STOP_BYTE};
use super::domain::Split;
use super::error::{short_list, IpcError};
use super::figures::{take_remote, AgentReport, Death, WorldReport};
use super::first_heard::first_heard;
use super::names::run_prefix;
use super::options::IpcOptions;
use super::services::{clean_up_reaped_run, run_config, run_dirs, run_root};
use super::{preflight, private};
use crate::report::RunReport;
use crate::results::TrialResults;
use swarm_protocol::{RobotId, Scenario};

/// Ctrl-Cs (SIGINT or SIGTERM) received during the run.
static INTERRUPTS: AtomicUsize = AtomicUsize::new(0);

extern "C" fn on_sigint(_: libc::c_int) {
    INTERRUPTS.fetch_add(1, Ordering::SeqCst);
}

/// Ctrl-C (or SIGTERM) asks the run to stop gracefully; a second one stops it at once
/// (it still cleans up). Returns the previous handlers, for [`restore_handlers`].
fn install_sigint_handler() -> [libc::sighandler_t; 2] {
    // SAFETY: the handler only adds to an atomic, which is async-signal-safe.
    unsafe {
        [
            libc::signal(libc::SIGINT, on_sigint as *const () as libc::sighandler_t),
            libc::signal(libc::SIGTERM, on_sigint as *const () as libc::sighandler_t),
        ]
    }
}

fn restore_handlers(old: [libc::sighandler_t; 2]) {
    // SAFETY: puts back what `signal` returned before.
    unsafe {
        libc::signal(libc::SIGINT, old[0]);
        libc::signal(libc::SIGTERM, old[1]);
    }
}

fn interrupts() -> usize {
    INTERRUPTS.load(Ordering::SeqCst)
}

/// For a process that supervises without a launcher (a gateway started by hand): Ctrl-C
/// or SIGTERM raises `stop`. True, once that has happened, from the returned check.
pub fn stop_on_ctrl_c(stop: &super::supervision::StopFlags) -> impl Fn() -> bool {
    INTERRUPTS.store(0, Ordering::SeqCst);
    install_sigint_handler();
    let s = stop.clone();
    std::thread::spawn(move || {
        while interrupts() == 0 {
            std::thread::sleep(Duration::from_millis(50));
        }
        s.request_stop();
    });
    || interrupts() > 0
}

/// Raises the soft open-file limit to the hard one: the orchestrator holds 2 descriptors
/// per agent ([`preflight::descriptors_need`]), past the usual soft limit of 1024 at N of
/// about 480.
pub fn raise_fd_limit() {
    // SAFETY: plain syscalls on a local struct.
    unsafe {
        let mut r = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
        if libc::getrlimit(libc::RLIMIT_NOFILE, &mut r) == 0 && r.rlim_cur < r.rlim_max {
            r.rlim_cur = r.rlim_max;
            libc::setrlimit(libc::RLIMIT_NOFILE, &r);
        }
    }
}

/// Set (to anything) to skip [`preflight::check`]: a test hook, so the tests can see what
/// a run does when the machine runs out during the run.
pub const SKIP_PREFLIGHT_ENV: &str = "SWARM_IPC_SKIP_PREFLIGHT";

/// Raises the open-file limit and refuses a run of `scenario` the machine cannot hold
/// ([`preflight::check`], unless [`SKIP_PREFLIGHT_ENV`] is set), before anything starts.
pub fn refuse_what_cannot_fit(scenario: &Scenario) -> Result<(), IpcError> {
    raise_fd_limit();
    match std::env::var_os(SKIP_PREFLIGHT_ENV) {
        Some(_) => Ok(()),
        None => preflight::check(scenario),
    }
}

/// A run id unique on this machine: `<pid hex>r<clock hex>`, so every file of an
/// orchestrator's runs starts with `sw_<pid hex>r`.
fn new_run_id() -> String {
    let nanos =
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    format!("{:x}r{:06x}", std::process::id(), (nanos & 0xff_ffff) as u64)
}

/// Runs one trial over the ipc transport.
pub fn run(scenario: &Scenario, seed: u64, opts: &IpcOptions) -> Result<RunReport, IpcError> {
    let exe = match &opts.exe {
        Some(p) => p.clone(),
        None => std::env::current_exe().map_err(|e| IpcError::NoExecutable(e.to_string()))?,
    };
    refuse_what_cannot_fit(scenario)?;
    let run_id = new_run_id();
    let mut handoff = Handoff::new(&run_id, seed, scenario, opts.agent_timeout_ms);
    handoff.inject_bad_at_tick = opts.inject_bad_at_tick;
    handoff.max_speed = opts.max_speed;
    handoff.progress = opts.progress;
    handoff.split =
        Split::of_run(&run_id, opts.domains.as_ref(), opts.listen.as_deref(), &opts.remote_domains)
            .map_err(|e| IpcError::control_plane("finding a free loopback port for the gateways", e))?;
    let handoffs = handoff.domain_handoffs();
    let here = |h: &&Handoff| h.split.as_ref().is_none_or(|s| s.is_here(&h.run_id));
    INTERRUPTS.store(0, Ordering::SeqCst);
    let old_handlers = install_sigint_handler();
    let result = handoffs.iter().filter(here).try_for_each(|h| prepare(&h.run_id)).and_then(|()| {
        let outcome = Supervisor::new(&run_id, scenario, opts.agent_timeout_ms, &handoffs).supervise(&exe);
        // Whatever happened, nothing of the run may stay behind, in any domain; every
        // process of it has been reaped.
        let left: Vec<_> =
            handoffs.iter().filter(here).flat_map(|h| clean_up_reaped_run(&h.run_id)).collect();
        let reports = outcome.map_err(|e| e.with_cleanup(&run_id, left.clone()))?;
        if !left.is_empty() {
            return Err(IpcError::LeftBehind { run_id: run_id.clone(), files: left, failure: String::new() });
        }
        Ok(reports)
    });
    restore_handlers(old_handlers);
    let (world_report, mut agent_reports, deaths, mut gateway_reports) = result?;
    take_remote(&mut agent_reports, &mut gateway_reports);
    let results: TrialResults =
        serde_json::from_str(&world_report.results_json).map_err(|e| IpcError::BadResults(e.to_string()))?;
    let n = scenario.trial.robots as usize;
    let mut communication = communication(&run_id, n, &world_report, &agent_reports, scenario.dt());
    communication.deaths = deaths;
    communication.gateways = gateway_reports;
    Ok(RunReport { results, communication: Some(communication) })
}

/// Before any child: this user's private directory, the run's root in it, and the run's
/// management segment, owner-only (see [`private`]).
pub fn prepare(run_id: &str) -> Result<(), IpcError> {
    let cfg = run_config(run_id)?;
    let [root, nodes, services] = run_dirs(&cfg);
    private::create_run_dirs(&root, &[nodes, services])?;
    private::owner_only_mgmt_segment(&cfg).inspect_err(|_| {
        clean_up_reaped_run(run_id);
    })
}

/// The reports of a run: the world's, the agents' that reported, every death, and the
/// gateways' that reported.
type Reports = (WorldReport, Vec<AgentReport>, Vec<Death>, Vec<super::figures::GatewayReport>);

/// How long the world has to report after the stop request, beyond the agent timeout (a
/// tick can wait that long for a silent agent): it finishes its tick and asks the agents
/// to exit (up to 1 s). Past it, everything is killed.
const STOP_GRACE: Duration = Duration::from_secs(2);

/// The orchestrator's watch over one run.
struct Supervisor<'a> {
    run_id: &'a str,
    n: usize,
    agents: Vec<Proc>,
    /// The robot of each of `agents`.
    agent_robot: Vec<usize>,
    /// The hand-off of each domain (one: the run is not split).
    handoffs: &'a [Handoff],
    /// Whose boards each robot's agent opens at start-up ([`first_heard`]).
    first_heard: Vec<Vec<RobotId>>,
    /// The gateway of each domain, in a split run.
    gateways: Vec<Proc>,
    /// The least free space of /dev/shm seen during the run.
    min_free: Option<u64>,
    /// Files of the run found open to others (and tightened).
    loose: Vec<String>,
    next_mode_check: Instant,
    /// How long the world has to report after the stop request.
    stop_grace: Duration,
    /// The kernel's count of OOM kills when the run began, and the memory then available
    /// ([`preflight::memory_room`]).
    oom_at_start: Option<u64>,
    mem_at_start: Option<(u64, String)>,
}

impl<'a> Supervisor<'a> {
    fn new(run_id: &'a str, scenario: &Scenario, agent_timeout_ms: u64, handoffs: &'a [Handoff]) -> Self {
        let n = scenario.trial.robots as usize;
        Self {
            run_id,
            n,
            agents: Vec::with_capacity(n),
            agent_robot: Vec::with_capacity(n),
            handoffs,
            first_heard: first_heard(scenario, handoffs[0].seed),
            gateways: Vec::new(),
            min_free: None,
            loose: Vec::new(),
            next_mode_check: Instant::now(),
            stop_grace: STOP_GRACE + Duration::from_millis(agent_timeout_ms),
            oom_at_start: preflight::oom_kills(),
            mem_at_start: preflight::memory_room(),
        }
    }

    fn supervise(mut self, exe: &std::path::Path) -> Result<Reports, IpcError> {
        let mut world = Proc::spawn(exe, &["__world".into()], &self.handoffs[0])?;
        let world_out = world.child.stdout.take().expect("piped");
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut out = world_out;
            let _ = tx.send(read_frame::<WorldReport>(&mut out));
        });
        let outcome = self
            .start_gateways(exe)
            .and_then(|()| self.start_agents(exe, &mut world))
            .and_then(|()| self.watch(&mut world, &rx));
        if outcome.is_err() {
            Proc::kill_all(
                std::iter::once(&mut world).chain(self.agents.iter_mut()).chain(self.gateways.iter_mut()),
            );
        }
        let report = outcome?;
        self.finish(report, world)
    }

    /// Spawns every agent, stopping at once on a Ctrl-C or a failure.
    fn start_agents(&mut self, exe: &std::path::Path, world: &mut Proc) -> Result<(), IpcError> {
        for robot in 0..self.n {
            if interrupts() > 0 {
                let phase = format!("while starting the agents ({robot} of {} started)", self.n);
                return Err(IpcError::Interrupted {
                    run_id: self.run_id.into(),
                    phase,
                    cleanup: Default::default(),
                });
            }
            // polling every agent per spawn would cost N^2 at start-up
            if robot % 16 == 0 {
                self.sample_free();
                if world.poll() {
                    return Ok(()); // `watch` reports the world's end
                }
                self.check_failures(world)?;
            }
            if let Some(h) = self.handoff_of(robot) {
                let h = h.for_agent(&self.first_heard, robot);
                self.agents.push(Proc::spawn(exe, &["__agent".into(), robot.to_string()], &h)?);
                self.agent_robot.push(robot);
            }
        }
        Ok(())
    }

    /// Waits for the world's end, passing on a Ctrl-C and failing fast on a failed agent.
    fn watch(
        &mut self,
        world: &mut Proc,
        rx: &mpsc::Receiver<std::io::Result<WorldReport>>,
    ) -> Result<WorldReport, IpcError> {
        let mut stop_sent: Option<Instant> = None;
        let mut last_poll = Instant::now();
        while !world.poll() {
            let asked = interrupts();
            if asked > 0 && stop_sent.is_none() {
                if let Some(s) = world.stdin.as_mut() {
                    let _ = s.write_all(&[STOP_BYTE]).and_then(|_| s.flush());
                }
                stop_sent = Some(Instant::now());
            }
            if let Some(at) = stop_sent {
                if asked > 1 || at.elapsed() > self.stop_grace {
                    let phase = "while stopping (the world did not report in time)".to_string();
                    return Err(IpcError::Interrupted {
                        run_id: self.run_id.into(),
                        phase,
                        cleanup: Default::default(),
                    });
                }
            }
            self.sample_free();
            if last_poll.elapsed() >= Duration::from_millis(50) {
                last_poll = Instant::now();
                self.check_failures(world)?;
                self.check_gateways()?;
                self.check_modes();
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let status = world.status;
        let report = rx.recv_timeout(Duration::from_secs(2)).ok().and_then(Result::ok);
        match report.filter(|_| status.is_some_and(|s| s.success())) {
            Some(r) => Ok(r),
            None => Err(self.world_died(world)),
        }
    }

    fn sample_free(&mut self) {
        if let Some((free, _, _)) = preflight::shm_free() {
            self.min_free = Some(self.min_free.map_or(free, |m| m.min(free)));
        }
    }

    /// The first agent that failed (an error exit or a crash), unless the world has
    /// ended too, which is then the cause.
    fn check_failures(&mut self, world: &mut Proc) -> Result<(), IpcError> {
        for (robot, a) in self.agent_robot.iter().copied().zip(self.agents.iter_mut()) {
            a.poll();
            if let Exit::Failed(how) = a.exit() {
                if world.poll() {
                    return Ok(()); // the world's end explains it; `watch` reports it
                }
                return Err(self.agent_failed(robot, how, "during the run".into()));
            }
        }
        Ok(())
    }

    /// What other users could reach of the run is this user's and owner-only: its
    /// segments in /dev/shm, this user's directory and the run's root (everything else is
    /// inside those). One that is not is tightened and remembered (the run then fails).
    /// Listing /dev/shm costs about a microsecond per file, so it runs at most every
    /// second and less often for large runs.
    fn check_modes(&mut self) {
        if Instant::now() < self.next_mode_check {
            return;
        }
        let t0 = Instant::now();
        let mut paths = private::shm_entries(&run_prefix(self.run_id));
        paths.extend([private::user_dir(), run_root(self.run_id)]);
        for path in paths {
            if let Some(why) = private::loose(&path) {
                private::tighten(&path);
                if !self.loose.contains(&why) {
                    self.loose.push(why);
                }
            }
        }
        self.next_mode_check = Instant::now() + Duration::from_secs(1).max(t0.elapsed() * 50);
    }

    /// After the world's report: the agents exit (a stopped or hung one is killed), their
    /// reports are read, and the run is judged.
    fn finish(mut self, report: WorldReport, mut world: Proc) -> Result<Reports, IpcError> {
        let deadline = Instant::now() + Duration::from_millis(1500);
        while self.agents.iter_mut().any(|a| !a.poll()) && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(5));
        }
        Proc::kill_all(self.agents.iter_mut());
        let agent_reports: Vec<AgentReport> = self.agents.iter_mut().filter_map(Proc::report).collect();
        let gateway_reports = self.finish_gateways();
        world.stdin = None;
        let deaths = self.judge(&report)?;
        Ok((report, agent_reports, deaths, gateway_reports))
    }

    /// Fails a run whose results are not a trial's: an agent failed, agents never took
    /// part, an interruption before the first tick, files open to others. Gives every
    /// death: the world's, and agents killed from outside before it noticed.
    fn judge(&self, report: &WorldReport) -> Result<Vec<Death>, IpcError> {
        let when = |robot: usize| {
            report.deaths.iter().find(|d| d.robot as usize == robot).map(|d| match d.tick {
                0 => "before the trial started".to_string(),
                t => format!("at tick {t}"),
            })
        };
        if self.oom_cause().is_some() {
            // an agent the OOM killer ended is the machine's failure, not its robot's
            if let Some(robot) = self
                .agents
                .iter()
                .position(|a| a.exit() == Exit::Killed(libc::SIGKILL))
                .map(|at| self.agent_robot[at])
            {
                let how = format!("was killed by {}", signal_name(libc::SIGKILL));
                return Err(self.agent_failed(
                    robot,
                    how,
                    when(robot).unwrap_or_else(|| "after the trial".into()),
                ));
            }
        }
        for (robot, a) in self.agent_robot.iter().copied().zip(&self.agents) {
            let Exit::Failed(how) = a.exit() else { continue };
            let when = match when(robot) {
                Some(w) => w,
                // after the trial: its results stand, unless it crashed
                None if !how.contains("signal") => continue,
                None => "after the trial".into(),
            };
            return Err(self.agent_failed(robot, how, when));
        }
        let dead: Vec<&Death> = report.deaths.iter().filter(|d| d.tick == 0).collect();
        if report.interrupted && report.ticks == 0 {
            // stopped during the hello: the agents not yet started are named, no results
            let mut phase = "before the first tick".to_string();
            if !dead.is_empty() {
                let robots: Vec<u32> = dead.iter().map(|d| d.robot).collect();
                phase += &format!(
                    " ({} of {} agents had not started: robots {})",
                    robots.len(),
                    self.n,
                    short_list(&robots)
                );
            }
            return Err(IpcError::Interrupted {
                run_id: self.run_id.into(),
                phase,
                cleanup: Default::default(),
            });
        }
        if !dead.is_empty() {
            let mut causes: Vec<&str> = dead.iter().map(|d| d.cause.as_str()).collect();
            causes.dedup();
            return Err(IpcError::AgentsDidNotStart {
                run_id: self.run_id.into(),
                robots: self.n,
                dead: dead.iter().map(|d| d.robot).collect(),
                causes: (causes.join(", ") + &self.shm_cause()).into(),
                cleanup: Default::default(),
            });
        }
        if !self.loose.is_empty() {
            return Err(IpcError::NotOwnerOnly { run_id: self.run_id.into(), files: self.loose.clone() });
        }
        let mut deaths = report.deaths.clone();
        for (robot, a) in self.agent_robot.iter().copied().zip(&self.agents) {
            let known = deaths.iter().any(|d| d.robot as usize == robot);
            if matches!(a.exit(), Exit::Killed(_)) && !known && report.interrupted {
                // killed while the run was being stopped, before the world's sweep
                deaths.push(Death { robot: robot as u32, tick: report.ticks, cause: "exited".into() });
            }
        }
        Ok(deaths)
    }
}
