//! The step's WGSL source: the files of `shaders/` in order, specialised per batch shape, and its
//! compute pipelines.

use super::{LookupMemory, Pipelines, SenseLayout};
use crate::layout::WgslHeader;
use anyhow::{bail, Result};
use std::sync::{Arc, Mutex};

/// The shader: the files of `shaders/` in dependency order (WGSL has no includes).
pub const SHADER_FILES: [(&str, &str); 8] = [
    ("layout.wgsl", include_str!("../../../shaders/layout.wgsl")),
    ("fixed.wgsl", include_str!("../../../shaders/fixed.wgsl")),
    ("sense.wgsl", include_str!("../../../shaders/sense.wgsl")),
    ("net.wgsl", include_str!("../../../shaders/net.wgsl")),
    ("control.wgsl", include_str!("../../../shaders/control.wgsl")),
    ("oracle.wgsl", include_str!("../../../shaders/oracle.wgsl")),
    ("game.wgsl", include_str!("../../../shaders/game.wgsl")),
    ("step.wgsl", include_str!("../../../shaders/step.wgsl")),
];

/// The two ways of binding the read-only lookups (cells, binding 2; tables, binding 10), see [`LookupMemory`].
pub const LOOKUP_STORAGE: (&str, &str) = ("lookup_storage.wgsl", include_str!("../../../shaders/lookup_storage.wgsl"));
pub const LOOKUP_UNIFORM: (&str, &str) = ("lookup_uniform.wgsl", include_str!("../../../shaders/lookup_uniform.wgsl"));
/// Cell blocks ([`crate::blocks::cell_blocks`]) the uniform buffer of lookup_uniform.wgsl holds: 4096 elements of 16
/// bytes, four words each (the eight worlds of a run, 24 × 18 cells, take 15,200).
pub const UNIFORM_BLOCKS: usize = 4096 * 4;

/// Steps per queue submission.
pub(super) const STEPS_PER_SUBMIT: u32 = 50;
pub(super) const WORKGROUP: u32 = 64;

/// What the step is compiled for besides the lookups: sensing is unrolled over the batch's circle
/// slots (2k + 1 for teams of k) and its rays (shaders/sense.wgsl, [`specialise`]), and `think`
/// holds only the sensing of its layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(super) struct Shape {
    team_size: u32,
    n_rays: u32,
    rays_per_sector: u32,
    sensing: SenseLayout,
    /// The bounds of a game's arrays ([`WgslHeader::default`] but in tests of other bounds).
    header: WgslHeader,
}

impl Shape {
    pub(super) fn of(p: &crate::game::StepParams, sensing: SenseLayout, header: WgslHeader) -> Shape {
        Shape { team_size: p.team_size, n_rays: p.n_rays, rays_per_sector: p.rays_per_sector, sensing, header }
    }
}

/// The constants of the step's source that are the GPU backend's own: the binding numbers of
/// [`BINDINGS`] (`BINDING_` and the name in capitals), the workgroup size, the uniform cell blocks,
/// the knowledge-based controller's thresholds (src/control.rs) and the oracle's (src/oracle.rs).
fn backend_constants() -> String {
    let mut out = String::new();
    for (i, (name, _)) in BINDINGS.iter().enumerate() {
        out += &format!("const BINDING_{}: u32 = {i}u;\n", name.to_uppercase());
    }
    out += &format!("const WORKGROUP: u32 = {WORKGROUP}u;\nconst UNIFORM_BLOCKS: u32 = {UNIFORM_BLOCKS}u;\n");
    let ahead = crate::control::AHEAD;
    out += &format!(
        "const KB_BLOCKED: i32 = {};\nconst KB_AHEAD_FROM: u32 = {}u;\nconst KB_AHEAD_TO: u32 = {}u;\n",
        crate::control::KB_BLOCKED,
        ahead.start,
        ahead.end
    );
    use crate::oracle;
    for (name, v) in [
        ("ORACLE_ON_LINE", oracle::ON_LINE),
        ("ORACLE_TAKEN", oracle::TAKEN),
        ("ORACLE_IN_THE_WAY", oracle::IN_THE_WAY),
        ("ORACLE_GOAL_MARGIN", oracle::GOAL_MARGIN),
    ] {
        out += &format!("const {name}: i32 = {v};\n");
    }
    out += &format!("const ORACLE_WALL: u32 = {}u;\n", oracle::WALL);
    let nb: Vec<String> = oracle::NEIGHBOURS.iter().map(|(x, y)| format!("vec2<i32>({x}, {y})")).collect();
    out += &format!("const ORACLE_NEIGHBOURS = array<vec2<i32>, 8>({});\n", nb.join(", "));
    out
}

/// The shader source for `shape`: its constants first (the shape's, src/layout.rs's [`WgslHeader`] and
/// [`backend_constants`]; with SLOT_CLASS, each circle slot's reading
/// class, for the per-sector layout's loop over the slots), then `source` with each line
/// `//@each slot LINE` repeated for every circle slot (`$q` the slot, `$class` its reading class) and
/// each `//@each group LINE` for every group of four rays (`$i` its first ray). Unrolled, every index
/// into the private arrays of `sense` is a constant: on llvmpipe an array indexed at run time is memory
/// read and written one SIMD lane at a time, on a GPU local memory (docs/PERFORMANCE.md).
pub(super) fn specialise(source: &str, shape: Shape) -> Result<String> {
    let k = shape.team_size;
    // the slots of shaders/sense.wgsl `seen_slot`: k - 1 teammates, k opponents, own goal, opponent goal
    let class = |q: u32| match q {
        q if q + 1 < k => crate::sense::TEAMMATE,
        q if q + 1 < 2 * k => crate::sense::OPPONENT,
        q if q + 1 == 2 * k => crate::sense::OWN_GOAL,
        _ => crate::sense::OPPONENT_GOAL,
    };
    let classes: Vec<String> = (0..2 * k + 1).map(|q| format!("{}u", class(q))).collect();
    let mut out = format!(
        "const TEAM_SIZE: u32 = {k}u;\nconst N_RAYS: u32 = {}u;\nconst RAYS_PER_SECTOR: u32 = {}u;\nconst SECTOR_LAYOUT: bool = {};\nconst SLOT_CLASS = array<u32, {}>({});\n",
        shape.n_rays,
        shape.rays_per_sector,
        shape.sensing == SenseLayout::Sector,
        classes.len(),
        classes.join(", ")
    ) + &shape.header.source()?
        + &backend_constants();
    for line in source.lines() {
        let body = line.trim_start();
        if let Some(rest) = body.strip_prefix("//@each slot ") {
            let indent = &line[..line.len() - body.len()];
            for q in 0..2 * k + 1 {
                out += &format!(
                    "{indent}{}\n",
                    rest.replace("$q", &q.to_string()).replace("$class", &class(q).to_string())
                );
            }
        } else if let Some(rest) = body.strip_prefix("//@each group ") {
            let indent = &line[..line.len() - body.len()];
            for i in (0..shape.n_rays).step_by(4) {
                out += &format!("{indent}{}\n", rest.replace("$i", &i.to_string()));
            }
        } else {
            out += line;
            out.push('\n');
        }
    }
    Ok(out)
}

/// One entry of the compiled steps: empty until the first batch of its key compiles it.
pub(super) type StepSlot = Arc<Mutex<Option<Arc<Pipelines>>>>;

/// How the step reads or writes a binding.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Access {
    Uniform,
    ReadOnly,
    ReadWrite,
    /// Uniform in the uniform lookup layout, read-only storage in the other.
    Lookup,
}

/// The bindings of the step, by number, the one list of them: the shaders name each by its constant
/// (`@binding(BINDING_GAMES)`, [`backend_constants`]), buffers are bound by it. Seven storage buffers at most
/// (five in the uniform lookup layout), within WebGPU's default limit of eight per shader stage.
pub(super) const BINDINGS: [(&str, Access); 10] = [
    ("params", Access::Uniform),
    ("worlds_and_nets", Access::ReadOnly),
    ("cells", Access::Lookup),
    ("games", Access::ReadWrite),
    ("robots", Access::ReadWrite),
    ("acts", Access::ReadWrite),
    ("ray_offsets", Access::Uniform),
    ("tables", Access::Lookup),
    ("dispatch", Access::Uniform),
    ("scratch", Access::ReadWrite),
];

/// The binding number of `name` in [`BINDINGS`].
pub(super) fn binding(name: &str) -> u32 {
    BINDINGS.iter().position(|b| b.0 == name).expect("a binding of the step") as u32
}

/// Storage buffers the step binds with the lookups as `lookups` says.
pub(super) fn storage_buffers(lookups: LookupMemory) -> u32 {
    BINDINGS.len() as u32 - uniform_buffers(lookups)
}

/// Uniform buffers the step binds with the lookups as `lookups` says.
pub(super) fn uniform_buffers(lookups: LookupMemory) -> u32 {
    let uniform = lookups == LookupMemory::Uniform;
    BINDINGS.iter().filter(|b| b.1 == Access::Uniform || (b.1 == Access::Lookup && uniform)).count() as u32
}

pub(super) fn layout_entries(lookups: LookupMemory) -> Vec<wgpu::BindGroupLayoutEntry> {
    let uniform = wgpu::BufferBindingType::Uniform;
    BINDINGS
        .iter()
        .enumerate()
        .map(|(b, &(_, access))| wgpu::BindGroupLayoutEntry {
            binding: b as u32,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: match access {
                    Access::Uniform => uniform,
                    Access::Lookup if lookups == LookupMemory::Uniform => uniform,
                    Access::ReadOnly | Access::Lookup => wgpu::BufferBindingType::Storage { read_only: true },
                    Access::ReadWrite => wgpu::BufferBindingType::Storage { read_only: false },
                },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect()
}

/// How the step reaches the device. `Spirv`: as the SPIR-V written here from the WGSL (src/backend/gpu/
/// spirv.rs: valid SPIR-V, which naga's as wgpu passes it on is not), passed through to a Vulkan driver
/// as it is; the default on Vulkan adapters that take such modules. `Wgsl`: as WGSL, compiled by wgpu
/// for the adapter's API; every other adapter, and Vulkan with `CTF_GPU_SHADER=wgsl`. The same
/// integer program either way: the conformance suite runs both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ShaderPath {
    Spirv,
    Wgsl,
}

/// The step's WGSL with the lookups bound as `lookups` says, for batches of `shape`.
pub(super) fn step_source(lookups: LookupMemory, shape: Shape) -> Result<String> {
    let lookup_file = if lookups == LookupMemory::Uniform { LOOKUP_UNIFORM } else { LOOKUP_STORAGE };
    let mut files: Vec<&str> = SHADER_FILES.iter().map(|(_, s)| *s).collect();
    files.insert(1, lookup_file.1);
    specialise(&files.join("\n"), shape)
}

/// The step as SPIR-V for a driver that takes it as it is.
// Why the passthrough is sound: the module is naga's SPIR-V for WGSL that naga has validated (spirv::step_spirv), with every
// index and buffer access clamped into range and every loop bounded, differing from naga's output only
// by decorations that no function-scope data needs; the pipeline layout it is used with is the
// explicit one of `layout_entries`, whose bindings are the shader's own (shaders/layout.wgsl).
#[allow(unsafe_code)]
fn spirv_module(device: &wgpu::Device, words: Vec<u32>) -> wgpu::ShaderModule {
    let entry =
        |name: &'static str| wgpu::PassthroughShaderEntryPoint { name: name.into(), workgroup_size: (WORKGROUP, 1, 1) };
    let entry_points = ["think", "resolve", "summarize", "sense_sectors"].map(entry);
    // SAFETY: the module is what the comment above says: validated, clamped, bounded, laid out as
    // the pipeline layout it is used with.
    unsafe {
        device.create_shader_module_passthrough(wgpu::ShaderModuleDescriptorPassthrough {
            label: Some("step"),
            entry_points: entry_points.to_vec().into(),
            spirv: Some(words.into()),
            ..Default::default()
        })
    }
}

/// Compile the step with the lookups bound as `lookups` says, for batches of `shape`, by `path`.
pub(super) fn build(
    device: &wgpu::Device,
    info: &wgpu::AdapterInfo,
    lookups: LookupMemory,
    shape: Shape,
    path: ShaderPath,
) -> Result<Pipelines> {
    let source = step_source(lookups, shape)?;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = match path {
        ShaderPath::Spirv => spirv_module(device, super::spirv::step_spirv(&source)?),
        ShaderPath::Wgsl => device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("step"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        }),
    };
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("batch"),
        entries: &layout_entries(lookups),
    });
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("step"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let make = |entry: &str| {
        device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: Some(&pl),
            module: &module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        })
    };
    let (think, resolve, summarize) = (make("think"), make("resolve"), make("summarize"));
    let sense_sectors = (shape.sensing == SenseLayout::Sector).then(|| make("sense_sectors"));
    if let Some(e) = pollster::block_on(scope.pop()) {
        bail!("the step shader does not build on {} ({path:?}): {e}", info.name);
    }
    Ok(Pipelines { layout, think, resolve, summarize, sense_sectors })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specialise_repeats_the_marked_lines_for_the_shape() {
        let src = "a\n    //@each slot s[$q] = $class;\n  //@each group g($iu);\nb\n";
        // 1 v 1: no teammate, the opponent, own goal, opponent goal
        let one = specialise(
            src,
            Shape {
                team_size: 1,
                n_rays: 30,
                rays_per_sector: 1,
                sensing: SenseLayout::Robot,
                header: WgslHeader::default(),
            },
        )
        .unwrap();
        assert!(one.starts_with("const TEAM_SIZE: u32 = 1u;\nconst N_RAYS: u32 = 30u;\nconst RAYS_PER_SECTOR: u32 = 1u;\nconst SECTOR_LAYOUT: bool = false;\nconst SLOT_CLASS = array<u32, 3>(2u, 3u, 4u);\n"), "{one}");
        assert!(one.ends_with("a\n    s[0] = 2;\n    s[1] = 3;\n    s[2] = 4;\n  g(0u);\n  g(4u);\n  g(8u);\n  g(12u);\n  g(16u);\n  g(20u);\n  g(24u);\n  g(28u);\nb\n"), "{one}");
        // 3 v 3: two teammates, three opponents, the goals; 60 rays in 15 groups
        let three = specialise(
            src,
            Shape {
                team_size: 3,
                n_rays: 60,
                rays_per_sector: 2,
                sensing: SenseLayout::Sector,
                header: WgslHeader::default(),
            },
        )
        .unwrap();
        let slots: Vec<&str> = three.lines().filter(|l| l.contains("s[")).collect();
        assert_eq!(
            slots,
            [
                "    s[0] = 1;",
                "    s[1] = 1;",
                "    s[2] = 2;",
                "    s[3] = 2;",
                "    s[4] = 2;",
                "    s[5] = 3;",
                "    s[6] = 4;"
            ]
        );
        assert_eq!(three.lines().filter(|l| l.contains("g(")).count(), 15);
        assert!(three.contains("const SLOT_CLASS = array<u32, 7>(1u, 1u, 2u, 2u, 2u, 3u, 4u);\n"), "{three}");
        assert!(three.contains("const SECTOR_LAYOUT: bool = true;\n"), "{three}");
        assert!(!three.contains("//@each"));
    }

    /// The step's source validated by naga, as wgpu would.
    fn validated(source: &str) -> naga::Module {
        let module = naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)));
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)));
        module
    }

    #[test]
    fn the_shaders_validate_for_other_bounds_and_size_their_arrays_by_them() {
        let mut cfg = crate::config::Config::default();
        for header in [
            WgslHeader::default(),
            WgslHeader { max_team_size: 1, max_hidden: 0 },
            WgslHeader { max_team_size: 5, max_hidden: 300 },
            WgslHeader { max_team_size: 12, max_hidden: 350 },
        ] {
            cfg.game.team_size = header.max_team_size.min(crate::layout::MAX_TEAM_SIZE);
            for lookups in [LookupMemory::Storage, LookupMemory::Uniform] {
                let shape = Shape::of(&cfg.step_params(), SenseLayout::Sector, header);
                let module = validated(&step_source(lookups, shape).unwrap());
                // the private arrays are as long as the bounds say: vals, and the circle slots
                let len = |name: &str| {
                    let (_, v) = module.global_variables.iter().find(|(_, v)| v.name.as_deref() == Some(name)).unwrap();
                    match module.types[v.ty].inner {
                        naga::TypeInner::Array { size: naga::ArraySize::Constant(n), .. } => n.get(),
                        ref other => panic!("{name}: {other:?}"),
                    }
                };
                let values = crate::layout::N_INPUTS + header.max_hidden + crate::layout::N_OUTPUTS + 1;
                assert_eq!(len("vals"), values - crate::layout::PACKED_READINGS, "{header:?}");
                assert_eq!(len("slots"), 2 * header.max_team_size + 1, "{header:?}");
            }
        }
        // bounds the packed formats cannot carry are refused, not generated
        assert!(WgslHeader { max_team_size: 8, max_hidden: 400 }.source().is_err());
        assert!(WgslHeader { max_team_size: 0, max_hidden: 10 }.source().is_err());
    }

    #[test]
    fn every_binding_is_declared_as_the_binding_list_says_and_nothing_else_is_bound() {
        let cfg = crate::config::Config::default();
        for lookups in [LookupMemory::Storage, LookupMemory::Uniform] {
            let module = validated(
                &step_source(lookups, Shape::of(&cfg.step_params(), SenseLayout::Robot, WgslHeader::default()))
                    .unwrap(),
            );
            let mut bound: Vec<(u32, String, naga::AddressSpace)> = module
                .global_variables
                .iter()
                .filter_map(|(_, v)| v.binding.as_ref().map(|b| (b.binding, v.name.clone().unwrap(), v.space)))
                .collect();
            bound.sort_by_key(|b| b.0);
            assert_eq!(bound.len(), BINDINGS.len(), "{lookups:?}");
            for ((n, name, space), (i, (want, access))) in bound.iter().zip(BINDINGS.iter().enumerate()) {
                assert_eq!(*n, i as u32);
                // the shaders' names: the list's, but ray_offsets' accessor (`ray_offset`) owns the plain name
                assert!(name.trim_end_matches("_u") == *want, "binding {i}: {name} in the shaders, {want} in the list");
                let uniform =
                    *access == Access::Uniform || (*access == Access::Lookup && lookups == LookupMemory::Uniform);
                let want_space = if uniform {
                    naga::AddressSpace::Uniform
                } else {
                    let write = *access == Access::ReadWrite;
                    naga::AddressSpace::Storage {
                        access: if write {
                            naga::StorageAccess::LOAD | naga::StorageAccess::STORE
                        } else {
                            naga::StorageAccess::LOAD
                        },
                    }
                };
                assert_eq!(*space, want_space, "binding {i} ({name}), {lookups:?}");
            }
        }
    }
}
