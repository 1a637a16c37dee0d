//! Keeps libwayland's "XDG_RUNTIME_DIR is invalid or not set" off stderr on headless machines.
//!
//! Mesa's implicit Vulkan layer `device_select` asks the Wayland compositor which GPU it
//! uses whenever an instance enables `VK_KHR_wayland_surface` (wgpu always does). With
//! `XDG_RUNTIME_DIR` unset, libwayland cannot even look for a compositor and logs
//! "error: XDG_RUNTIME_DIR is invalid or not set in the environment." twice per instance,
//! then the layer goes on quietly. A library must not print on its caller's stderr, and it
//! cannot set the variable (changing the environment is unsound once other threads run).
//!
//! What it can do is give libwayland-client a log handler, which is process-wide state of
//! that library alone: after the instance is created (the layer has loaded libwayland-client
//! by then, and it is only looked up, never loaded here), [`quiet_headless_wayland`] installs
//! a handler that drops exactly that message and writes every other one to stderr as
//! libwayland's default handler does. It does so only when no Wayland connection is possible
//! anyway (`XDG_RUNTIME_DIR`, `WAYLAND_DISPLAY` and `WAYLAND_SOCKET` all unset), so an
//! application that is a Wayland client keeps libwayland's own handler untouched.

/// Installs the filtering handler if libwayland-client is loaded and the environment rules
/// out a Wayland session; otherwise does nothing.
pub(crate) fn quiet_headless_wayland() {
    #[cfg(all(
        target_os = "linux",
        any(
            target_arch = "x86_64",
            target_arch = "aarch64",
            target_arch = "riscv64"
        )
    ))]
    {
        let session_possible = ["XDG_RUNTIME_DIR", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"]
            .iter()
            .any(|name| std::env::var_os(name).is_some());
        if !session_possible {
            linux::install_filter();
        }
    }
}

/// The message this module exists to drop, as libwayland-client's `connect_to_socket` logs it.
const XDG_MESSAGE_PREFIX: &[u8] = b"error: XDG_RUNTIME_DIR is invalid or not set";

#[cfg(all(
    target_os = "linux",
    any(
        target_arch = "x86_64",
        target_arch = "aarch64",
        target_arch = "riscv64"
    )
))]
#[allow(unsafe_code)]
mod linux {
    use std::ffi::{CStr, c_char, c_int, c_void};

    /// `va_list` as a parameter: on x86_64 it is an array type and decays to a pointer; on
    /// aarch64 it is a 32-byte struct that AAPCS64 passes by reference; on riscv64 it is a
    /// pointer. On these targets the handler receives it, and passes it on, as one pointer
    /// (hence the `cfg` above: elsewhere nothing is installed).
    type VaList = *mut c_void;
    type LogHandler = unsafe extern "C" fn(fmt: *const c_char, args: VaList);

    unsafe extern "C" {
        fn dlopen(filename: *const c_char, flags: c_int) -> *mut c_void;
        fn dlsym(handle: *mut c_void, symbol: *const c_char) -> *mut c_void;
        fn dlclose(handle: *mut c_void) -> c_int;
        fn vfprintf(stream: *mut c_void, fmt: *const c_char, args: VaList) -> c_int;
        static stderr: *mut c_void;
    }
    const RTLD_NOW: c_int = 2;
    const RTLD_NOLOAD: c_int = 4;

    /// Drops the XDG message; prints every other one as `wl_log_stderr_handler` does.
    unsafe extern "C" fn filter(fmt: *const c_char, args: VaList) {
        // SAFETY: libwayland passes a NUL-terminated format string.
        let format = unsafe { CStr::from_ptr(fmt) };
        if format.to_bytes().starts_with(super::XDG_MESSAGE_PREFIX) {
            return;
        }
        // SAFETY: `fmt` and `args` are the pair libwayland would give vfprintf itself;
        // `stderr` is the C library's stream.
        unsafe {
            vfprintf(stderr, fmt, args);
        }
    }

    pub(super) fn install_filter() {
        // SAFETY: RTLD_NOLOAD only looks the library up (no constructor runs); the handle
        // is closed again, which leaves the library loaded by whoever loaded it. The symbol
        // has the type libwayland declares: `void wl_log_set_handler_client(wl_log_func_t)`.
        unsafe {
            let handle = dlopen(c"libwayland-client.so.0".as_ptr(), RTLD_NOW | RTLD_NOLOAD);
            if handle.is_null() {
                return;
            }
            let symbol = dlsym(handle, c"wl_log_set_handler_client".as_ptr());
            if !symbol.is_null() {
                let set_handler: unsafe extern "C" fn(LogHandler) =
                    std::mem::transmute::<*mut c_void, unsafe extern "C" fn(LogHandler)>(symbol);
                set_handler(filter);
            }
            dlclose(handle);
        }
    }
}
