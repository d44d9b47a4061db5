//! The orchestrator's side of an ipc run: start the world and the agents (the `swarm`
//! executable itself, with hidden subcommands), hand them the scenario, supervise them,
//! collect their reports, and leave nothing of the run behind.

use std::io::{Read, Write};
use std::process::{Child, ChildStdin, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use super::cells::CellGrid;
use super::control::{read_frame, write_frame, Handoff, STOP_BYTE};
use super::names;
use swarm_protocol::radio::Deliveries;
use swarm_protocol::Scenario;

use super::error::IpcError;
use super::figures::{AgentReport, Communication, ProcessFigures, ServiceLoad, Wakeups, WorldReport};
use super::options::IpcOptions;
use super::peer::PeerRejections;
use super::services::clean_up_run;
use crate::report::RunReport;
use crate::results::TrialResults;
use crate::transport::Transport;

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_sigint(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Ctrl-C (or SIGTERM) asks the run to stop gracefully (a second one as well: the run
/// still cleans up). Returns the previous handlers, for [`restore_handlers`].
fn install_sigint_handler() -> [libc::sighandler_t; 2] {
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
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

/// Raises the soft open-file limit to the hard one: the world holds about 13 descriptors
/// per agent, past the usual soft limit of 1024 at N of about 75.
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

/// A run id unique on this machine: pid and a clock reading.
fn new_run_id() -> String {
    let nanos =
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    format!("{:x}{:06x}", std::process::id(), (nanos & 0xff_ffff) as u64)
}

struct Proc {
    child: Child,
    stdin: Option<ChildStdin>,
    exited: bool,
}

impl Proc {
    fn spawn(exe: &std::path::Path, args: &[String], handoff: &Handoff) -> Result<Self, IpcError> {
        use std::os::unix::process::CommandExt;
        let mut child = std::process::Command::new(exe)
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            // Own process group: a Ctrl-C in the terminal reaches only the orchestrator,
            // which stops the run in order.
            .process_group(0)
            .spawn()
            .map_err(|e| IpcError::Spawn {
                process: format!("{args:?}"),
                exe: exe.display().to_string(),
                detail: e.to_string(),
            })?;
        let mut stdin = child.stdin.take();
        if let Some(s) = stdin.as_mut() {
            write_frame(s, handoff)
                .map_err(|e| IpcError::control_plane(&format!("handing off to {args:?}"), e))?;
        }
        Ok(Self { child, stdin, exited: false })
    }

    fn poll(&mut self) -> bool {
        if !self.exited {
            self.exited = matches!(self.child.try_wait(), Ok(Some(_)) | Err(_));
        }
        self.exited
    }

    fn kill(&mut self) {
        if !self.poll() {
            let _ = self.child.kill();
            let _ = self.child.wait();
            self.exited = true;
        }
    }
}

/// Runs one trial over the ipc transport.
pub fn run(scenario: &Scenario, seed: u64, opts: &IpcOptions) -> Result<RunReport, IpcError> {
    let exe = match &opts.exe {
        Some(p) => p.clone(),
        None => std::env::current_exe().map_err(|e| IpcError::NoExecutable(e.to_string()))?,
    };
    raise_fd_limit();
    INTERRUPTED.store(false, Ordering::SeqCst);
    let old_handlers = install_sigint_handler();
    let run_id = new_run_id();
    let mut handoff = Handoff::new(&run_id, seed, scenario, opts.agent_timeout_ms);
    handoff.inject_bad_at_tick = opts.inject_bad_at_tick;
    handoff.max_speed = opts.max_speed;
    if CellGrid::of(scenario).is_some() {
        let world = swarm_world::World::new(scenario, seed).map_err(|e| IpcError::Scenario(e.to_string()))?;
        handoff.initial_positions = world.observations().iter().map(|o| [o.pose[0], o.pose[1]]).collect();
    }
    let n = scenario.trial.robots as usize;

    let outcome = supervise(&exe, &run_id, n, &handoff);
    // Whatever happened, nothing of the run may stay behind.
    let left = clean_up_run(&run_id);
    restore_handlers(old_handlers);
    let (world_report, agent_reports) = outcome?;
    if !left.is_empty() {
        return Err(IpcError::LeftBehind { run_id, files: left });
    }
    let results: TrialResults =
        serde_json::from_str(&world_report.results_json).map_err(|e| IpcError::BadResults(e.to_string()))?;
    let cells = CellGrid::of(scenario).is_some();
    let communication = communication(&run_id, n, &world_report, &agent_reports, scenario.dt(), cells);
    Ok(RunReport { results, communication: Some(communication) })
}

type Reports = (WorldReport, Vec<AgentReport>);

fn supervise(exe: &std::path::Path, run_id: &str, n: usize, handoff: &Handoff) -> Result<Reports, IpcError> {
    let mut world = Proc::spawn(exe, &["__world".into()], handoff)?;
    let world_out = world.child.stdout.take().expect("piped");
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut out = world_out;
        let _ = tx.send(read_frame::<WorldReport>(&mut out));
    });
    let mut agents: Vec<Proc> = Vec::with_capacity(n);
    for robot in 0..n {
        match Proc::spawn(exe, &["__agent".into(), robot.to_string()], handoff) {
            Ok(p) => agents.push(p),
            Err(e) => {
                world.kill();
                agents.iter_mut().for_each(Proc::kill);
                return Err(e);
            }
        }
    }

    let mut stop_sent = false;
    while !world.poll() {
        if INTERRUPTED.load(Ordering::SeqCst) && !stop_sent {
            if let Some(s) = world.stdin.as_mut() {
                let _ = s.write_all(&[STOP_BYTE]).and_then(|_| s.flush());
            }
            stop_sent = true;
        }
        agents.iter_mut().for_each(|a| {
            a.poll();
        });
        std::thread::sleep(Duration::from_millis(5));
    }
    let status = world.child.wait().ok();
    let report = rx.recv_timeout(Duration::from_secs(2)).ok().and_then(Result::ok);
    let Some(report) = report.filter(|_| status.is_some_and(|s| s.success())) else {
        agents.iter_mut().for_each(Proc::kill);
        let how = match status {
            Some(s) => {
                use std::os::unix::process::ExitStatusExt;
                match s.signal() {
                    Some(sig) => format!("was killed by signal {sig}"),
                    None => format!("exited with {s}"),
                }
            }
            None => "vanished".into(),
        };
        return Err(IpcError::WorldDied { run_id: run_id.into(), how, agents: n });
    };

    // The world has asked the agents to exit; give them a moment, then stop the rest (a
    // stopped or hung agent can only be killed).
    let deadline = Instant::now() + Duration::from_millis(1500);
    while agents.iter_mut().any(|a| !a.poll()) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(5));
    }
    let mut agent_reports = Vec::with_capacity(n);
    for a in agents.iter_mut() {
        let clean = a.exited && a.child.wait().is_ok_and(|s| s.success());
        a.kill();
        a.stdin = None;
        let mut bytes = Vec::new();
        if let Some(mut out) = a.child.stdout.take() {
            let _ = out.read_to_end(&mut bytes);
        }
        if clean {
            if let Ok(r) = read_frame::<AgentReport>(&mut bytes.as_slice()) {
                agent_reports.push(r);
            }
        }
    }
    world.stdin = None;
    Ok((report, agent_reports))
}

/// What each service carried: per robot its observations (and their wake-ups) and its
/// commands, per peer service its beacons and windows, and the world's wake-ups.
fn service_loads(n: usize, w: &WorldReport, agents: &[AgentReport], cells: bool) -> Vec<ServiceLoad> {
    use std::mem::size_of;
    use swarm_protocol::{Beacon, BehaviouralWindow, Command, Observation};
    let mut services = Vec::with_capacity(2 * n + 3);
    for robot in 0..n {
        let name = names::observation_service(robot as u32);
        let sent = w.observations_sent[robot];
        services.push(ServiceLoad {
            service: name.clone(),
            pattern: "publish-subscribe".into(),
            messages: sent,
            bytes: sent * size_of::<Observation>() as u64,
        });
        services.push(ServiceLoad {
            service: name,
            pattern: "event".into(),
            messages: w.observation_notifies[robot],
            bytes: 0,
        });
    }
    for a in agents {
        services.push(ServiceLoad {
            service: names::command_service(a.robot),
            pattern: "publish-subscribe".into(),
            messages: a.commands_sent,
            bytes: a.commands_sent * size_of::<Command>() as u64,
        });
    }
    // per group service under global exchange; under local, summed over the cell services
    // (an agent publishes on the cell it is in, which changes)
    let (groups, per) = if cells { (1, n.max(1)) } else { names::peer_groups(n) };
    let peer_name = |kind: &str, g: usize| {
        if cells {
            names::peer_cell_service(kind, 0).replace("/0", "/*")
        } else {
            names::peer_service(kind, g)
        }
    };
    for g in 0..groups {
        let beacons: u64 =
            agents.iter().filter(|a| a.robot as usize / per == g).map(|a| a.beacons_sent).sum();
        services.push(ServiceLoad {
            service: peer_name(names::BEACON_KIND, g),
            pattern: "publish-subscribe".into(),
            messages: beacons,
            bytes: beacons * size_of::<Beacon>() as u64,
        });
        let windows: u64 =
            agents.iter().filter(|a| a.robot as usize / per == g).map(|a| a.windows_sent).sum();
        if windows > 0 {
            services.push(ServiceLoad {
                service: peer_name(names::WINDOW_KIND, g),
                pattern: "publish-subscribe".into(),
                messages: windows,
                bytes: windows * size_of::<BehaviouralWindow>() as u64,
            });
        }
    }
    services.push(ServiceLoad {
        service: names::COMMAND_EVENT.into(),
        pattern: "event".into(),
        messages: agents.iter().map(|a| a.command_notifies).sum(),
        bytes: 0,
    });
    services
}

fn communication(
    run_id: &str,
    n: usize,
    w: &WorldReport,
    agents: &[AgentReport],
    dt: f64,
    cells: bool,
) -> Communication {
    let services = service_loads(n, w, agents, cells);
    let mut rejected = PeerRejections::default();
    agents.iter().for_each(|a| {
        rejected.add(&a.beacons_rejected);
        rejected.add(&a.windows_rejected);
    });
    let agent_wakeups: u64 = agents.iter().map(|a| a.process.wakeups).sum();
    let mut processes = vec![ProcessFigures::of_self("orchestrator", 0), w.process.clone()];
    processes.extend(agents.iter().map(|a| a.process.clone()));
    Communication {
        transport: Transport::Ipc,
        run_id: run_id.into(),
        interrupted: w.interrupted,
        ticks: w.ticks,
        wall_s: w.wall_s,
        real_time_factor: if w.wall_s > 0.0 { w.ticks as f64 * dt / w.wall_s } else { 0.0 },
        tick_latency: w.latency,
        wakeups: Wakeups {
            world: w.process.wakeups,
            agents: agent_wakeups,
            per_tick: (w.process.wakeups + agent_wakeups) as f64 / w.ticks.max(1) as f64,
        },
        services,
        processes,
        deaths: w.deaths.clone(),
        rejected_peer_messages: rejected,
        commands_from_dead_agents: w.commands_from_dead,
        delivered: agents.iter().fold(Deliveries::default(), |mut d, a| {
            d.add(&a.delivered);
            d
        }),
        shared_memory: w.shared_memory,
        stop_notifications: w.stop_notifies,
        cell_opens: agents.iter().map(|a| a.cell_opens).sum(),
    }
}
