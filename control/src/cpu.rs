//! Run-time CPU feature detection for the generated dynamics.
//!
//! Large generated functions (see `fxt_codegen::emit`) are compiled twice on x86-64: once
//! for the target's baseline (SSE2) and once with AVX2 and FMA enabled, and they call
//! [`has_avx2_fma`] to pick one. Both are the same source, so they return bit-identical
//! results: Rust never contracts `a * b + c` into a fused multiply-add on its own, so
//! enabling FMA changes no rounding; what AVX changes is the encoding (three-operand VEX
//! instructions need no register copies, which are about half of the SSE2 instructions in
//! the 7-DOF free-floating H+C).
//!
//! Detection uses `CPUID` and `XGETBV` (the OS must save the YMM registers) through the
//! `cpufeatures` crate, which works without `std`; the answer is cached in an atomic.
//! When the crate is compiled with AVX2 and FMA enabled already (`-C target-cpu=native`,
//! `x86-64-v3`), the check is the constant `true`.

#[cfg(target_arch = "x86_64")]
cpufeatures::new!(avx2_fma, "avx", "avx2", "fma");

/// Can the running CPU execute AVX2 and FMA code (and does the OS save the YMM state)?
/// Always `false` off x86-64.
#[inline]
pub fn has_avx2_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        avx2_fma::get()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    /// The cached answer agrees with `std`'s own detection (when `std` is there).
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    #[test]
    fn agrees_with_std_detection() {
        extern crate std;
        let expected = std::is_x86_feature_detected!("avx")
            && std::is_x86_feature_detected!("avx2")
            && std::is_x86_feature_detected!("fma");
        assert_eq!(super::has_avx2_fma(), expected);
        // Second call reads the cache.
        assert_eq!(super::has_avx2_fma(), expected);
    }
}
