//! Developer probe: where and why robots stay in place (not part of the tool).
use swarm_agent::Agent;
use swarm_protocol::{Beacon, Scenario};
use swarm_world::World;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: u32 = args[1].parse().unwrap();
    let seed: u64 = args[2].parse().unwrap();
    let mut s = Scenario::default();
    s.trial.robots = n;
    if args[3] == "lpf" {
        s.trial.algorithm = swarm_protocol::Algorithm::Lpf;
    }
    if args[4] == "constrained" {
        s.trial.arena = swarm_protocol::ArenaKind::Constrained;
    }
    let mut world = World::new(&s, seed).unwrap();
    let mut agents: Vec<Agent> = (0..n).map(|i| Agent::new(i, &s, seed)).collect();
    let mut prev: Vec<Beacon> = vec![];
    let mut anchor: Vec<([f64; 3], u64, Vec<u32>)> =
        (0..n).map(|i| (world.pose(i), 0, vec![])).collect();
    for t in 0..s.ticks() {
        let mut cmds = vec![];
        let mut next = vec![];
        for (a, o) in agents.iter_mut().zip(world.observations()) {
            let out = a.step(o, &prev);
            cmds.push(out.command);
            next.push(out.beacon);
        }
        prev = next;
        if let (Some(r), Some(at)) = (std::env::var("ROBOT").ok(), std::env::var("AT").ok()) {
            let r: usize = r.parse().unwrap();
            let at: u64 = at.parse().unwrap();
            if t >= at * 6 && t < at * 6 + 12 {
                let o = &world.observations()[r];
                println!(
                    "t={t} pose={:?} cmd v={:.3} w={:.3} mode={} odo={:?} obs={:?}",
                    o.pose,
                    cmds[r].v,
                    cmds[r].omega,
                    cmds[r].mode,
                    o.odometry,
                    o.obstacles()
                        .iter()
                        .take(4)
                        .map(|x| (
                            format!("{:.2}", x.distance),
                            format!("{:.0}", (x.bearing + o.pose[2]).to_degrees())
                        ))
                        .collect::<Vec<_>>()
                );
            }
        }
        world.step(&cmds);
        for i in 0..n as usize {
            let p = world.pose(i as u32);
            let a = &mut anchor[i];
            if (p[0] - a.0[0]).hypot(p[1] - a.0[1]) > 0.25 || cmds[i].mode == 4 {
                if t - a.1 > 25 * 6 {
                    println!(
                        "robot {i} in place {:.0}s at ({:.2},{:.2}) until t={:.0} modes {:?}",
                        (t - a.1) as f64 / 6.0,
                        a.0[0],
                        a.0[1],
                        t as f64 / 6.0,
                        &a.2[a.2.len().saturating_sub(40)..]
                    );
                }
                *a = (p, t, vec![]);
            } else {
                if t % 6 == 0 {
                    a.2.push(cmds[i].mode);
                }
            }
        }
    }
}
