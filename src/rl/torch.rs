//! libtorch as the learner sees it: which version was linked, whether CUDA is usable, and the
//! device the networks live on.
//!
//! The binary links only `libtorch_cpu.so` and `libc10.so` (found through the rpath that
//! `build.rs` embeds). CUDA kernels live in `libtorch_cuda.so`, which needs cuDNN, cuBLAS and the
//! rest of the CUDA wheels; the lean install made by `scripts/setup-torch` on a machine without a
//! GPU leaves those out. So CUDA support is loaded at run time: [`device`] tries to `dlopen`
//! `libtorch_cuda.so` from the linked torch folder once, and uses CUDA only when that succeeds and
//! a device is present.

use std::path::PathBuf;
use std::sync::OnceLock;

use serde::Serialize;
use tch::Device;

/// Torch as linked into this binary.
#[derive(Debug, Clone, Serialize)]
pub struct TorchInfo {
    /// Version of the PyTorch wheel built against, e.g. `2.15.0+cu132`.
    pub version: String,
    /// The libtorch folder the binary was linked against (its rpath).
    pub lib_dir: String,
    /// Whether `libtorch_cuda.so` could be loaded (false on the lean, CPU-only install).
    pub cuda_library_loaded: bool,
    /// Why it could not be loaded, when it could not.
    pub cuda_library_error: Option<String>,
    /// Whether torch sees a usable CUDA device.
    pub cuda_available: bool,
    /// Number of CUDA devices torch sees.
    pub cuda_device_count: i64,
    /// Threads torch uses for CPU work.
    pub cpu_threads: i32,
}

/// Where torch was linked from (`build.rs` records it).
pub fn lib_dir() -> PathBuf {
    PathBuf::from(env!("SLOSH_LIBTORCH_LIB"))
}

/// The `__version__` line of the linked wheel's `torch/version.py`.
pub fn version() -> String {
    let version_py = lib_dir().join("..").join("version.py");
    std::fs::read_to_string(&version_py)
        .ok()
        .and_then(|text| {
            text.lines().find_map(|line| {
                let rest = line.strip_prefix("__version__")?;
                let value = rest.trim_start().strip_prefix('=')?.trim();
                Some(value.trim_matches(|c| c == '\'' || c == '"').to_string())
            })
        })
        .unwrap_or_else(|| format!("unknown (no {})", version_py.display()))
}

static CUDA_LIBRARY: OnceLock<Result<(), String>> = OnceLock::new();

/// Loads `libtorch_cuda.so` once (its static initialisers register CUDA with torch).
fn load_cuda_library() -> &'static Result<(), String> {
    CUDA_LIBRARY.get_or_init(|| {
        if std::env::var_os("SLOSH_NO_CUDA").is_some() {
            return Err("disabled by SLOSH_NO_CUDA".to_string());
        }
        let path = lib_dir().join("libtorch_cuda.so");
        if !path.exists() {
            return Err(format!("{} not installed", path.display()));
        }
        let c_path =
            std::ffi::CString::new(path.to_string_lossy().as_bytes()).map_err(|e| e.to_string())?;
        // SAFETY: dlopen with a valid NUL-terminated path; the handle is kept open for the life
        // of the process (never dlclosed), as torch's registered hooks point into it.
        let handle = unsafe { libc::dlopen(c_path.as_ptr(), libc::RTLD_NOW | libc::RTLD_GLOBAL) };
        if handle.is_null() {
            // SAFETY: dlerror returns a thread-local C string or null.
            let err = unsafe { libc::dlerror() };
            let msg = if err.is_null() {
                "dlopen failed".to_string()
            } else {
                // SAFETY: non-null dlerror result is a valid C string.
                unsafe { std::ffi::CStr::from_ptr(err) }.to_string_lossy().into_owned()
            };
            return Err(msg);
        }
        Ok(())
    })
}

/// Whether CUDA can be used by torch in this process (loads the CUDA library on first call).
pub fn cuda_available() -> bool {
    load_cuda_library().is_ok() && tch::Cuda::is_available()
}

/// The device for the networks: CUDA device 0 when available, else the CPU.
pub fn device() -> Device {
    if cuda_available() {
        Device::Cuda(0)
    } else {
        Device::Cpu
    }
}

/// What `slosh info` prints about torch.
pub fn torch_info() -> TorchInfo {
    let loaded = load_cuda_library();
    let cuda_available = cuda_available();
    TorchInfo {
        version: version(),
        lib_dir: lib_dir().display().to_string(),
        cuda_library_loaded: loaded.is_ok(),
        cuda_library_error: loaded.as_ref().err().cloned(),
        cuda_available,
        cuda_device_count: if cuda_available { tch::Cuda::device_count() } else { 0 },
        cpu_threads: tch::get_num_threads(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linked_torch_is_2_15_0_and_computes() {
        let info = torch_info();
        assert!(info.version.starts_with("2.15.0"), "torch version {}", info.version);
        let t = tch::Tensor::from_slice(&[1.0f32, 2.0, 3.0]);
        let s: f32 = (&t * &t).sum(tch::Kind::Float).double_value(&[]) as f32;
        assert_eq!(s, 14.0);
    }
}
