//! World files: every kind of bad file gets `file:line:col: message`; good variants parse; the parser
//! never panics (property test); the built-in worlds are valid and the CLI reports each file.

use ctf_evo::world::{self, World, WorldError};
use proptest::prelude::*;
use std::process::Command;

fn open_world(w: usize, h: usize) -> String {
    let mut s = String::new();
    for _ in 0..h {
        s.push_str(&".".repeat(w));
        s.push('\n');
    }
    s
}

fn err(text: &[u8]) -> WorldError {
    World::parse(text, "bad.txt", "bad").expect_err("must be refused")
}

#[test]
fn unknown_character_is_located() {
    let mut t = open_world(10, 8);
    t.replace_range(11 * 2 + 4..11 * 2 + 5, "x"); // row 3, column 5
    let e = err(t.as_bytes());
    assert_eq!((e.line, e.col), (3, 5), "{e}");
    assert!(e.to_string().starts_with("bad.txt:3:5: unknown character 'x'"), "{e}");
}

#[test]
fn ragged_rows_are_located() {
    let t = "..........\n..........\n.......\n..........\n..........\n..........\n";
    let e = err(t.as_bytes());
    assert_eq!((e.line, e.col), (3, 8), "{e}");
    assert!(e.message.contains("ragged"), "{e}");
    let long = "..........\n...........\n..........\n..........\n..........\n..........\n";
    let e = err(long.as_bytes());
    assert_eq!((e.line, e.col), (2, 11), "{e}");
}

#[test]
fn empty_and_comment_only_files_are_refused() {
    for t in ["", "\n\n", "; only a comment\n; and another\n"] {
        let e = err(t.as_bytes());
        assert!(e.message.contains("empty"), "{t:?}: {e}");
        assert_eq!((e.line, e.col), (1, 1));
    }
}

#[test]
fn too_small_and_too_large_are_refused() {
    let e = err(open_world(5, 10).as_bytes());
    assert!(e.message.contains("too small") && e.message.contains("width 5"), "{e}");
    let e = err(open_world(10, 5).as_bytes());
    assert!(e.message.contains("too small") && e.message.contains("height 5"), "{e}");
    let e = err(open_world(257, 10).as_bytes());
    assert!(e.message.contains("too large") && e.message.contains("width 257"), "{e}");
    let e = err(open_world(10, 257).as_bytes());
    assert!(e.message.contains("too large"), "{e}");
    assert!(World::parse(open_world(256, 6).as_bytes(), "ok", "ok").is_ok());
    assert!(World::parse(open_world(6, 256).as_bytes(), "ok", "ok").is_ok());
}

#[test]
fn no_free_space_and_no_room_are_refused() {
    let walls = "######\n".repeat(6);
    let e = err(walls.as_bytes());
    assert!(e.message.contains("no free space"), "{e}");
    // 6x6 with only a 3x3 free corner: 9 free cells is no room for goals and two teams of 8
    let mut rows: Vec<String> = (0..6).map(|_| "######".to_string()).collect();
    for r in rows.iter_mut().take(3) {
        r.replace_range(0..3, "...");
    }
    let e = err((rows.join("\n") + "\n").as_bytes());
    assert!(e.message.contains("no room"), "{e}");
}

#[test]
fn unreachable_free_regions_are_located() {
    let t = "..#.......\n..#.......\n###.......\n..........\n..........\n#########.\n.........#\n";
    // the free cells right of the wall at line 7 are cut off from the rest
    let t = t.replace(".........#\n", "..#......#\n");
    let e = err(t.as_bytes());
    assert!(e.message.contains("cannot be reached"), "{e}");
    // (1,1)-(2,2) is the first free region; the first cell outside it is line 1, column 4
    assert_eq!((e.line, e.col), (1, 4), "{e}");
}

#[test]
fn non_utf8_is_located() {
    let mut b = open_world(10, 8).into_bytes();
    b[11 * 4 + 2] = 0xff;
    let e = err(&b);
    assert_eq!((e.line, e.col), (5, 3), "{e}");
    assert!(e.message.contains("UTF-8"), "{e}");
}

#[test]
fn crlf_comments_and_trailing_newlines_are_accepted() {
    let lf = open_world(10, 8);
    let crlf = format!("; a comment\r\n{}", lf.replace('\n', "\r\n"));
    let no_trailing = lf.trim_end().to_string();
    let extra = format!("{lf}\n\n");
    let a = World::parse(lf.as_bytes(), "a", "a").unwrap();
    for t in [crlf, no_trailing, extra] {
        let b = World::parse(t.as_bytes(), "b", "a").unwrap();
        assert_eq!(a, b);
    }
    // line numbers count comment lines
    let t = format!("; c\n; c\n{}", lf.replacen('.', "?", 1));
    assert_eq!(err(t.as_bytes()).line, 3);
}

#[test]
fn built_in_worlds_are_valid_and_grow_harder() {
    let ws = world::training_worlds();
    assert_eq!(ws.len(), 7);
    for (i, w) in ws.iter().enumerate() {
        assert!(w.name.starts_with(&format!("{:02}-", i + 1)));
        assert_eq!((w.width, w.height), (24, 18));
    }
    // more walls as the worlds grow harder: 01 has none, 07 has the most of the training worlds
    let walls: Vec<usize> = ws.iter().map(|w| w.cells.iter().filter(|&&c| c != 0).count()).collect();
    assert_eq!(walls[0], 0);
    assert!(walls[6] > walls[1] && walls[6] == *walls.iter().max().unwrap(), "{walls:?}");
    let e = world::evaluation_world();
    assert_ne!(e.cells, ws[6].cells, "the evaluation world is a different maze");
    // the files on disk are the embedded ones
    for (name, text) in world::EMBEDDED {
        let disk = std::fs::read_to_string(format!("{}/worlds/{name}.txt", env!("CARGO_MANIFEST_DIR"))).unwrap();
        assert_eq!(&disk, text);
    }
}

#[test]
fn cli_worlds_check_reports_each_file() {
    let dir = std::env::temp_dir().join(format!("ctf-worlds-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("good.txt");
    let bad = dir.join("bad.txt");
    std::fs::write(&good, open_world(10, 8)).unwrap();
    std::fs::write(&bad, "..........\n....Z.....\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_ctf")).args(["worlds", "check"]).arg(&good).arg(&bad).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(!out.status.success());
    assert!(stdout.contains(&format!("ok {}", good.display())), "{stdout}");
    assert!(stdout.contains(&format!("{}:2:5: unknown character 'Z'", bad.display())), "{stdout}");
    let out = Command::new(env!("CARGO_BIN_EXE_ctf")).args(["worlds", "check"]).arg(&good).output().unwrap();
    assert!(out.status.success());
    let out = Command::new(env!("CARGO_BIN_EXE_ctf")).args(["worlds", "check"]).output().unwrap();
    assert!(out.status.success(), "built-in worlds must all check");
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).lines().filter(|l| l.starts_with("ok ")).count(),
        world::EMBEDDED.len()
    );
    std::fs::remove_dir_all(&dir).ok();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    /// Arbitrary bytes never make the parser panic; an accepted world satisfies every rule.
    #[test]
    fn parser_never_panics_on_bytes(bytes in proptest::collection::vec(prop_oneof![Just(b'#'), Just(b'.'), Just(b'\n'), Just(b'\r'), Just(b';'), any::<u8>()], 0..600)) {
        check_result(&bytes);
    }

    /// Near-valid worlds (random walls, random damage) exercise the deeper checks.
    #[test]
    fn parser_never_panics_on_mazes(w in 1usize..30, h in 1usize..30, walls in proptest::collection::vec(any::<bool>(), 900), damage in proptest::collection::vec((0usize..1000, any::<u8>()), 0..3)) {
        let mut t = Vec::new();
        for y in 0..h {
            for x in 0..w {
                t.push(if walls[(y * 30 + x) % 900] && (x + y) % 3 == 0 { b'#' } else { b'.' });
            }
            t.push(b'\n');
        }
        for (at, b) in damage {
            let n = t.len();
            if n > 0 {
                t[at % n] = b;
            }
        }
        check_result(&t);
    }
}

fn check_result(bytes: &[u8]) {
    match World::parse(bytes, "p.txt", "p") {
        Ok(w) => {
            assert!((6..=256).contains(&w.width) && (6..=256).contains(&w.height));
            assert_eq!(w.cells.len(), w.width * w.height);
            assert!(w.free_cells().count() >= world::MIN_FREE_CELLS);
        }
        Err(e) => {
            assert!(e.line >= 1 && e.col >= 1, "{e}");
            assert!(e.to_string().starts_with("p.txt:"));
        }
    }
}

#[test]
fn the_unseen_worlds_are_valid_and_none_of_the_built_in_worlds() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds");
    let a = ctf_evo::world::World::load(std::path::Path::new(&format!("{dir}/unseen-maze.txt"))).unwrap();
    let b = ctf_evo::world::World::load(std::path::Path::new(&format!("{dir}/unseen-maze-large.txt"))).unwrap();
    let c = ctf_evo::world::World::load(std::path::Path::new(&format!("{dir}/unseen-halls.txt"))).unwrap();
    assert_eq!((a.width, a.height, b.width, b.height), (24, 18, 36, 27), "one larger than 24 × 18");
    assert_eq!((c.width, c.height), (48, 32), "open halls, another shape");
    for (name, text) in ctf_evo::world::EMBEDDED {
        let w = ctf_evo::world::World::parse(text.as_bytes(), name, name).unwrap();
        assert_ne!(w.to_text(), a.to_text(), "{name}");
        assert_ne!(w.to_text(), c.to_text(), "{name}");
        assert!(!name.starts_with("unseen"), "the unseen mazes are files, not built-in worlds a run could train on");
    }
}
