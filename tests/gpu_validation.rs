//! The GPU step under the Khronos Vulkan validation layer: the pinned games played by `ctf play` in
//! every layout with the layer on, and not one message from it. The layer comes with Debian's
//! `chromium` package (the library, without a manifest: the test writes one) or with a system package
//! (`vulkan-validationlayers`); `CTF_VALIDATION_LAYER` names the library where it is elsewhere.
//! Without a layer the test skips loudly; with `CTF_REQUIRE_VALIDATION=1` (as in CI) it fails.

mod common;

use ctf_evo::backend::cpu::CpuBackend;
use ctf_evo::backend::Backend;
use ctf_evo::conformance::PINNED;
use std::process::Command;

const LAYER: &str = "VK_LAYER_KHRONOS_validation";

/// Where the layer is: a folder holding its manifest, or None for one the loader finds itself.
fn layer() -> Option<Option<std::path::PathBuf>> {
    let system = ["/usr/share/vulkan/explicit_layer.d", "/etc/vulkan/explicit_layer.d"]
        .iter()
        .any(|d| std::path::Path::new(d).join("VkLayer_khronos_validation.json").exists());
    let library = std::env::var("CTF_VALIDATION_LAYER")
        .ok()
        .or_else(|| Some("/usr/lib/chromium/libVkLayer_khronos_validation.so".to_string()))
        .filter(|l| std::path::Path::new(l).exists());
    match (library, system) {
        (Some(lib), _) => {
            let dir = common::tmp_dir("layer");
            std::fs::create_dir_all(&dir).unwrap();
            let manifest = serde_json::json!({
                "file_format_version": "1.2.0",
                "layer": {"name": LAYER, "type": "GLOBAL", "library_path": lib, "api_version": "1.3.239",
                    "implementation_version": "1", "description": "Khronos validation"}
            });
            std::fs::write(dir.join("VkLayer_khronos_validation.json"), manifest.to_string()).unwrap();
            Some(Some(dir))
        }
        (None, true) => Some(None),
        (None, false) => None,
    }
}

#[test]
fn the_validation_layer_reports_nothing_on_the_step_in_any_layout() {
    let Some(dir) = layer() else {
        if std::env::var("CTF_REQUIRE_VALIDATION").is_ok_and(|v| v == "1") {
            panic!("CTF_REQUIRE_VALIDATION=1 but no Khronos validation layer (install chromium, or set CTF_VALIDATION_LAYER)");
        }
        common::skip_notice("SKIPPING VALIDATION TEST: no Khronos validation layer. Set CTF_REQUIRE_VALIDATION=1 to make this a failure.");
        return;
    };
    if common::gpu().is_none() {
        return;
    }
    let cpu = CpuBackend::new(None).unwrap();
    let mut runs = 0;
    for p in PINNED {
        let mut batch = p.batch().unwrap();
        cpu.play(&mut batch).unwrap();
        let want = format!("{:016x}", batch.state_hash());
        for (lookups, sensing) in
            [("storage", "robot"), ("storage", "sector"), ("uniform", "robot"), ("uniform", "sector")]
        {
            let (k, n, seed) = (p.team_size.to_string(), p.games.to_string(), p.seed.to_string());
            let mut c = Command::new(env!("CARGO_BIN_EXE_ctf"));
            c.args(["play", "--world", p.world, "--red", p.red, "--green", p.green, "--team-size", &k]);
            c.args(["--games", &n, "--seed", &seed, "--backend", "gpu", "--json"]);
            c.env("CTF_GPU_LOOKUP", lookups).env("CTF_GPU_SENSE", sensing).env_remove("CTF_GPU_SHADER");
            c.env("VK_INSTANCE_LAYERS", LAYER).env("VK_LOADER_DEBUG", "layer");
            if let Some(d) = &dir {
                c.env("VK_LAYER_PATH", d);
            }
            let out = c.output().unwrap();
            let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
            let what = format!("{p}, lookups {lookups}, sensing {sensing}");
            assert!(out.status.success(), "{what}: {stderr}");
            // the loader put the layer in (else no message would prove nothing)
            assert!(
                stderr.contains(&format!("Inserted device layer \"{LAYER}\"")),
                "{what}: the layer was not loaded\n{stderr}"
            );
            // the layer writes its messages to stdout, before the JSON
            let messages: Vec<&str> = stdout
                .lines()
                .chain(stderr.lines())
                .filter(|l| l.contains("Validation Error") || l.contains("Validation Warning") || l.contains("VUID-"))
                .collect();
            assert!(messages.is_empty(), "{what}: the validation layer reports:\n{}", messages.join("\n"));
            let json = &stdout[stdout.find('{').expect("the JSON")..];
            let v: serde_json::Value = serde_json::from_str(json).unwrap();
            assert!(v["backend"].as_str().unwrap().contains("(Vulkan,"), "{what}: {}", v["backend"]);
            assert_eq!(v["state_hash"], want.as_str(), "{what}");
            runs += 1;
        }
    }
    common::notice(&format!("validation layer: {runs} runs of the pinned games, 0 messages"));
}
