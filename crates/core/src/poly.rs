//! Trivariate polynomials in the monomial basis, f(x, y, z) = Σ f_ijk x^i y^j z^k.

use std::collections::BTreeMap;

/// The highest total degree surfcast accepts.
///
/// The view frustum form has (d+1)^3 coefficients and each ray polynomial d+1, so the cost
/// grows quickly; 32 is far beyond the classic gallery (≤ 12) and the Chmutov stress cases (≤ 20).
pub const MAX_DEGREE: u32 = 32;

/// One monomial f_ijk x^i y^j z^k.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Term {
    /// The exponents (i, j, k) of x, y, z.
    pub exponents: [u32; 3],
    pub coefficient: f64,
}

/// A polynomial in x, y, z with f64 coefficients, expanded exactly once from the equation text.
///
/// Terms are sorted by exponents and have non-zero coefficients; the zero polynomial has no terms.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Polynomial {
    terms: Vec<Term>,
    degree: u32,
}

impl Polynomial {
    /// Builds a polynomial from (exponents, coefficient) pairs; like terms are summed and
    /// exact zeros dropped.
    pub fn from_terms(terms: impl IntoIterator<Item = ([u32; 3], f64)>) -> Polynomial {
        let mut map: BTreeMap<[u32; 3], f64> = BTreeMap::new();
        for (e, c) in terms {
            *map.entry(e).or_insert(0.0) += c;
        }
        Self::from_map(map)
    }

    pub(crate) fn from_map(map: BTreeMap<[u32; 3], f64>) -> Polynomial {
        let terms: Vec<Term> = map
            .into_iter()
            .filter(|&(_, c)| c != 0.0)
            .map(|(exponents, coefficient)| Term {
                exponents,
                coefficient,
            })
            .collect();
        let degree = terms
            .iter()
            .map(|t| t.exponents.iter().sum())
            .max()
            .unwrap_or(0);
        Polynomial { terms, degree }
    }

    /// A dense polynomial of total degree `degree`: every monomial with a coefficient uniform
    /// in [-1, 1] from a fixed-seed generator (the same `seed` gives the same polynomial). For
    /// tests, examples and benchmarks that need generic polynomials of a given degree.
    pub fn random_dense(degree: u32, seed: u64) -> Polynomial {
        let mut state = seed;
        let mut uniform = move || {
            // 64-bit LCG (Knuth's MMIX constants); the top 53 bits give a uniform f64.
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut terms = Vec::new();
        for i in 0..=degree {
            for j in 0..=degree - i {
                for k in 0..=degree - i - j {
                    terms.push(([i, j, k], uniform()));
                }
            }
        }
        Polynomial::from_terms(terms)
    }

    pub fn terms(&self) -> &[Term] {
        &self.terms
    }

    /// Total degree (0 for constants and for the zero polynomial).
    pub fn degree(&self) -> u32 {
        self.degree
    }

    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// The largest |f_ijk|.
    pub fn max_abs_coefficient(&self) -> f64 {
        self.terms
            .iter()
            .map(|t| t.coefficient.abs())
            .fold(0.0, f64::max)
    }

    /// f scaled by a power of two so that its largest coefficient lies in [1, 2), with the
    /// exponent k of the factor 2^k. The zero set does not depend on a constant factor, but
    /// f32 and f64 arithmetic does: 1e-300 f underflows in f32 (every ray then "hits"), 1e307
    /// f overflows in the frustum form. A power of two scales exactly, so every float result
    /// of the renderer is the unscaled one's times 2^k, bit for bit (below the subnormal
    /// range, where tiny coefficients next to huge ones lose bits that could not matter).
    pub fn normalized(&self) -> (Polynomial, i32) {
        let max = self.max_abs_coefficient();
        if max == 0.0 || !max.is_finite() {
            return (self.clone(), 0);
        }
        // max = m 2^e with m in [1, 2); subnormals have e below -1022.
        let e = if max >= f64::MIN_POSITIVE {
            ((max.to_bits() >> 52) & 0x7ff) as i32 - 1023
        } else {
            -1023 - (max.to_bits().leading_zeros() as i32 - 12)
        };
        let k = -e;
        // 2^k in two factors: 2^1074 alone is not a finite f64.
        let (k1, k2) = (k / 2, k - k / 2);
        let (f1, f2) = (2f64.powi(k1), 2f64.powi(k2));
        let scaled = Polynomial::from_terms(
            self.terms
                .iter()
                .map(|t| (t.exponents, t.coefficient * f1 * f2)),
        );
        (scaled, k)
    }

    /// Multiplies every coefficient by `s`.
    pub fn scaled(&self, s: f64) -> Polynomial {
        Polynomial::from_terms(self.terms.iter().map(|t| (t.exponents, t.coefficient * s)))
    }

    /// f(p).
    pub fn eval(&self, p: [f64; 3]) -> f64 {
        let pw = Powers::new(p, self.degree);
        self.terms
            .iter()
            .map(|t| t.coefficient * pw.monomial(t.exponents))
            .sum()
    }

    /// (f(p), ∇f(p)).
    pub fn eval_with_gradient(&self, p: [f64; 3]) -> (f64, [f64; 3]) {
        let (value, grad) = self.eval_with_gradient_lanes::<1, { MAX_DEGREE as usize + 1 }, true>(
            &p.map(|x| [x]),
            self.degree as usize,
        );
        (value[0], grad.map(|g| g[0]))
    }

    /// (f, ∇f) at L points at once (coordinate `axis` of lane l at `points[axis][l]`), each
    /// lane the same operations in the same order, so that any L gives
    /// [`Polynomial::eval_with_gradient`]'s bits. The power tables hold x^0..x^`top`
    /// (d ≤ `top` < `P`: a caller that knows the degree at compile time passes it, so the
    /// tables' loops unroll); `VALUE` says whether f is wanted (else its lanes are zero).
    ///
    /// The terms are sorted by exponents, so those of one x^i y^j come together, and
    /// ∇f = Σ_ij (i x^(i−1) y^j P_ij, x^i j y^(j−1) P_ij, x^i y^j P_ij') with
    /// P_ij(z) = Σ_k f_ijk z^k: two multiply-adds per term and a few per (i, j), where a
    /// term's three partial derivatives one by one took four products each (the Sarti
    /// dodecic's 84 terms share 28 (i, j)). f(p) is summed term by term as
    /// [`Polynomial::eval`] sums it, to the bit.
    #[inline(always)]
    pub(crate) fn eval_with_gradient_lanes<const L: usize, const P: usize, const VALUE: bool>(
        &self,
        points: &[[f64; L]; 3],
        top: usize,
    ) -> ([f64; L], [[f64; L]; 3]) {
        let d = self.degree as usize;
        assert!(
            d <= top && top < P,
            "degree {d}, power tables to {top} of {P}"
        );
        // x^e, y^e, z^e, as `Powers::new` builds them, and e x^(e−1), e y^(e−1).
        let mut pw = [[[1.0f64; L]; P]; 3];
        let mut slope = [[[0.0f64; L]; P]; 2];
        for axis in 0..3 {
            for e in 1..=top {
                for l in 0..L {
                    pw[axis][e][l] = pw[axis][e - 1][l] * points[axis][l];
                }
            }
        }
        for axis in 0..2 {
            for e in 1..=top {
                for l in 0..L {
                    slope[axis][e][l] = e as f64 * pw[axis][e - 1][l];
                }
            }
        }
        let [x, y, z] = &pw;
        let mut value = [0.0f64; L];
        let mut grad = [[0.0f64; L]; 3];
        let mut terms = self.terms.iter().peekable();
        while let Some(&&Term { exponents, .. }) = terms.peek() {
            let [i, j, _] = exponents.map(|e| e as usize);
            let mut p = [0.0f64; L];
            let mut pz = [0.0f64; L];
            let mut has_z = false;
            while let Some(t) = terms.next_if(|t| t.exponents[..2] == exponents[..2]) {
                let k = t.exponents[2] as usize;
                let c = t.coefficient;
                for l in 0..L {
                    p[l] += c * z[k][l];
                }
                if k > 0 {
                    has_z = true;
                    let ck = c * k as f64;
                    for l in 0..L {
                        pz[l] += ck * z[k - 1][l];
                    }
                }
                if VALUE {
                    for l in 0..L {
                        value[l] += c * (x[i][l] * y[j][l] * z[k][l]);
                    }
                }
            }
            if i > 0 {
                for l in 0..L {
                    grad[0][l] += slope[0][i][l] * y[j][l] * p[l];
                }
            }
            if j > 0 {
                for l in 0..L {
                    grad[1][l] += x[i][l] * slope[1][j][l] * p[l];
                }
            }
            if has_z {
                for l in 0..L {
                    grad[2][l] += x[i][l] * y[j][l] * pz[l];
                }
            }
        }
        (value, grad)
    }

    /// The Hessian ∂²f/∂x_a∂x_b at p (for silhouette antialiasing).
    pub fn hessian(&self, p: [f64; 3]) -> [[f64; 3]; 3] {
        let pw = Powers::new(p, self.degree);
        let mut h = [[0.0; 3]; 3];
        // x_a^e differentiated `times` times: e (e-1).. x_a^(e - times).
        let part = |axis: usize, e: u32, times: u32| -> f64 {
            if e < times {
                return 0.0;
            }
            let falling: f64 = (0..times).map(|t| f64::from(e - t)).product();
            falling * pw.get(axis, e - times)
        };
        for t in &self.terms {
            for a in 0..3 {
                for b in a..3 {
                    let mut m = t.coefficient;
                    for axis in 0..3 {
                        let times = u32::from(axis == a) + u32::from(axis == b);
                        m *= part(axis, t.exponents[axis], times);
                    }
                    h[a][b] += m;
                }
            }
        }
        for a in 0..3 {
            for b in 0..a {
                h[a][b] = h[b][a];
            }
        }
        h
    }
}

/// Powers x^0..x^d, y^0..y^d, z^0..z^d of one point.
struct Powers {
    table: [[f64; MAX_DEGREE as usize + 1]; 3],
}

impl Powers {
    fn new(p: [f64; 3], degree: u32) -> Powers {
        let mut table = [[1.0; MAX_DEGREE as usize + 1]; 3];
        for (axis, row) in table.iter_mut().enumerate() {
            for e in 1..=degree.min(MAX_DEGREE) as usize {
                row[e] = row[e - 1] * p[axis];
            }
        }
        Powers { table }
    }

    fn get(&self, axis: usize, e: u32) -> f64 {
        self.table[axis][e as usize]
    }

    fn monomial(&self, [i, j, k]: [u32; 3]) -> f64 {
        self.get(0, i) * self.get(1, j) * self.get(2, k)
    }
}

impl std::fmt::Display for Polynomial {
    /// Writes the polynomial in the syntax the parser reads back (round-trips exactly: the
    /// coefficients are printed with Rust's shortest round-trip formatting).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.terms.is_empty() {
            return write!(f, "0");
        }
        for (n, t) in self.terms.iter().rev().enumerate() {
            let c = t.coefficient;
            if n > 0 {
                write!(f, " {} ", if c < 0.0 { '-' } else { '+' })?;
            } else if c < 0.0 {
                write!(f, "-")?;
            }
            write!(f, "{:?}", c.abs())?;
            for (name, e) in ["x", "y", "z"].iter().zip(t.exponents) {
                match e {
                    0 => {}
                    1 => write!(f, "*{name}")?,
                    e => write!(f, "*{name}^{e}")?,
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalized_scales_by_a_power_of_two_into_one_to_two() {
        for (c, k) in [
            (3.0, -1),
            (1.0, 0),
            (0.75, 1),
            (1e300, -996),
            (1e-300, 997),
            (5e-324, 1074),
        ] {
            let p = Polynomial::from_terms([([1, 0, 0], c), ([0, 0, 0], -c / 8.0)]);
            let (n, scale) = p.normalized();
            assert_eq!(scale, k, "{c:e}");
            let max = n.max_abs_coefficient();
            assert!((1.0..2.0).contains(&max), "{c:e}: {max}");
            // Exact: the coefficients' ratios are unchanged (down to subnormal -c/8).
            if c > 1e-300 {
                let t = n.terms();
                assert_eq!(
                    t[0].coefficient / t[1].coefficient,
                    p.terms()[0].coefficient / p.terms()[1].coefficient
                );
            }
        }
        let zero = Polynomial::from_terms([]);
        assert_eq!(zero.normalized().1, 0);
    }

    /// `eval_with_gradient` at `p`: its value `eval`'s, its gradient the central difference
    /// of `eval` (step 1e-6) within `bound` on each axis.
    fn assert_gradient_is_the_central_difference(f: &Polynomial, p: [f64; 3], bound: f64) {
        let (v, g) = f.eval_with_gradient(p);
        assert_eq!(v, f.eval(p));
        let h = 1e-6;
        for axis in 0..3 {
            let (mut a, mut b) = (p, p);
            a[axis] += h;
            b[axis] -= h;
            let fd = (f.eval(a) - f.eval(b)) / (2.0 * h);
            assert!(
                (fd - g[axis]).abs() < bound,
                "axis {axis} at {p:?}: {fd} vs {}",
                g[axis]
            );
        }
    }

    #[test]
    fn gradient_matches_central_differences() {
        let f = Polynomial::from_terms([([3, 1, 0], 2.0), ([0, 2, 2], -1.5), ([0, 0, 1], 0.25)]);
        // Central difference error is O(h^2 f''') plus rounding eps|f|/h ≈ 1e-10.
        assert_gradient_is_the_central_difference(&f, [0.3, -0.7, 1.1], 1e-8);
    }

    /// Dense polynomials, where every (i, j) holds several powers of z: the gradient summed
    /// per (i, j) is the central difference of `eval`'s sums.
    #[test]
    fn dense_gradients_match_central_differences() {
        for (degree, seed) in [(3, 1), (5, 2), (8, 3)] {
            let f = Polynomial::random_dense(degree, seed);
            for p in [[0.3, -0.7, 0.5], [-0.9, 0.2, 0.8], [0.6, 0.6, -0.4]] {
                // h² f''' / 6 with |f'''| ≤ d³ · 165 terms ≈ 1e5 at degree 8, plus rounding
                // 165 ε / h ≈ 4e-8: below 1e-6.
                assert_gradient_is_the_central_difference(&f, p, 1e-6);
            }
        }
    }

    #[test]
    fn like_terms_combine_and_cancel() {
        let f = Polynomial::from_terms([([1, 0, 0], 1.0), ([1, 0, 0], -1.0), ([0, 2, 0], 3.0)]);
        assert_eq!(f.terms().len(), 1);
        assert_eq!(f.degree(), 2);
    }
}
