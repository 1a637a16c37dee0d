//! Lanes of rays and the instruction sets they run on.
//!
//! The packet kernels are written once, over fixed-size lane arrays (`[T; L]`, one ray per
//! lane) with constant trip counts and selects instead of branches, and compiled once per
//! instruction set: `pulp` runs them inside a function with that set's target features
//! enabled (AVX2 + FMA, AVX-512, NEON), chosen at run time from what the CPU has, so a stock
//! x86-64 build (SSE2 only) still uses AVX2 or AVX-512 where they exist. Within such a
//! function LLVM turns the lane loops into vector instructions. The scalar level runs the
//! same code with the baseline features (SSE2 on x86-64) and no fused multiply-add, and is
//! correct everywhere.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// The float types the packet search runs in.
pub trait Real:
    Copy
    + Default
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Send
    + Sync
    + std::fmt::Debug
    + 'static
{
    /// A lane mask of the float's width (all ones or all zeros), so that masks and floats
    /// share vector registers of one shape.
    type Mask: Copy
        + Default
        + PartialEq
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + Not<Output = Self::Mask>
        + Send
        + Sync
        + std::fmt::Debug
        + 'static;
    const TRUE: Self::Mask;
    const ZERO: Self;
    const ONE: Self;
    const EPSILON: Self;
    fn from_f64(x: f64) -> Self;
    fn from_usize(x: usize) -> Self;
    fn to_f64(self) -> f64;
    fn abs(self) -> Self;
    /// a·b + c, fused when `FMA` (only where the instruction set has it: elsewhere a fused
    /// multiply-add is a slow library call).
    fn fma<const FMA: bool>(a: Self, b: Self, c: Self) -> Self;
}

macro_rules! impl_real {
    ($t:ty, $m:ty) => {
        impl Real for $t {
            type Mask = $m;
            const TRUE: $m = <$m>::MAX;
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const EPSILON: Self = <$t>::EPSILON;
            #[inline(always)]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn from_usize(x: usize) -> Self {
                x as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                f64::from(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn fma<const FMA: bool>(a: Self, b: Self, c: Self) -> Self {
                if FMA { a.mul_add(b, c) } else { a * b + c }
            }
        }
    };
}
impl_real!(f32, u32);
impl_real!(f64, u64);

/// A lane mask of `T`'s width from a condition: all ones or zero.
#[inline(always)]
pub(super) fn mask<T: Real>(c: bool) -> T::Mask {
    if c { T::TRUE } else { T::Mask::default() }
}

/// Whether a mask is set.
#[inline(always)]
pub(super) fn is_set<T: Real>(m: T::Mask) -> bool {
    m != T::Mask::default()
}

/// `a` where the mask is set, else `b`: a select.
#[inline(always)]
pub(super) fn pick<T: Real>(m: T::Mask, a: T, b: T) -> T {
    if is_set::<T>(m) { a } else { b }
}

/// `a` where `mask` is all ones, `b` where it is zero, by bits: both values are read whole.
/// A select `if c { a[k][l] } else { b[k][l] }` between two lane arrays can become a load
/// from a selected address, lane by lane, where LLVM does not unroll the loop around it;
/// with the bits spelled out it stays one blend of two vector loads.
#[inline(always)]
pub(crate) fn select_bits(mask: u64, a: f64, b: f64) -> f64 {
    f64::from_bits((a.to_bits() & mask) | (b.to_bits() & !mask))
}

/// An instruction set the packet kernels are compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SimdLevel {
    /// The target's baseline (SSE2 on x86-64), no FMA: 8 f32 / 4 f64 lanes in two or more
    /// registers each.
    Scalar,
    /// x86-64-v3: AVX2 + FMA, 8 f32 / 4 f64 lanes.
    Avx2,
    /// x86-64-v4: AVX-512 (F, BW, CD, DQ, VL), 16 f32 / 8 f64 lanes.
    Avx512,
    /// aarch64 NEON (FMA is baseline there), 8 f32 / 4 f64 lanes.
    Neon,
}

impl SimdLevel {
    /// The level the fast path runs by default: the widest this CPU has, except that AVX2
    /// is preferred over AVX-512. LLVM's AVX-512 code for the packet kernels loads and stores
    /// lane arrays by gathers and scatters of per-lane addresses: about 3× slower than its
    /// AVX2 code on an Intel Xeon (`cargo bench --bench cpu_frame -- packet_search`), 1.7×
    /// (Barth sextic) to 4× (Sarti dodecic) a frame on an AMD Zen 5, at 8 lanes as at 16
    /// (ARCHITECTURE.md, "CPU fast path").
    pub fn detected() -> SimdLevel {
        let levels = Self::available();
        if levels.contains(&SimdLevel::Avx2) {
            return SimdLevel::Avx2;
        }
        levels.last().copied().unwrap_or(SimdLevel::Scalar)
    }

    /// Every level this CPU runs, from the scalar one up.
    pub fn available() -> Vec<SimdLevel> {
        let mut levels = vec![SimdLevel::Scalar];
        #[cfg(target_arch = "x86_64")]
        {
            if pulp::x86::V3::try_new().is_some() {
                levels.push(SimdLevel::Avx2);
            }
            if pulp::x86::V4::try_new().is_some() {
                levels.push(SimdLevel::Avx512);
            }
        }
        #[cfg(target_arch = "aarch64")]
        {
            if pulp::aarch64::Neon::try_new().is_some() {
                levels.push(SimdLevel::Neon);
            }
        }
        levels
    }

    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::Scalar => "scalar",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Avx512 => "avx512",
            SimdLevel::Neon => "neon",
        }
    }
}

/// A kernel generic over its lane counts and FMA use, run at one [`SimdLevel`].
pub trait LaneKernel {
    type Output;
    fn run<const L32: usize, const L64: usize, const FMA: bool>(self) -> Self::Output;
}

struct AtLevel<K, const L32: usize, const L64: usize, const FMA: bool>(K);

impl<K: LaneKernel, const L32: usize, const L64: usize, const FMA: bool> pulp::WithSimd
    for AtLevel<K, L32, L64, FMA>
{
    type Output = K::Output;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> K::Output {
        self.0.run::<L32, L64, FMA>()
    }
}

/// Runs `kernel` at `level`, or at the scalar level where this CPU lacks `level`.
/// `kernel.run` must be `#[inline(always)]` all the way down for the level's target features
/// to reach its loops.
#[inline(always)]
pub fn dispatch<K: LaneKernel>(level: SimdLevel, kernel: K) -> K::Output {
    use pulp::Simd;
    match level {
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 => {
            if let Some(simd) = pulp::x86::V4::try_new() {
                return Simd::vectorize(simd, AtLevel::<K, 16, 8, true>(kernel));
            }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 => {
            if let Some(simd) = pulp::x86::V3::try_new() {
                return Simd::vectorize(simd, AtLevel::<K, 8, 4, true>(kernel));
            }
        }
        #[cfg(target_arch = "aarch64")]
        SimdLevel::Neon => {
            if let Some(simd) = pulp::aarch64::Neon::try_new() {
                return Simd::vectorize(simd, AtLevel::<K, 8, 4, true>(kernel));
            }
        }
        _ => {}
    }
    Simd::vectorize(pulp::Scalar::new(), AtLevel::<K, 8, 4, false>(kernel))
}
