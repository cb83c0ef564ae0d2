//! Replays of any game (`ctf play --replay`), their viewer page, GIF and stills; old files still
//! render, bad ones are refused before anything is written; and the viewer opened in headless
//! Chromium shows the replay's poses at the frame asked for.

mod common;

use common::{ctf, run_ok as ok, tmp_file as tmp};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn read(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// `ctf play` 5 games in world 07, kb against random:3, recording `games`.
fn play_recording(path: &Path, games: &str, extra: &[&str]) -> Value {
    let mut args = vec!["play", "--world", "07", "--red", "kb", "--green", "random:3", "--games", "5", "--seed", "4"];
    args.extend(["--backend", "cpu", "--json", "--replay", s(path), "--replay-games", games]);
    args.extend(extra);
    serde_json::from_str(&ok(&args)).unwrap()
}

#[test]
fn replays_record_the_games_asked_for_as_they_were_played() {
    let path = tmp("some.json");
    let played = play_recording(&path, "1,4", &["--replay-readings"]);
    let r = read(&path);
    assert_eq!((r["format"].as_str(), r["version"].as_u64()), (Some("ctf-evo replay"), Some(2)));
    let games = r["games"].as_array().unwrap();
    assert_eq!(games.len(), 2);
    for (g, want) in games.iter().zip([1usize, 4]) {
        let res = &played["results"][want];
        assert_eq!(g["game"], want);
        assert_eq!(g["outcome"], res["outcome"], "game {want}: the replayed game is the played one");
        assert_eq!(g["capture_step"], res["capture_step"]);
        let steps = res["steps"].as_u64().unwrap() as usize;
        assert_eq!(g["poses"].as_array().unwrap().len(), steps + 1);
        let commands = g["commands"].as_array().unwrap();
        assert_eq!(commands.len(), steps);
        assert!(commands.iter().all(|c| c.as_array().unwrap().len() == 6));
        let readings = g["readings"].as_array().unwrap();
        assert_eq!(readings.len(), steps);
        assert_eq!(readings[0][0].as_array().unwrap().len(), 150);
        // the green team is a network and senses; its commands stay in [-1, 1]
        assert!(readings[0][3].as_array().unwrap().iter().any(|v| v.as_u64().unwrap() > 0));
        let wheels = commands.iter().flat_map(|c| c.as_array().unwrap()).flat_map(|r| r.as_array().unwrap());
        assert!(wheels.map(|w| w.as_f64().unwrap()).all(|w| w.abs() <= 1.0));
    }
    assert_eq!(r["sector_offsets"].as_array().unwrap().len(), 30);
    // all games, without readings; a game number past the last is refused before anything is written
    let all = tmp("all.json");
    play_recording(&all, "all", &[]);
    let r = read(&all);
    assert_eq!(r["games"].as_array().unwrap().len(), 5);
    assert!(r["games"][0].get("readings").is_none());
    let none = tmp("none.json");
    let out = ctf(&["play", "--world", "07", "--games", "3", "--replay", s(&none), "--replay-games", "0,3"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("replay game 3: there are only 3 games"), "{err}");
    assert!(!none.exists());
}

#[test]
fn an_8v8_thousand_step_game_fits_in_2_mb_and_its_gif_in_5() {
    let cfg = tmp("k8.toml");
    std::fs::write(&cfg, "[game]\nteam_size = 8\n").unwrap();
    let path = tmp("k8.json");
    // two random networks in the maze rarely capture: a full 1000 steps
    ok(&["play", "--config", s(&cfg), "--world", "07", "--red", "random:1", "--green", "random:2"]
        .into_iter()
        .chain(["--games", "1", "--seed", "1", "--backend", "cpu", "--replay", s(&path)])
        .collect::<Vec<_>>());
    let r = read(&path);
    assert_eq!(r["games"][0]["poses"].as_array().unwrap().len(), 1001);
    let size = std::fs::metadata(&path).unwrap().len();
    assert!(size < 2_000_000, "{size} bytes");
    let gif = tmp("k8.gif");
    ok(&["render", s(&path), "-o", s(&gif)]);
    let bytes = std::fs::read(&gif).unwrap();
    assert!(bytes.len() < 5_000_000, "{} bytes", bytes.len());
    // every 5th of 1001 frames (0, 5, …, 1000): 201 frames of 24 × 18 units at 12 pixels, plus the bar
    let (frames, w, h) = gif_frames(&bytes);
    assert_eq!((frames, w, h), (201, 24 * 12, 18 * 12 + 4));
    let gif2 = tmp("k8-2.gif");
    ok(&["render", s(&path), "-o", s(&gif2), "--every", "30", "--scale", "6"]);
    assert_eq!(gif_frames(&std::fs::read(&gif2).unwrap()), (35, 24 * 6, 18 * 6 + 4), "0, 30, …, 990: 34, and the last");
}

fn gif_frames(bytes: &[u8]) -> (usize, u16, u16) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = opts.read_info(bytes).unwrap();
    let (w, h) = (d.width(), d.height());
    let mut n = 0;
    while let Some(f) = d.read_next_frame().unwrap() {
        assert_eq!((f.width, f.height), (w, h));
        n += 1;
    }
    (n, w, h)
}

#[test]
fn version_1_replays_still_render_and_bad_replays_are_refused_before_writing() {
    let path = tmp("v2.json");
    play_recording(&path, "0", &[]);
    let v2 = read(&path);
    let g = &v2["games"][0];
    let v1 = serde_json::json!({
        "format": "ctf-evo replay", "version": 1, "world_name": v2["world_name"], "world": v2["world"],
        "team_size": v2["team_size"], "robot_radius": v2["robot_radius"], "goal_radius": v2["goal_radius"],
        "capture_radius": v2["capture_radius"], "goals": g["goals"], "red": g["red"], "green": g["green"],
        "outcome": g["outcome"], "capture_step": g["capture_step"], "frames": g["poses"],
    });
    let old = tmp("v1.json");
    std::fs::write(&old, v1.to_string()).unwrap();
    for ext in ["svg", "png", "html", "gif"] {
        ok(&["render", s(&old), "-o", s(&tmp(&format!("v1.{ext}")))]);
    }
    // the same paths from either version
    let (a, b) = (tmp("a.svg"), tmp("b.svg"));
    ok(&["render", s(&old), "-o", s(&a)]);
    ok(&["render", s(&path), "-o", s(&b)]);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let text = std::fs::read_to_string(&path).unwrap();
    let bad = |name: &str, v: &Value| {
        let p = tmp(name);
        std::fs::write(&p, v.to_string()).unwrap();
        p
    };
    let mut cases: Vec<(PathBuf, &str)> = vec![];
    let cut = tmp("cut.json");
    std::fs::write(&cut, &text[..text.len() / 2]).unwrap();
    cases.push((cut, "not a replay file"));
    let mut v = v2.clone();
    v["version"] = 3.into();
    cases.push((bad("v3.json", &v), "version 3 is not a replay version"));
    let mut v = v2.clone();
    v["games"][0]["commands"].as_array_mut().unwrap().pop();
    cases.push((bad("short.json", &v), "commands must hold"));
    let mut v = v2.clone();
    v["games"][0]["poses"][3].as_array_mut().unwrap().pop();
    cases.push((bad("frame.json", &v), "every frame must hold 6 robots"));
    let mut v = v2.clone();
    v["games"][0]["commands"][0][0][1] = 1.5.into();
    cases.push((bad("cmd.json", &v), "outside [-1, 1]"));
    let mut v = v2.clone();
    v["games"] = serde_json::json!([]);
    cases.push((bad("empty.json", &v), "no games"));
    let out_path = tmp("never.html");
    for (p, what) in &cases {
        for out in [&out_path, &tmp("never.gif")] {
            let o = ctf(&["render", s(p), "-o", s(out)]);
            let err = String::from_utf8_lossy(&o.stderr);
            let name = p.file_name().unwrap().to_str().unwrap();
            assert!(!o.status.success() && err.contains(name) && err.contains(what), "{name}: {err}");
            assert!(!out.exists(), "nothing written for {name}");
        }
    }
    let o = ctf(&["render", s(&path), "-o", s(&out_path), "--game", "1"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("holds 1 game"));
    let o = ctf(&["render", s(&path), "-o", s(&tmp("x.gif")), "--scale", "100"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("scale 100"));
}

/// Headless Chromium (`chromium` or `chromium-browser` on PATH), if installed; else a SKIPPING notice
/// past the harness's capture, as the GPU tests give (`CTF_REQUIRE_BROWSER=1`: a missing browser fails
/// the test).
fn chromium() -> Option<std::path::PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let found = std::env::split_paths(&path)
        .flat_map(|d| ["chromium", "chromium-browser"].map(|n| d.join(n)))
        .find(|p| p.is_file());
    if found.is_some() {
        return found;
    }
    assert!(
        std::env::var("CTF_REQUIRE_BROWSER").as_deref() != Ok("1"),
        "CTF_REQUIRE_BROWSER=1 but no chromium on PATH"
    );
    common::skip_notice("SKIPPING the browser test: no chromium on PATH (apt-get install chromium)");
    None
}

fn browse(exe: &Path, url: &str, what: &[&str]) -> Output {
    let profile = tmp(&format!("profile-{}", what.len()));
    // as root Chromium needs --no-sandbox; the closed network needs the background fetches off
    Command::new(exe)
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run"])
        .args(["--disable-background-networking", "--disable-component-update", "--disable-sync"])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(["--enable-logging=stderr", "--v=0", "--window-size=900,700"])
        .args(what)
        .arg(url)
        .output()
        .unwrap()
}

#[test]
fn the_viewer_shows_the_replays_poses_in_a_headless_browser() {
    let Some(exe) = chromium() else { return };
    let path = tmp("view.json");
    play_recording(&path, "0,2", &["--replay-readings"]);
    let r = read(&path);
    let html = tmp("view.html");
    ok(&["render", s(&path), "-o", s(&html)]);
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(!page.contains("http://") && !page.contains("https://") && !page.contains(" src="), "self-contained");
    for (game, frame) in [(0usize, 0usize), (1, 37), (1, 100000)] {
        let url = format!("file://{}#game={game}&frame={frame}&robot=3", html.display());
        let out = browse(&exe, &url, &["--dump-dom"]);
        let dom = String::from_utf8_lossy(&out.stdout);
        let log = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{log}");
        assert!(!log.contains("Uncaught") && !log.contains(":CONSOLE"), "the page wrote to the console: {log}");
        let state = dom.split("<pre id=\"state\" hidden=\"\">").nth(1).and_then(|t| t.split("</pre>").next());
        let state: Value = serde_json::from_str(state.expect("the page wrote its state")).unwrap();
        let g = &r["games"][game];
        let last = g["poses"].as_array().unwrap().len() - 1;
        let f = frame.min(last);
        assert_eq!(state["frame"], f, "frame {frame} of game {game} (scrubbing past the end stops at the last)");
        assert_eq!(state["number"], g["game"]);
        assert_eq!(state["poses"], g["poses"][f], "the robots drawn are the replay's at that frame");
        let outcome = state["outcome"].as_str().unwrap();
        match g["outcome"].as_str().unwrap() {
            "draw" => assert!(outcome.starts_with("draw"), "{outcome}"),
            team => assert_eq!(outcome, format!("{team} wins: capture at step {}", g["capture_step"])),
        }
        // the per-robot table: what each robot did up to this frame, recomputed here from the replay
        let poses = g["poses"].as_array().unwrap();
        let (goals, k) = (&g["goals"], r["team_size"].as_u64().unwrap() as usize);
        let at = |f: usize, i: usize, c: usize| poses[f][i][c].as_f64().unwrap();
        let robots = state["robots"].as_array().unwrap();
        assert_eq!(robots.len(), 2 * k);
        for (i, shown) in robots.iter().enumerate() {
            let t = i / k;
            let goal = |t: usize| (goals[t][0].as_f64().unwrap(), goals[t][1].as_f64().unwrap());
            let (mut near, mut half, mut path, mut sight) = (0, 0, 0.0, None);
            for fr in 1..=f {
                let (x, y) = (at(fr, i, 0), at(fr, i, 1));
                let own = (x - goal(t).0).hypot(y - goal(t).1);
                near += (own < 3.0) as u64;
                half += ((x - goal(1 - t).0).hypot(y - goal(1 - t).1) < own) as u64;
                path += (x - at(fr - 1, i, 0)).hypot(y - at(fr - 1, i, 1));
                let seen = g["readings"][fr - 1][i].as_array().unwrap()[120..150].iter().any(|v| v.as_u64() > Some(0));
                if sight.is_none() && seen {
                    sight = Some(fr as u64);
                }
            }
            assert_eq!((shown["near"].as_u64(), shown["opponent_half"].as_u64()), (Some(near), Some(half)), "{shown}");
            assert!((shown["path"].as_f64().unwrap() - path).abs() < 1e-3, "{shown} {path}");
            assert_eq!(shown["first_sight"].as_u64(), sight, "{shown}");
            assert!(shown["rank"].as_u64().unwrap() < k as u64);
        }
        let errors = dom.split("<div id=\"errors\">").nth(1).unwrap().split("</div>").next().unwrap();
        assert_eq!(errors, "", "the page reported errors");
    }
    let shot = tmp("view.png");
    let url = format!("file://{}#game=1&frame=120&robot=0", html.display());
    let out = browse(&exe, &url, &[&format!("--screenshot={}", shot.display())]);
    assert!(out.status.success());
    let png = std::fs::read(&shot).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(png.len() > 20_000, "a screenshot of a drawn maze, not a blank page: {} bytes", png.len());
}

#[test]
fn tournaments_and_evolution_record_their_games() {
    // ctf tournament: controller c's game i is number c × games + i, red in its even games
    let path = tmp("tour.json");
    let args = ["tournament", "--controller", "random:5", "random:6", "--games", "4", "--max-steps", "200"];
    let out = ok(&args
        .into_iter()
        .chain(["--backend", "cpu", "--json", "--replay", s(&path), "--replay-games", "1,6"])
        .collect::<Vec<_>>());
    let played: Value = serde_json::from_str(&out).unwrap();
    let r = read(&path);
    let games = r["games"].as_array().unwrap();
    assert_eq!(r["world_name"], "eval-maze");
    assert_eq!(
        (games[0]["game"].as_u64(), games[0]["red"].as_str(), games[0]["green"].as_str()),
        (Some(1), Some("kb"), Some("random:5"))
    );
    assert_eq!(
        (games[1]["game"].as_u64(), games[1]["red"].as_str(), games[1]["green"].as_str()),
        (Some(6), Some("random:6"), Some("kb"))
    );
    assert_eq!(played["records"].as_array().unwrap().len(), 2);
    // ctf evolve --replay-champion N: the champion's first N tournament games against kb, at the end
    let run = tmp("run");
    let quick = tmp("quick.toml");
    std::fs::write(
        &quick,
        "[coevolution]\npanel_size = 3\npanel_pairs = 1\nfinalists = 2\nprogress_every = 5\nprogress_games = 4\n",
    )
    .unwrap();
    ok(&["evolve", "--out", s(&run), "--config", s(&quick), "--pop", "8", "--generations", "2", "--max-steps", "100"]
        .into_iter()
        .chain(["--quiet", "--backend", "cpu", "--replay-champion", "3"])
        .collect::<Vec<_>>());
    let r = read(&run.join("champion-games.json"));
    let games = r["games"].as_array().unwrap();
    assert_eq!(games.len(), 3);
    assert_eq!((games[0]["green"].as_str(), games[1]["red"].as_str()), (Some("kb"), Some("kb")));
    assert!(games.iter().all(|g| g["poses"].as_array().unwrap().len() <= 101));
    ok(&["render", s(&run.join("champion-games.json")), "-o", s(&run.join("champion.gif")), "--game", "2"]);
}
