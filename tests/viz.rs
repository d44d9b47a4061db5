//! Seeing a run (issue 6): recording to MCAP, rendering a frame, the HTML replay.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::support::*;
use swarm_viz::record::messages::StateMsg;
use swarm_viz::record::{self, FrameMsg, Recording};
use swarm_viz::{palette, render, replay};

/// A short degrading run with the ideal detector and reactive resolution (T_R), so that
/// robots are shut down outside the base and stay there as dark hulks.
const SHUTDOWN_RUN: &[&str] = &[
    "run",
    "-q",
    "--robots",
    "8",
    "--arena",
    "constrained",
    "--duration",
    "60",
    "--degrade-all",
    "0.1:0.3",
    "--detector",
    "ideal",
    "--d0",
    "0.9",
    "--resolution",
    "reactive",
    "--seed",
    "1",
];

pub(crate) fn path_str(p: &Path) -> &str {
    p.to_str().expect("utf-8 temp path")
}

pub(crate) fn run_ok(args: &[&str]) {
    let o = swarm(args);
    assert!(o.status.success(), "swarm {args:?}: {}", String::from_utf8_lossy(&o.stderr));
}

/// Runs `SHUTDOWN_RUN` with `extra` arguments.
pub(crate) fn shutdown_run(extra: &[&str]) {
    let mut args = SHUTDOWN_RUN.to_vec();
    args.extend_from_slice(extra);
    run_ok(&args);
}

pub(crate) fn pixel(img: &image::RgbImage, (x, y): (f64, f64)) -> (u8, u8, u8) {
    let p = img.get_pixel(x.round() as u32, y.round() as u32);
    (p[0], p[1], p[2])
}

pub(crate) fn close(a: (u8, u8, u8), b: (u8, u8, u8), tolerance: i32) -> bool {
    let d = |x: u8, y: u8| (x as i32 - y as i32).abs();
    d(a.0, b.0) <= tolerance && d(a.1, b.1) <= tolerance && d(a.2, b.2) <= tolerance
}

/// A point of the base at least `clear` m from every body of `frame`.
pub(crate) fn free_base_point(rec: &Recording, frame: &FrameMsg, clear: f64) -> (f64, f64) {
    let [x0, y0, x1, y1] = rec.arena.base;
    let y = (y0 + y1) / 2.0;
    (1..100)
        .map(|i| (x0 + (x1 - x0) * i as f64 / 100.0, y))
        .find(|&(x, y)| frame.bodies.iter().all(|b| (b.x - x).hypot(b.y - y) > clear))
        .expect("a free spot in the base")
}

#[test]
fn recording_leaves_the_results_unchanged_and_holds_every_tick() {
    let dir = scratch("viz-record");
    let (plain, recorded, mcap) = (dir.join("plain.json"), dir.join("recorded.json"), dir.join("run.mcap"));
    shutdown_run(&["--out", path_str(&plain)]);
    shutdown_run(&["--out", path_str(&recorded), "--record", path_str(&mcap)]);
    // The plain run goes over ipc (the default) and a recorded one in-process: without the
    // ipc-only communication section the two results must be the same bytes.
    let recorded_text = std::fs::read_to_string(&recorded).unwrap();
    assert_eq!(read_report(&plain).results, read_report(&recorded).results, "recording changed the results");
    let a = read_report(&plain).results.to_json();
    // the file opens with its provenance (swarm_version, git_commit), then the results
    let results_text: String = recorded_text
        .lines()
        .enumerate()
        .filter(|(i, _)| !(1..=2).contains(i))
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    assert_eq!(a, results_text, "an in-process report is its results' JSON, byte for byte");
    // The recording is as deterministic as the trial: byte for byte.
    let again = dir.join("again.mcap");
    shutdown_run(&["--record", path_str(&again)]);
    assert!(
        std::fs::read(&mcap).unwrap() == std::fs::read(&again).unwrap(),
        "two recordings of one trial differ"
    );

    let results: serde_json::Value = serde_json::from_str(&a).unwrap();
    let rec = record::read(&mcap).expect("the recording reads back");
    assert_eq!(rec.frames.len() as u64, results["ticks"].as_u64().unwrap());
    assert_eq!(rec.frames[0].tick, 1);
    assert_eq!(rec.frames.last().unwrap().t, 60.0);
    let detections = results["detections"].as_array().unwrap();
    assert!(!detections.is_empty(), "the scene should have detections");
    assert_eq!(rec.detections.len(), detections.len());
    for (d, j) in rec.detections.iter().zip(detections) {
        assert_eq!(d.tick, j["tick"].as_u64().unwrap());
        assert_eq!(d.robot as u64, j["robot"].as_u64().unwrap());
        assert_eq!(d.kind, j["kind"].as_str().unwrap());
    }
    let last = rec.resolution.last().expect("resolution events");
    assert_eq!(last.counts.shutdowns, results["resolution"]["shutdowns"].as_u64().unwrap());
    assert_eq!(last.counts.replacements, results["resolution"]["replacements"].as_u64().unwrap());
    // Every tick holds every slot's robot (a hulk has none).
    for f in &rec.frames {
        let mut slots: Vec<u32> = f.bodies.iter().filter_map(|b| b.slot).collect();
        slots.sort();
        slots.dedup();
        assert!(slots.len() <= 8);
        for b in &f.bodies {
            assert_eq!(b.slot.is_none(), b.state == StateMsg::Hulk);
            assert!(b.mode.is_some() || b.slot.is_none());
        }
    }

    // Standard viewers need JSON-schema schemas, JSON messages, compressed chunks.
    let bytes = std::fs::read(&mcap).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary section");
    let mut topics: Vec<&str> = summary.channels.values().map(|c| c.topic.as_str()).collect();
    topics.sort();
    assert_eq!(topics, ["/arena", "/bodies", "/detections", "/detectors", "/resolution", "/scene"]);
    for c in summary.channels.values() {
        assert_eq!(c.message_encoding, "json");
        let schema = c.schema.as_ref().expect("a schema");
        assert_eq!(schema.encoding, "jsonschema");
        let s: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
        assert_eq!(s["type"], "object");
    }
    assert!(!summary.chunk_indexes.is_empty());
    assert!(summary.chunk_indexes.iter().all(|c| c.compression == "zstd"));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_rendered_frame_shows_nests_base_walls_and_a_dark_shut_down_robot() {
    let dir = scratch("viz-render");
    let mcap = dir.join("run.mcap");
    shutdown_run(&["--record", path_str(&mcap)]);
    let rec = record::read(&mcap).unwrap();
    let frame = rec.frames.last().unwrap();
    let hulks: Vec<_> = frame.bodies.iter().filter(|b| b.state == StateMsg::Hulk).collect();
    assert!(!hulks.is_empty(), "the scene should leave a shut-down robot outside the base");

    let png = dir.join("frame.png");
    run_ok(&["render", path_str(&mcap), "--at", "60", "--out", path_str(&png)]);
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), render::frame_size(&rec));
    let l = render::layout(&rec);
    let at = |x: f64, y: f64| pixel(&img, l.to_px_f(x, y));
    for h in &hulks {
        assert_eq!(at(h.x, h.y), palette::HULK, "shut-down robot at ({}, {})", h.x, h.y);
    }
    for b in frame.bodies.iter().filter(|b| b.state == StateMsg::Active) {
        assert_eq!(at(b.x, b.y), palette::HEALTHY, "robot {:?} at ({}, {})", b.slot, b.x, b.y);
    }
    let r = rec.arena.robot_radius;
    let free_nest = rec
        .arena
        .nests
        .iter()
        .find(|n| frame.bodies.iter().all(|b| (b.x - n.x).hypot(b.y - n.y) > 2.0 * r))
        .expect("a nest with no robot on its centre");
    assert_eq!(at(free_nest.x, free_nest.y), palette::NEST);
    let (bx, by) = free_base_point(&rec, frame, 3.0 * r);
    assert_eq!(at(bx, by), palette::BASE);
    let block = rec.arena.blocks[0];
    assert_eq!(at((block[0] + block[2]) / 2.0, (block[1] + block[3]) / 2.0), palette::WALL);
    // Above the arena, the title; right of it, the legend: both have black text.
    let dark = |x0: u32, y0: u32, x1: u32, y1: u32| {
        (x0..x1).flat_map(|x| (y0..y1).map(move |y| (x, y))).any(|(x, y)| img.get_pixel(x, y).0 == [0, 0, 0])
    };
    assert!(dark(0, 0, img.width() / 2, render::MARGIN as u32 + 30), "no title");
    assert!(dark(img.width() - render::LEGEND_W, 60, img.width(), 400), "no legend");

    // The same frame as SVG, with --ranges and --trails.
    let svg = dir.join("frame.svg");
    run_ok(&["render", path_str(&mcap), "--at", "60", "--out", path_str(&svg), "--ranges", "--trails", "10"]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg"), "{}", &text[..80.min(text.len())]);
    // Text as text elements (selectable), not thousands of pixel squares.
    assert!(text.contains("<text") && text.contains("DETECTIONS SO FAR"), "no <text> elements");
    assert!(text.contains("1 M\n</text>"), "no scale bar label");
    let rects = text.matches("<rect").count();
    assert!(rects < 200, "{rects} rectangles: text drawn as pixels?");
    assert!(text.contains(&palette::hex(palette::HULK).to_uppercase()));
    assert!(text.contains(&palette::hex(palette::TRAIL).to_uppercase()));

    let o = swarm(&["render", path_str(&mcap), "--at", "1", "--out", path_str(&dir.join("frame.gif"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains(".png or .svg"));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn truncated_or_corrupt_recordings_give_a_clear_error_not_a_panic() {
    let dir = scratch("viz-corrupt");
    let mcap = dir.join("run.mcap");
    run_ok(&["run", "-q", "--robots", "3", "--duration", "20", "--record", path_str(&mcap)]);
    let bytes = std::fs::read(&mcap).unwrap();
    assert!(record::read_bytes(&bytes).is_ok());
    // Every cut loses the footer at least: an error, never a panic.
    for k in (0..bytes.len()).step_by((bytes.len() / 97).max(1)) {
        assert!(record::read_bytes(&bytes[..k]).is_err(), "cut at {k} of {} read as complete", bytes.len());
    }
    // Flip bytes in the middle of the first chunk's compressed records.
    let mut flipped = bytes.clone();
    let chunk = &mcap::Summary::read(&bytes).unwrap().unwrap().chunk_indexes[0];
    let mid = (chunk.chunk_start_offset + chunk.chunk_length / 2) as usize;
    for b in &mut flipped[mid..mid + 16] {
        *b ^= 0x5a;
    }
    let cases: [(&str, Vec<u8>); 4] = [
        ("truncated.mcap", bytes[..bytes.len() * 2 / 3].to_vec()),
        ("flipped.mcap", flipped),
        ("empty.mcap", Vec::new()),
        ("text.mcap", b"this is not an MCAP file at all\n".to_vec()),
    ];
    for (name, data) in cases {
        let p = dir.join(name);
        std::fs::write(&p, data).unwrap();
        for args in [
            vec!["render", path_str(&p), "--at", "1", "--out", path_str(&dir.join("f.png"))],
            vec!["replay", path_str(&p), "--html", path_str(&dir.join("r.html"))],
        ] {
            let o = swarm(&args);
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{name} {args:?}: {stderr}");
            assert!(stderr.contains("invalid recording") && stderr.contains(name), "{name}: {stderr}");
            assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        }
    }
    let o = swarm(&["replay", path_str(&dir.join("missing.mcap")), "--html", path_str(&dir.join("r.html"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read"));
    std::fs::remove_dir_all(dir).unwrap();
}

/// The Chromium binary: `$CHROMIUM`, else `chromium` on the PATH. Absent, the test fails
/// (CI installs it: .ci/run).
pub(crate) fn chromium() -> PathBuf {
    let name = std::env::var("CHROMIUM").unwrap_or_else(|_| "chromium".into());
    let found = std::env::var_os("PATH")
        .into_iter()
        .flat_map(|p| std::env::split_paths(&p).collect::<Vec<_>>())
        .map(|d| d.join(&name))
        .find(|p| p.is_file())
        .or_else(|| Some(PathBuf::from(&name)).filter(|p| p.is_absolute() && p.is_file()));
    found.unwrap_or_else(|| {
        panic!("headless Chromium (`{name}`) is not installed: this test needs it; `apt-get install -y chromium` (.ci/run does), or set CHROMIUM to its path")
    })
}

/// Runs headless Chromium on `url` with `extra` flags and a fresh profile in `dir`;
/// returns its stdout and stderr.
fn headless(url: &str, dir: &Path, extra: &[String]) -> (String, String) {
    let profile = dir.join(format!("chromium-profile-{}", extra.len()));
    let _ = std::fs::remove_dir_all(&profile);
    let mut child = Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--force-color-profile=srgb",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=3000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("chromium starts");
    // Read both pipes while waiting, so a chatty Chromium never blocks on a full pipe.
    let mut out_pipe = child.stdout.take().unwrap();
    let mut err_pipe = child.stderr.take().unwrap();
    let out_reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut out_pipe, &mut s).ok();
        s
    });
    let err_reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut err_pipe, &mut s).ok();
        s
    });
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("chromium took over 120 s on {url}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    (out_reader.join().unwrap(), err_reader.join().unwrap())
}

/// The console lines Chromium logged (the replay page logs none).
pub(crate) fn console_lines(stderr: &str) -> Vec<&str> {
    stderr.lines().filter(|l| l.contains(":CONSOLE")).collect()
}

/// Screenshots `url` in headless Chromium; returns the image and Chromium's stderr.
pub(crate) fn screenshot(url: &str, dir: &Path, size: (u32, u32)) -> (image::RgbImage, String) {
    let shot = dir.join("shot.png");
    let extra = [format!("--screenshot={}", shot.display()), format!("--window-size={},{}", size.0, size.1)];
    let (_, stderr) = headless(url, dir, &extra);
    let img = image::open(&shot).unwrap_or_else(|e| panic!("no screenshot ({e}); chromium said: {stderr}"));
    (img.to_rgb8(), stderr)
}

/// The page's DOM after its script ran, and Chromium's stderr.
pub(crate) fn dump_dom(url: &str, dir: &Path) -> (String, String) {
    headless(url, dir, &["--dump-dom".to_string()])
}

/// The text of the element with id `id` in a dumped DOM.
pub(crate) fn element_text<'a>(dom: &'a str, id: &str) -> &'a str {
    let at = dom.find(&format!("id=\"{id}\"")).unwrap_or_else(|| panic!("no #{id} in the page"));
    let open = at + dom[at..].find('>').unwrap() + 1;
    let close = open + dom[open..].find('<').unwrap();
    &dom[open..close]
}

#[test]
fn the_html_replay_seeks_and_shows_robots_where_the_recording_puts_them() {
    chromium(); // fail first, and clearly, without it
    let dir = scratch("viz-replay");
    let (mcap, html) = (dir.join("run.mcap"), dir.join("replay.html"));
    shutdown_run(&["--record", path_str(&mcap)]);
    run_ok(&["replay", path_str(&mcap), "--html", path_str(&html)]);
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(!page.contains("http://") && !page.contains("https://"), "the page must not reach the network");
    assert!(!page.contains("<script src") && !page.contains("<link"), "the page must be self-contained");

    let rec = record::read(&mcap).unwrap();
    let seconds = 45.0;
    let frame = rec.frame_at(seconds);
    let url = format!("file://{}#t={seconds}", html.display());
    let l = replay::layout(&rec);
    let (canvas_w, canvas_h) = replay::canvas_size(&rec);
    let (img, stderr) = screenshot(&url, &dir, (canvas_w + 20, canvas_h + 140));
    // The page logs nothing: any console line (an uncaught error above all) is a failure.
    let console = console_lines(&stderr);
    assert!(console.is_empty(), "console output: {console:#?}");
    let (dom, stderr) = dump_dom(&url, &dir);
    assert!(console_lines(&stderr).is_empty(), "{stderr}");
    assert_eq!(element_text(&dom, "time"), "45.0 s");
    assert_eq!(element_text(&dom, "play"), "play", "a seek from the address stays paused");
    assert!(element_text(&dom, "log").contains("fault detected"), "detections so far are listed");
    let (w, h) = img.dimensions();
    assert_ne!(pixel(&img, ((w - 3) as f64, (h - 3) as f64)), (255, 0, 255), "the page script failed");

    assert_robots_drawn_where_recorded(&rec, frame, &|x, y| pixel(&img, l.to_px_f(x, y)));

    // A click on a robot inspects it: its id, slot, mode; its coefficient plot.
    let b = frame.bodies.iter().find(|b| b.slot.is_some()).unwrap();
    let (cx, cy) = l.to_px_f(b.x, b.y);
    let (dom, stderr) =
        dump_dom(&format!("file://{}#t={seconds}&click={cx:.1},{cy:.1}", html.display()), &dir);
    assert!(console_lines(&stderr).is_empty(), "{stderr}");
    let shown = element_text(&dom, "inspect-text");
    let want = format!("body {}  slot {}  ", b.id, b.slot.unwrap());
    assert!(shown.starts_with(&want), "inspecting ({cx}, {cy}): {shown:?}, want {want:?}...");
    let mode = swarm_protocol::ControllerMode::from_u32(b.mode.unwrap()).unwrap();
    assert!(shown.contains(&format!("mode {mode:?}")) && shown.contains("d_S "), "{shown:?}");
    // A click on the empty floor selects nothing.
    let (fx, fy) = free_base_point(&rec, frame, 5.0 * rec.arena.robot_radius);
    let (fx, fy) = l.to_px_f(fx, fy);
    let (dom, _) = dump_dom(&format!("file://{}#t={seconds}&click={fx:.1},{fy:.1}", html.display()), &dir);
    assert_eq!(element_text(&dom, "inspect-text"), "no robot there");

    // `&play` starts playing from the seek: simulated time moves on.
    let (dom, stderr) = dump_dom(&format!("file://{}#t=10&speed=5&play", html.display()), &dir);
    assert!(console_lines(&stderr).is_empty(), "{stderr}");
    assert_eq!(element_text(&dom, "play"), "pause");
    let shown: f64 = element_text(&dom, "time").trim_end_matches(" s").parse().unwrap();
    // 3 s of virtual time at 5x: about 15 simulated seconds on.
    assert!((20.0..30.0).contains(&shown), "the replay did not play at 5x: it shows {shown} s");
    std::fs::remove_dir_all(dir).unwrap();
}

/// Each robot of `frame` shows its state's colour where the recording puts it, the
/// places robots left since the start show floor or base (the page did seek), and a free
/// nest shows its colour; `at` reads the screenshot's pixel at an arena point.
fn assert_robots_drawn_where_recorded(
    rec: &Recording,
    frame: &FrameMsg,
    at: &dyn Fn(f64, f64) -> (u8, u8, u8),
) {
    let mut hulks = 0;
    for b in &frame.bodies {
        let want = match b.state {
            StateMsg::Active => palette::HEALTHY,
            StateMsg::Immobile => palette::IMMOBILE,
            StateMsg::Hulk => palette::HULK,
        };
        hulks += usize::from(b.state == StateMsg::Hulk);
        let got = at(b.x, b.y);
        assert!(
            close(got, want, 6),
            "robot {:?} ({:?}) at ({}, {}): {got:?}, want {want:?}",
            b.slot,
            b.state,
            b.x,
            b.y
        );
    }
    assert!(hulks > 0, "the scene should show a shut-down robot");
    // Where robots stood at the start, and stand no more, is floor or base: the page did
    // seek.
    let r = rec.arena.robot_radius;
    let first = &rec.frames[0];
    let mut vacated = 0;
    for b in &first.bodies {
        if frame.bodies.iter().all(|c| (c.x - b.x).hypot(c.y - b.y) > 3.0 * r) {
            let got = at(b.x, b.y);
            assert!(
                [palette::BASE, palette::FLOOR, palette::TRAIL].iter().any(|c| close(got, *c, 40)),
                "({}, {}) still shows {got:?}",
                b.x,
                b.y
            );
            vacated += 1;
        }
    }
    assert!(vacated > 0, "nobody left the start: pick a later time");
    let nest = rec
        .arena
        .nests
        .iter()
        .find(|n| frame.bodies.iter().all(|b| (b.x - n.x).hypot(b.y - n.y) > 2.0 * r))
        .unwrap();
    let got = at(nest.x, nest.y);
    assert!(close(got, palette::NEST, 6) || close(got, palette::TRAIL, 40), "nest centre: {got:?}");
}

#[test]
fn a_900_s_recording_of_20_robots_stays_small() {
    let dir = scratch("viz-size");
    let mcap = dir.join("n20.mcap");
    run_ok(&["run", "-q", "--robots", "20", "--duration", "900", "--record", path_str(&mcap)]);
    let mb = std::fs::metadata(&mcap).unwrap().len() as f64 / 1e6;
    let per_robot_hour = mb / (20.0 * 900.0 / 3600.0);
    // README: 0.48 MB per robot-hour; a regression past 1 MB fails.
    assert!(per_robot_hour < 1.0, "{mb:.2} MB, {per_robot_hour:.2} MB per robot-hour");
    std::fs::remove_dir_all(dir).unwrap();
}
