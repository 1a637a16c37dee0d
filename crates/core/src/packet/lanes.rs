//! Lanes of rays and the instruction sets they run on.
//!
//! The packet kernels are written once, over fixed-size lane arrays (`[T; L]`, one ray per
//! lane) with constant trip counts and selects instead of branches, and compiled once per
//! instruction set: `pulp` runs them inside a function with that set's target features
//! enabled (AVX2 + FMA, AVX-512, NEON), chosen at run time from what the CPU has, so a stock
//! x86-64 build (SSE2 only) still uses AVX2 or AVX-512 where they exist. Within such a
//! function LLVM turns the lane loops into vector instructions; at AVX-512 the search's
//! de Casteljau triangle and row selects are written on 512-bit vectors instead ([`Wide`]),
//! because LLVM's own code for them there is gathers. The scalar level runs the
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
    /// [`super::search::subdivide`]'s triangle with each lane array in one 512-bit register,
    /// for L lanes that fill one (see [`Wide`]); fused multiply-adds.
    fn subdivide_wide<const N: usize, const L: usize>(
        simd: Wide,
        b: [[Self; L]; N],
        t: &[Self; L],
    ) -> ([[Self; L]; N], [[Self; L]; N]);
    /// `lanes::blend_rows` (each row of `b` replaced by `a`'s where `mask` is set) on
    /// [`Wide`]'s registers.
    fn blend_rows_wide<const N: usize, const L: usize>(
        simd: Wide,
        mask: &[Self::Mask; L],
        a: &[[Self; L]; N],
        b: &mut [[Self; L]; N],
    );
}

macro_rules! impl_real {
    ($t:ty, $m:ty, $wide:ident, $sub:ident, $fma:ident, $bits:ident, $and:ident, $or:ident, $not:ident) => {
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
            #[cfg(target_arch = "x86_64")]
            #[inline(always)]
            fn subdivide_wide<const N: usize, const L: usize>(
                simd: Wide,
                mut b: [[Self; L]; N],
                t: &[Self; L],
            ) -> ([[Self; L]; N], [[Self; L]; N]) {
                use pulp::Simd;
                let load = load_vector::<$t, pulp::$wide, L>;
                let store = store_vector::<$t, pulp::$wide, L>;
                let tv = load(t);
                let mut v = [load(&b[0]); N];
                for i in 1..N {
                    v[i] = load(&b[i]);
                }
                let mut left = b;
                for r in 1..N {
                    for i in 0..N - r {
                        v[i] = simd.$fma(tv, simd.$sub(v[i + 1], v[i]), v[i]);
                    }
                    store(v[0], &mut left[r]);
                }
                for i in 0..N {
                    store(v[i], &mut b[i]);
                }
                (left, b)
            }
            #[cfg(target_arch = "x86_64")]
            #[inline(always)]
            fn blend_rows_wide<const N: usize, const L: usize>(
                simd: Wide,
                mask: &[$m; L],
                a: &[[Self; L]; N],
                b: &mut [[Self; L]; N],
            ) {
                use pulp::Simd;
                let load = load_vector::<$t, pulp::$bits, L>;
                let m = load_vector::<$m, pulp::$bits, L>(mask);
                let keep = simd.$not(m);
                for k in 0..N {
                    let (x, y) = (load(&a[k]), load(&b[k]));
                    store_vector(simd.$or(simd.$and(m, x), simd.$and(keep, y)), &mut b[k]);
                }
            }
            #[cfg(not(target_arch = "x86_64"))]
            #[inline(always)]
            fn blend_rows_wide<const N: usize, const L: usize>(
                simd: Wide,
                _mask: &[$m; L],
                _a: &[[Self; L]; N],
                _b: &mut [[Self; L]; N],
            ) {
                match simd {}
            }
            #[cfg(not(target_arch = "x86_64"))]
            #[inline(always)]
            fn subdivide_wide<const N: usize, const L: usize>(
                simd: Wide,
                _b: [[Self; L]; N],
                _t: &[Self; L],
            ) -> ([[Self; L]; N], [[Self; L]; N]) {
                match simd {}
            }
        }
    };
}
impl_real!(
    f32,
    u32,
    f32x16,
    sub_f32s,
    mul_add_e_f32s,
    u32x16,
    and_u32s,
    or_u32s,
    not_u32s
);
impl_real!(
    f64,
    u64,
    f64x8,
    sub_f64s,
    mul_add_e_f64s,
    u64x8,
    and_u64s,
    or_u64s,
    not_u64s
);

/// A lane array as one vector `V` (L lanes fill it wherever [`Wide`] is used, so this is a
/// plain vector load).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn load_vector<X: bytemuck::Pod, V: bytemuck::Pod, const L: usize>(row: &[X; L]) -> V {
    bytemuck::pod_read_unaligned(&bytemuck::cast_slice::<X, u8>(row)[..size_of::<V>()])
}

/// [`load_vector`]'s inverse: a plain vector store.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn store_vector<X: bytemuck::Pod, V: bytemuck::Pod, const L: usize>(v: V, row: &mut [X; L]) {
    bytemuck::cast_slice_mut::<X, u8>(row)[..size_of::<V>()]
        .copy_from_slice(bytemuck::bytes_of(&v));
}

/// The instruction set of one 512-bit register per lane array: AVX-512 where the CPU has it.
/// LLVM's own vector code for the triangle at the AVX-512 level loads the lane arrays by
/// gathers (ARCHITECTURE.md, "CPU fast path"); spelled out on its vectors, the triangle is
/// plain loads, subtractions and FMAs.
#[cfg(target_arch = "x86_64")]
pub type Wide = pulp::x86::V4;

/// No 512-bit level off x86-64.
#[cfg(not(target_arch = "x86_64"))]
#[derive(Clone, Copy, Debug)]
pub enum Wide {}

/// [`Wide`], where L lanes of `T` fill one 512-bit register (the AVX-512 level's lane
/// counts) and the CPU has it.
#[inline(always)]
pub fn wide<T: Real, const L: usize>() -> Option<Wide> {
    #[cfg(target_arch = "x86_64")]
    if L * size_of::<T>() == 64 {
        return pulp::x86::V4::try_new();
    }
    None
}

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

/// Each row `b[k]` replaced by `a[k]` in the lanes where `mask` is set: [`pick`] over lane
/// arrays, on `wide`'s registers where it is given.
#[inline(always)]
pub(super) fn blend_rows<T: Real, const N: usize, const L: usize>(
    wide: Option<Wide>,
    mask: &[T::Mask; L],
    a: &[[T; L]; N],
    b: &mut [[T; L]; N],
) {
    if let Some(simd) = wide {
        return T::blend_rows_wide(simd, mask, a, b);
    }
    for k in 0..N {
        for l in 0..L {
            b[k][l] = pick(mask[l], a[k][l], b[k][l]);
        }
    }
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
    /// x86-64-v4: AVX-512 (F, BW, CD, DQ, VL), 16 f32 / 8 f64 lanes for the kernels that
    /// are faster so, AVX2's lane counts for the others ([`LaneKernel::WIDE`]).
    Avx512,
    /// aarch64 NEON (FMA is baseline there), 8 f32 / 4 f64 lanes.
    Neon,
}

impl SimdLevel {
    /// The level the fast path runs by default: the widest this CPU has. At
    /// [`SimdLevel::Avx512`] the kernels that measured faster there run on 512-bit registers
    /// ([`LaneKernel::WIDE`]), the others at AVX2's lane counts. LLVM's own AVX-512 code for
    /// the search loaded and stored lane arrays by gathers and scatters of per-lane
    /// addresses, which made a frame 1.7× (Barth sextic) to 4× (Sarti dodecic) slower than at
    /// AVX2 on an AMD Zen 5; its triangle and row selects are spelled out on 512-bit vectors
    /// instead ([`Wide`]) (ARCHITECTURE.md, "CPU fast path").
    pub fn detected() -> SimdLevel {
        Self::available()
            .last()
            .copied()
            .unwrap_or(SimdLevel::Scalar)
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

    /// Whether [`dispatch`] runs kernels at this level with `FMA`: every level but the
    /// scalar one (where a fused multiply-add would be a library call).
    #[cfg(test)]
    pub(crate) fn fuses(self) -> bool {
        self != SimdLevel::Scalar
    }
}

/// A kernel generic over its lane counts and FMA use, run at one [`SimdLevel`].
pub trait LaneKernel {
    type Output;
    /// Whether the kernel runs at AVX-512's lane counts (and on its registers) at
    /// [`SimdLevel::Avx512`]; the others run at AVX2's there. Set where it measured faster:
    /// LLVM's own AVX-512 code for some kernels loads their lane arrays by gathers, and the
    /// search's hot spots are written on [`Wide`] for that reason.
    const WIDE: bool = false;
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
        SimdLevel::Avx512 if K::WIDE => {
            if let Some(simd) = pulp::x86::V4::try_new() {
                return Simd::vectorize(simd, AtLevel::<K, 16, 8, true>(kernel));
            }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 | SimdLevel::Avx512 => {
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
