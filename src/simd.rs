//! Run-time choice of vector instructions. The crate is built for the baseline x86-64 target
//! (SSE2) so that one binary runs everywhere; a few inner loops (the unsteady assembly's
//! interpolation and row update, GMRES's product) are also compiled with
//! `#[target_feature(enable = "avx2,fma")]` (and AVX-512 for the product) and chosen when the
//! processor has the features. Each such loop keeps a plain body that the baseline build uses
//! and that its tests compare against.

/// Whether the processor has AVX2 and FMA (false off x86-64).
#[inline]
pub fn avx2_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether the processor has AVX-512F (false off x86-64).
#[inline]
pub fn avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
