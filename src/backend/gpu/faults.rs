//! Fault injection, for the tests of failure handling and nothing else: a lost device, a dispatch the
//! device must refuse, a smaller binding limit than the device's (also from the command line,
//! `CTF_GPU_MAX_BINDING=BYTES`, so that binary-level tests can force a failure mid-run).

use super::GpuBackend;
use anyhow::Result;

impl GpuBackend {
    /// Destroy the device, as a driver reset or a lost GPU would: every later call must fail clearly
    /// (tests of fault handling; nothing else calls it).
    pub fn lose_device(&self) {
        self.device.destroy();
    }

    /// Make every later call record a dispatch the device must refuse (more workgroups than its limit):
    /// a validation error, as a driver or shader fault would give; the call must fail clearly and keep
    /// nothing (tests of fault handling; nothing else calls it). Clones made before are unaffected.
    pub fn with_invalid_dispatch(mut self) -> GpuBackend {
        self.invalid_dispatch = true;
        self
    }

    /// Pretend the device binds at most `bytes` per storage buffer (tests of batch splitting).
    pub fn with_max_binding(mut self, bytes: u64) -> GpuBackend {
        self.limits.max_storage_buffer_binding_size = bytes.min(self.limits.max_storage_buffer_binding_size);
        self
    }
}

/// `CTF_GPU_MAX_BINDING`, when set: the backend with that binding limit.
pub(super) fn from_env(backend: GpuBackend) -> Result<GpuBackend> {
    match std::env::var("CTF_GPU_MAX_BINDING") {
        Ok(v) => {
            let bytes: u64 =
                v.parse().map_err(|_| anyhow::anyhow!("CTF_GPU_MAX_BINDING={v:?} is not a number of bytes"))?;
            Ok(backend.with_max_binding(bytes))
        }
        Err(_) => Ok(backend),
    }
}
