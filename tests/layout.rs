//! The one source of the layout (src/layout.rs) against the shaders' declarations (shaders/layout.wgsl):
//! every struct the shaders bind has the same fields, in the same order, at the same byte offsets and
//! with the same size on both sides, and the constants the step uses reach the shaders from Rust.

use bytemuck::Zeroable;
use ctf_evo::layout::{self, Dispatch, Game, Robot, StepParams, WorldHeader};

/// (field, byte offset, byte size), pads merged into one entry named "pad".
type Fields = Vec<(String, usize, usize)>;

fn merge_pads(fields: Fields) -> Fields {
    let mut out: Fields = Vec::new();
    for (name, off, size) in fields {
        let pad = name == "_pad" || name == "pad" || (name.starts_with("pad") && name[3..].parse::<u32>().is_ok());
        match out.last_mut() {
            Some(last) if pad && last.0 == "pad" && last.1 + last.2 == off => last.2 += size,
            _ => out.push((if pad { "pad".into() } else { name }, off, size)),
        }
    }
    out
}

/// The fields of `struct name` in layout.wgsl: scalars of 4 bytes, `array<i32|u32, N>` of 4N, packed
/// in order (no field of these structs needs more than 4-byte alignment).
fn wgsl_fields(src: &str, name: &str) -> Fields {
    let body = src.split(&format!("struct {name} {{")).nth(1).unwrap_or_else(|| panic!("no struct {name}"));
    let body = body.split('}').next().unwrap();
    let mut off = 0;
    let mut fields = Vec::new();
    for line in body.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with("//")) {
        let (field, ty) = line.trim_end_matches(',').split_once(':').unwrap();
        let ty = ty.trim();
        let size = match ty {
            "u32" | "i32" => 4,
            _ => {
                let n = ty.strip_prefix("array<").and_then(|t| t.strip_suffix('>')).expect(ty);
                let (elem, count) = n.split_once(',').unwrap();
                assert!(matches!(elem.trim(), "u32" | "i32"), "{name}.{field}: {ty}");
                4 * count.trim().parse::<usize>().unwrap()
            }
        };
        fields.push((field.trim().to_string(), off, size));
        off += size;
    }
    merge_pads(fields)
}

macro_rules! rust_fields {
    ($t:ty; $($f:ident),*) => {{
        let z = <$t>::zeroed();
        merge_pads(vec![$((stringify!($f).to_string(), std::mem::offset_of!($t, $f), std::mem::size_of_val(&z.$f))),*])
    }};
}

#[test]
fn every_bound_struct_matches_its_wgsl_declaration() {
    let src = include_str!("../shaders/layout.wgsl");
    let cases: Vec<(&str, Fields, usize)> = vec![
        (
            "Params",
            rust_fields!(StepParams; team_size, max_steps, robot_radius, goal_radius, capture_radius, wheel_speed,
                rot_mul, stuck_window, stuck_d2, range, inv_range, n_rays, rays_per_sector, _pad),
            size_of::<StepParams>(),
        ),
        (
            "Robot",
            rust_fields!(Robot; x, y, heading, start_x, start_y, anchor_x, anchor_y, max_d2, stuck, goal_d2),
            size_of::<Robot>(),
        ),
        (
            "Game",
            rust_fields!(Game; world, step, outcome, capture_step, goal_x, goal_y, controller, saturated,
                act_offset, _pad),
            size_of::<Game>(),
        ),
        ("WorldHeader", rust_fields!(WorldHeader; width, height, cell_offset, stride), size_of::<WorldHeader>()),
        (
            "Dispatch",
            rust_fields!(Dispatch; n_games, n_robots, games_per_row, robots_per_row, sectors_per_row, nets_at, fields_at, pad),
            size_of::<Dispatch>(),
        ),
    ];
    for (name, rust, size) in cases {
        let wgsl = wgsl_fields(src, name);
        assert_eq!(wgsl, rust, "{name}: fields (name, offset, size) differ");
        let end = wgsl.last().map(|f| f.1 + f.2).unwrap();
        assert_eq!(end, size, "{name}: WGSL size {end}, Rust size {size}");
        // every field of the Rust type is listed above: the fields cover its whole size
        assert_eq!(rust.iter().map(|f| f.2).sum::<usize>(), size, "{name}: a Rust field is missing");
    }
}

#[test]
fn the_shaders_constants_come_from_rust_only() {
    let consts = layout::WgslHeader::default().source().unwrap();
    for (name, v) in [("RUNNING", layout::RUNNING), ("DRAW", layout::DRAW), ("CTRL_NET", layout::CTRL_NET)] {
        assert!(consts.contains(&format!("const {name}: u32 = {v}u;\n")), "{consts}");
    }
    let declared =
        |src: &str, name: &str| src.contains(&format!("const {name}:")) || src.contains(&format!("const {name} ="));
    for (file, src) in ctf_evo::backend::gpu::SHADER_FILES {
        for line in consts.lines() {
            let name = line.split_whitespace().nth(1).unwrap().trim_end_matches(':');
            assert!(!declared(src, name), "{file} declares {name} by hand; it comes from src/layout.rs");
        }
    }
    // the step uses them by name: no outcome or controller code as a bare number
    let step = ctf_evo::backend::gpu::SHADER_FILES.iter().find(|f| f.0 == "step.wgsl").unwrap().1;
    assert!(step.contains("ctrl == CTRL_KB") && step.contains("g.outcome != RUNNING"));
    assert!(!step.contains("ctrl == 1u") && !step.contains("outcome != 0u"));
    // no array sized or binding numbered by a literal (a pair of x and y excepted)
    let mut files: Vec<(&str, &str)> = ctf_evo::backend::gpu::SHADER_FILES.to_vec();
    files.extend([ctf_evo::backend::gpu::LOOKUP_STORAGE, ctf_evo::backend::gpu::LOOKUP_UNIFORM]);
    for (file, src) in files {
        for (n, line) in src.lines().enumerate().filter(|(_, l)| !l.trim_start().starts_with("//")) {
            for part in line.split("array<").skip(1) {
                let inner: String = part
                    .chars()
                    .scan(1, |depth, c| {
                        *depth += (c == '<') as i32 - (c == '>') as i32;
                        (*depth > 0).then_some(c)
                    })
                    .collect();
                if let Some((_, size)) = inner.rsplit_once(',') {
                    let size = size.trim();
                    assert!(size.parse::<u32>().map_or(true, |v| v <= 2), "{file}:{}: array size {size}", n + 1);
                }
            }
            if let Some(b) = line.split("@binding(").nth(1) {
                assert!(b.starts_with("BINDING_"), "{file}:{}: a binding numbered by hand", n + 1);
            }
        }
    }
}
