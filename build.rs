//! Embeds the libtorch library folder as an rpath, so `target/release/slosh` (and the test
//! binaries) find `libtorch_cpu.so` and `libc10.so` without `LD_LIBRARY_PATH`.
//!
//! torch-sys reports the folder it linked against as `DEP_TCH_LIBTORCH_LIB` (its `links` key is
//! `tch`); that folder is the project's `.venv` made by `scripts/setup-torch`. The CUDA runtime and
//! CUPTI that `libtorch_cpu.so` needs are found through libtorch's own rpath
//! (`$ORIGIN/../../nvidia/cu13/lib`).

fn main() {
    println!("cargo:rerun-if-env-changed=DEP_TCH_LIBTORCH_LIB");
    if let Ok(lib) = std::env::var("DEP_TCH_LIBTORCH_LIB") {
        println!("cargo:rustc-link-arg=-Wl,-rpath,{lib}");
        println!("cargo:rustc-env=SLOSH_LIBTORCH_LIB={lib}");
    }
}
