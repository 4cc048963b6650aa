//! No code: this crate exists for its build script.
//!
//! Debian's `libshaderc_combined.a` (package libshaderc-dev) leaves out the
//! glslang and SPIRV-Tools objects that upstream's combined archive carries,
//! and Debian's `libshaderc.so` has undeclared glslang symbols. inbetween's
//! build script therefore links shaderc statically and gets the rest from
//! the static archives that glslang-dev and spirv-tools install; this crate's
//! build script names them. Building glslang from source instead
//! (shaderc's `build-from-source`) takes about 11 minutes on 2 cores.
