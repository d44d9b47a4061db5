//! Peer-board benchmark: what opening and reading a board costs an agent, in one process
//! (the segments are real POSIX shared memory; the other processes' cache misses are not
//! in it).
//!
//! `cargo bench -p swarm-orchestrator --bench board` prints a Markdown table: the median
//! (and fastest) of several rounds of each operation, per operation. Set
//! `SWARM_BENCH_RUNS` to change the number of rounds (default 9).

use std::time::Instant;

use swarm_orchestrator::ipc::board_beacon::BeaconHead;
use swarm_orchestrator::ipc::board_segment::Segment;
use swarm_protocol::{Beacon, BehaviouralWindow, SensedLink};

/// Boards per round: an agent under global exchange at N = 200 reads 199.
const BOARDS: u32 = 200;

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` runs each bench once, quickly.
    let quick = !std::env::args().any(|a| a == "--bench");
    let runs: usize = if quick {
        1
    } else {
        std::env::var("SWARM_BENCH_RUNS").ok().and_then(|v| v.parse().ok()).unwrap_or(9)
    };
    let prefix = format!("sw_bench{}_", std::process::id());
    let boards: Vec<Segment> = (0..BOARDS).map(|r| Segment::create(&prefix, r, true).unwrap()).collect();
    let writers: Vec<Segment> = (0..BOARDS).map(|r| Segment::open(&prefix, r, true, true).unwrap()).collect();
    for (r, w) in writers.iter().enumerate() {
        w.store_head(0, &BeaconHead::empty(2, r as u32));
        w.store_window(0, &BehaviouralWindow::empty(2, r as u32));
    }
    println!("| operation | median (us) | fastest (us) |");
    println!("|---|---:|---:|");
    let per_op = |label: &str, f: &mut dyn FnMut()| {
        let mut times: Vec<f64> = (0..runs)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64() * 1e6 / f64::from(BOARDS)
            })
            .collect();
        times.sort_by(f64::total_cmp);
        println!("| {label} | {:.3} | {:.3} |", times[times.len() / 2], times[0]);
    };
    per_op("open a board read-only and close it", &mut || {
        for r in 0..BOARDS {
            std::hint::black_box(Segment::open(&prefix, r, true, false).unwrap());
        }
    });
    let readers: Vec<Segment> =
        (0..BOARDS).map(|r| Segment::open(&prefix, r, true, false).unwrap()).collect();
    per_op("read a beacon head (one board, one cache line)", &mut || {
        for b in &readers {
            std::hint::black_box(b.heads()[0].load());
        }
    });
    // a beacon of 16 links, the link to the reader last
    let mut beacon = Beacon::empty(2, 0);
    beacon.link_count = 16;
    for (i, l) in beacon.links[..16].iter_mut().enumerate() {
        *l = SensedLink { id: 100 + i as u32, _pad: 0, distance: 1.0 };
    }
    for w in &writers {
        w.store_links(0, beacon.links());
    }
    per_op("find the link to me among 16 links", &mut || {
        for b in &readers {
            std::hint::black_box(b.links()[0].load_first(16, |l| l.id == 115));
        }
    });
    let mut window = BehaviouralWindow::empty(0, 0);
    per_op("read a window in place (9.6 kB)", &mut || {
        for b in &readers {
            assert!(b.windows()[0].load_into(&mut window));
            std::hint::black_box(&window);
        }
    });
    let head = BeaconHead::empty(4, 0);
    per_op("write a beacon head", &mut || {
        for w in &writers {
            w.store_head(0, std::hint::black_box(&head));
        }
    });
    drop((readers, writers, boards));
}
