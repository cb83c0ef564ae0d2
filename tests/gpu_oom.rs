//! A device that runs out of memory (docs/DESIGN.md, "Backends"): a clear error, the batch untouched, the device
//! usable afterwards. A test binary of its own, because it lowers the whole process's address-space
//! limit for a moment: on a software adapter (lavapipe) device memory is the process's memory, so the
//! limit makes the driver refuse the batch's buffers exactly as a full GPU would (VK_ERROR_OUT_OF_DEVICE_MEMORY).
//! A hardware GPU's memory is not bounded by it; there the test says so and checks nothing.

// setrlimit is a libc call
#![allow(unsafe_code)]

mod common;

use ctf_evo::backend::{cpu::CpuBackend, gpu::GpuBackend, Backend};
use ctf_evo::config::Config;

/// This process's virtual size in bytes (`VmSize` of /proc/self/status).
fn vm_size() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmSize:")).expect("no VmSize in /proc/self/status");
    line.split_whitespace().nth(1).unwrap().parse::<u64>().unwrap() * 1024
}

/// The soft address-space limit, set to `bytes` until dropped.
struct AddressLimit(libc::rlimit);

impl AddressLimit {
    fn set(bytes: u64) -> AddressLimit {
        let mut old = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
        // SAFETY: both calls take a pointer to a live rlimit of this frame and change only this
        // process's limit.
        unsafe {
            assert_eq!(libc::getrlimit(libc::RLIMIT_AS, &mut old), 0);
            let new = libc::rlimit { rlim_cur: bytes.min(old.rlim_max), rlim_max: old.rlim_max };
            assert_eq!(libc::setrlimit(libc::RLIMIT_AS, &new), 0);
        }
        AddressLimit(old)
    }
}

impl Drop for AddressLimit {
    fn drop(&mut self) {
        // SAFETY: as in `set`, with the limit saved there.
        unsafe {
            libc::setrlimit(libc::RLIMIT_AS, &self.0);
        }
    }
}

#[test]
fn running_out_of_device_memory_is_a_clear_error_and_the_batch_is_untouched() {
    let Some(g) = common::gpu_or_skip(&GpuBackend::new(true).map_err(|e| format!("{e:#}"))) else { return };
    if !g.is_software() {
        return common::skip_notice(&format!(
            "SKIPPING the out-of-memory test on {}: only a software adapter's memory is bounded by the address-space limit",
            g.adapter()
        ));
    }
    let cfg = Config::default();
    // compiled before the limit (the compiler's memory is not what is tested), on a batch of the same shape
    g.play_steps(&mut ctf_evo::bench::workload(&cfg.validated().unwrap(), 2, 50, 1).unwrap(), 1).unwrap();
    // 14,000 games of networks with 550 connections: about 70 MB on the device, more than the 32 MiB left
    // to the process, so that the device refuses the buffers themselves (a batch whose buffers still fit
    // the memory the driver holds from the warm-up would fail at the upload's staging memory instead,
    // which wgpu 30 treats as a lost device); and within one binding (a split batch is copied in host
    // memory, which the limit would refuse by aborting)
    let mut big = ctf_evo::bench::workload(&cfg.validated().unwrap(), 14_000, 550, 2).unwrap();
    let conn_bytes = std::mem::size_of_val(big.nets.conns.as_slice()) as u64;
    assert!(conn_bytes > 64 << 20, "the batch is too small to run out of memory: {conn_bytes} bytes of connections");
    let hash = big.state_hash();
    let result = {
        let _limit = AddressLimit::set(vm_size() + (32 << 20));
        g.play_steps(&mut big, 2)
    };
    let msg = format!("{:#}", result.expect_err("a batch beyond the device's memory was played"));
    eprintln!("the error: {msg}");
    assert!(msg.contains("out of memory") && msg.contains("no result was kept"), "{msg}");
    assert_eq!(big.state_hash(), hash, "a failed call changed the batch");
    // the device lives on: a part of the same batch then plays as on the CPU
    let mut a = big.sub_batch(0..200);
    let mut b = a.clone();
    g.play_steps(&mut a, 20).unwrap();
    CpuBackend::new(Some(1)).unwrap().play_steps(&mut b, 20).unwrap();
    assert_eq!(a.state_hash(), b.state_hash(), "after running out of memory the device plays differently");
    assert_eq!(a.outcomes(), b.outcomes());
}
