//! Seeing a run in other tools and by body (issue 13): the `/scene` channel and the
//! schemas checked by the official Python MCAP reader and `jsonschema`, stable body ids,
//! the detection ring on the body detected, not on its slot's replacement, and the AAPD
//! repertoires recorded and shown when a robot is inspected.

use std::process::Command;

use crate::support::*;
use crate::viz::{
    chromium, close, console_lines, dump_dom, element_text, path_str, pixel, run_ok, screenshot, shutdown_run,
};
use swarm_viz::layout::Layout;
use swarm_viz::record::messages::StateMsg;
use swarm_viz::record::{self, Recording};
use swarm_viz::{palette, render, replay};

/// Of 16 points around `(x, y)` at `radius_px` (within 2 px), how many show the detection
/// red; `at` reads the picture's pixel at a pixel position.
fn red_ring_points(
    at: &dyn Fn(f64, f64) -> (u8, u8, u8),
    l: &Layout,
    (x, y): (f64, f64),
    radius_px: f64,
) -> usize {
    let (cx, cy) = l.to_px_f(x, y);
    (0..16)
        .filter(|k| {
            let a = *k as f64 * std::f64::consts::PI / 8.0;
            (-4..=4).any(|d| {
                let r = radius_px + d as f64 / 2.0;
                close(at(cx + r * a.cos(), cy + r * a.sin()), palette::DETECTION, 60)
            })
        })
        .count()
}

/// A frame of a T_R run where a robot detected outside the base is a hulk while its slot's
/// replacement is in the arena far from it, both within the detection's flag time: the
/// frame index, the hulk and the replacement.
fn shut_down_and_replaced(rec: &Recording) -> (usize, record::BodyMsg, record::BodyMsg) {
    let flag = (record::messages::DETECTION_FLAG_S / rec.arena.dt).round() as u64;
    for d in rec.detections.iter().filter(|d| !d.in_base) {
        for (i, f) in
            rec.frames.iter().enumerate().filter(|(_, f)| f.tick >= d.tick && f.tick < d.tick + flag)
        {
            let hulk = f.bodies.iter().find(|b| b.id == d.body);
            let new = f.bodies.iter().find(|b| b.slot == Some(d.robot) && b.id != d.body);
            let (Some(hulk), Some(new)) = (hulk, new) else { continue };
            // No other flagged body near either, so each ring is its own.
            let others = record::messages::recent_detections(&rec.detections, f.tick, rec.arena.dt)
                .filter(|o| o.body != d.body)
                .filter_map(|o| f.bodies.iter().find(|b| b.id == o.body))
                .all(|b| (b.x - hulk.x).hypot(b.y - hulk.y) > 0.6 && (b.x - new.x).hypot(b.y - new.y) > 0.6);
            if hulk.state == StateMsg::Hulk && (hulk.x - new.x).hypot(hulk.y - new.y) > 1.0 && others {
                return (i, hulk.clone(), new.clone());
            }
        }
    }
    panic!("the T_R run shut no robot down outside the base with its replacement in view");
}

#[test]
fn the_detection_ring_is_on_the_shut_down_body_not_on_its_replacement() {
    chromium();
    let dir = scratch("viz-ring");
    let (mcap, png, html) = (dir.join("run.mcap"), dir.join("frame.png"), dir.join("replay.html"));
    shutdown_run(&["--record", path_str(&mcap)]);
    let rec = record::read(&mcap).unwrap();
    let (i, hulk, new) = shut_down_and_replaced(&rec);
    let t = rec.frames[i].t;
    // the ring on the shut-down body, hardly a point of it on the replacement
    let assert_ringed = |what: &str, img: &image::RgbImage, l: &Layout| {
        let at = |x: f64, y: f64| pixel(img, (x, y));
        let ring = l.len(rec.arena.robot_radius) + 7.0;
        let on_hulk = red_ring_points(&at, l, (hulk.x, hulk.y), ring);
        let on_new = red_ring_points(&at, l, (new.x, new.y), ring);
        assert!(
            on_hulk >= 12,
            "{what} at {t} s: the shut-down body {} shows {on_hulk} of 16 ring points",
            hulk.id
        );
        assert!(
            on_new <= 2,
            "{what} at {t} s: the replacement {} (slot {:?}) is ringed ({on_new} of 16)",
            new.id,
            new.slot
        );
    };

    run_ok(&["render", path_str(&mcap), "--at", &t.to_string(), "--out", path_str(&png)]);
    let img = image::open(&png).unwrap().to_rgb8();
    assert_ringed("frame", &img, &render::layout(&rec));

    run_ok(&["replay", path_str(&mcap), "--html", path_str(&html)]);
    let l = replay::layout(&rec);
    let (w, h) = replay::canvas_size(&rec);
    let (img, stderr) = screenshot(&format!("file://{}#t={t}", html.display()), &dir, (w + 20, h + 300));
    assert!(console_lines(&stderr).is_empty(), "{stderr}");
    assert_ringed("replay", &img, &l);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_recording_is_foxglove_scene_and_validates_with_the_official_mcap_reader() {
    let dir = scratch("viz-foxglove");
    let mcap = dir.join("run.mcap");
    shutdown_run(&["--record", path_str(&mcap)]);
    let script = repo_root().join("tests/python/check_mcap.py");
    let o = Command::new("python3").arg(&script).arg(&mcap).output().expect("python3 runs");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !stderr.contains("ModuleNotFoundError"),
        "the Python `mcap` and `jsonschema` packages are missing (scripts/install-test-deps.sh installs them): {stderr}"
    );
    assert!(o.status.success(), "check_mcap.py: {stderr}");
    let counts: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rec = record::read(&mcap).unwrap();
    let scenes = counts["messages"]["/scene"].as_u64().unwrap();
    assert_eq!(scenes, rec.frames.len() as u64 / record::writer::SCENE_EVERY_TICKS);
    assert_eq!(counts["messages"]["/bodies"].as_u64().unwrap(), rec.frames.len() as u64);
    assert!(counts["scene_bodies_checked"].as_u64().unwrap() >= 8 * scenes);
    // Body ids are stable and never reused: one per first robot and per replacement.
    let mut ids: Vec<u32> = rec.frames.iter().flat_map(|f| f.bodies.iter().map(|b| b.id)).collect();
    ids.sort();
    ids.dedup();
    let replacements = rec.resolution.last().unwrap().counts.replacements;
    let n = ids.len() as u64;
    assert!(n > 8 && n <= 8 + replacements, "{n} ids for 8 robots and {replacements} replacements");
    for f in &rec.frames {
        let mut here: Vec<u32> = f.bodies.iter().map(|b| b.id).collect();
        here.sort();
        here.dedup();
        assert_eq!(here.len(), f.bodies.len(), "an id twice at tick {}", f.tick);
    }
    // A detection names the body its slot drove the tick before (one removed in the base
    // is gone from the detection's own frame).
    for d in &rec.detections {
        let f = &rec.frames[rec.frame_index_at(d.t) - 1];
        let b = f.bodies.iter().find(|b| b.id == d.body);
        assert_eq!(b.and_then(|b| b.slot), Some(d.robot), "detection of body {} at {} s", d.body, d.t);
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn an_aapd_recording_holds_every_robots_repertoires_and_the_replay_shows_them() {
    chromium();
    let dir = scratch("viz-detectors");
    let (mcap, html) = (dir.join("run.mcap"), dir.join("replay.html"));
    let args = ["run", "-q", "--transport", "inproc", "--robots", "5", "--duration", "120", "--seed", "3"];
    run_ok(
        &[&args[..], &["--detector", "aapd", "--degrade-all", "0.01:0.15", "--record", path_str(&mcap)]]
            .concat(),
    );
    let script = repo_root().join("tests/python/check_mcap.py");
    let o = Command::new("python3").arg(&script).arg(&mcap).output().expect("python3 runs");
    assert!(o.status.success(), "check_mcap.py: {}", String::from_utf8_lossy(&o.stderr));
    let rec = record::read(&mcap).unwrap();
    // once a simulated second, every robot, its body the one in its slot
    assert_eq!(rec.detectors.len() as u64, rec.frames.len() as u64 / record::writer::SCENE_EVERY_TICKS);
    for m in &rec.detectors {
        assert_eq!(m.robots.iter().map(|d| d.robot).collect::<Vec<_>>(), (0..5).collect::<Vec<_>>());
        let frame = &rec.frames[rec.frames.partition_point(|f| f.tick < m.tick)];
        for d in &m.robots {
            assert!(frame.bodies.iter().any(|b| b.id == d.body && b.slot == Some(d.robot)), "{d:?}");
        }
    }
    let last = rec.detectors.last().unwrap();
    assert!(last.robots.iter().any(|d| d.motor.members > 0 && d.sensor.members > 0), "{last:?}");
    // inspecting a robot shows its repertoires
    run_ok(&["replay", path_str(&mcap), "--out", path_str(&html)]);
    let t = 100.0;
    let frame = rec.frame_at(t);
    let b = frame.bodies.iter().find(|b| b.slot.is_some()).unwrap();
    let (cx, cy) = replay::layout(&rec).to_px_f(b.x, b.y);
    let (dom, stderr) = dump_dom(&format!("file://{}#t={t}&click={cx:.1},{cy:.1}", html.display()), &dir);
    assert!(console_lines(&stderr).is_empty(), "{stderr}");
    let shown = element_text(&dom, "inspect-text");
    assert!(
        shown.contains("X_M ") && shown.contains(" signatures, max x ") && shown.contains("X_S "),
        "{shown:?}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}
