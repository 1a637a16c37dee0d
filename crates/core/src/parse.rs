//! Equation text → expanded [`Polynomial`].
//!
//! Grammar (whitespace is allowed between any two tokens):
//!
//! ```text
//! equation := sum ( '=' sum )?              lhs = rhs means lhs - rhs
//! sum      := product ( ('+' | '-') product )*
//! product  := unary ( ('*' | '/') unary )*  division only by a constant
//! unary    := ('-' | '+') unary | power
//! power    := atom ( '^' unary )?           right associative; a non-constant base needs a
//!                                           non-negative integer exponent
//! atom     := number | x | y | z | pi | parameter | function '(' sum ')' | '(' sum ')'
//! function := sqrt | sin | cos | tan | exp | ln | abs   (applied to constants only)
//! ```
//!
//! Numbers are decimal with an optional exponent (`12`, `0.5`, `.5`, `1e-3`, `2.5E+4`).
//! Every error carries the byte offset of the fault in the input.

use std::collections::{BTreeMap, HashMap};

use crate::poly::{MAX_DEGREE, Polynomial};

/// Deeper nesting than this is refused, so that no input can overflow the stack: levels of
/// parentheses, function calls, unary signs and exponents (`x^y^z` nests), counted together.
const MAX_NESTING: usize = 200;

/// The most term operations (a pair of terms multiplied, or a term added) an equation's
/// expansion may take: 64 times the largest single power, `(x+y+z+1)^32` (about 975 000).
/// The degree bound alone bounds one power, not a sum of many: 1000 copies of that power
/// would take minutes, and are refused within a fraction of a second.
pub const MAX_EXPANSION_WORK: u64 = 64 << 20;

/// Longer equation text than this (1 MiB) is refused before it is read: the parser is
/// linear in the length, and no surface needs more.
pub const MAX_EQUATION_BYTES: usize = 1 << 20;

/// A parse or expansion error at a byte offset of the equation text.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message} at {offset}")]
pub struct ParseError {
    /// Byte offset into the equation text.
    pub offset: usize,
    pub message: String,
}

fn err<T>(offset: usize, message: impl Into<String>) -> Result<T, ParseError> {
    Err(ParseError {
        offset,
        // Messages quote the input (a name, a character): never raw control characters,
        // never megabytes.
        message: crate::quote::message(&message.into()),
    })
}

/// Parses `text` with named `parameters` and expands it into monomial coefficients.
///
/// Fails on syntax errors, unknown names, non-polynomial constructs, non-finite constants,
/// degree above [`MAX_DEGREE`], and equations whose expansion is constant (the zero polynomial
/// has every point as its zero set, a non-zero constant none).
pub fn parse_equation(
    text: &str,
    parameters: &HashMap<String, f64>,
) -> Result<Polynomial, ParseError> {
    parse_equation_about(text, parameters, [0.0; 3])
}

/// As [`parse_equation`], expanded about `origin`: the result is g(X) = f(origin + X), with
/// each variable replaced by origin + X *before* expansion. Far from the world origin this
/// keeps the digits that expanding f itself loses: ((x − 1000)² + …)² expanded has terms of
/// 1e12 that cancel to O(1) near the surface, while about (1000, 0, 0) x − 1000 is exactly X.
pub fn parse_equation_about(
    text: &str,
    parameters: &HashMap<String, f64>,
    origin: [f64; 3],
) -> Result<Polynomial, ParseError> {
    if text.len() > MAX_EQUATION_BYTES {
        return err(
            MAX_EQUATION_BYTES,
            format!(
                "the equation is {} bytes long, more than the {MAX_EQUATION_BYTES} allowed",
                text.len()
            ),
        );
    }
    let tokens = tokenize(text)?;
    let mut parser = Parser {
        tokens: &tokens,
        pos: 0,
        parameters,
        depth: 0,
        end: text.len(),
        origin,
        work: 0,
    };
    let lhs = parser.sum()?;
    let value = if parser.eat(&Tok::Equals) {
        let rhs = parser.sum()?;
        lhs.sub(rhs)
    } else {
        lhs
    };
    if let Some(t) = parser.peek() {
        return err(t.offset, format!("unexpected {}", t.tok.describe()));
    }
    let poly = Polynomial::from_map(value.poly);
    if poly.is_zero() {
        return err(0, "the equation is the zero polynomial");
    }
    if poly.degree() == 0 {
        return err(
            0,
            "the equation is a non-zero constant (it has no variables)",
        );
    }
    Ok(poly)
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Number(f64),
    Name(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    Equals,
    Open,
    Close,
}

impl Tok {
    fn describe(&self) -> String {
        match self {
            Tok::Number(_) => "number".into(),
            Tok::Name(n) => format!("name '{n}'"),
            Tok::Plus => "'+'".into(),
            Tok::Minus => "'-'".into(),
            Tok::Star => "'*'".into(),
            Tok::Slash => "'/'".into(),
            Tok::Caret => "'^'".into(),
            Tok::Equals => "'='".into(),
            Tok::Open => "'('".into(),
            Tok::Close => "')'".into(),
        }
    }
}

#[derive(Debug)]
struct Token {
    tok: Tok,
    offset: usize,
}

fn tokenize(text: &str) -> Result<Vec<Token>, ParseError> {
    let bytes = text.as_bytes();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        let start = i;
        let single = match b {
            b'+' => Some(Tok::Plus),
            b'-' => Some(Tok::Minus),
            b'*' => Some(Tok::Star),
            b'/' => Some(Tok::Slash),
            b'^' => Some(Tok::Caret),
            b'=' => Some(Tok::Equals),
            b'(' => Some(Tok::Open),
            b')' => Some(Tok::Close),
            _ => None,
        };
        if let Some(tok) = single {
            tokens.push(Token { tok, offset: start });
            i += 1;
        } else if b.is_ascii_whitespace() {
            i += 1;
        } else if b.is_ascii_digit() || b == b'.' {
            while i < bytes.len() && bytes[i].is_ascii_digit() {
                i += 1;
            }
            if i < bytes.len() && bytes[i] == b'.' {
                i += 1;
                while i < bytes.len() && bytes[i].is_ascii_digit() {
                    i += 1;
                }
            }
            if !text[start..i].bytes().any(|c| c.is_ascii_digit()) {
                return err(start, "a number needs at least one digit");
            }
            // An exponent only when 'e' is followed by digits, so `2*e` style names still lex.
            if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
                let mut j = i + 1;
                if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
                    j += 1;
                }
                if j < bytes.len() && bytes[j].is_ascii_digit() {
                    while j < bytes.len() && bytes[j].is_ascii_digit() {
                        j += 1;
                    }
                    i = j;
                }
            }
            let value: f64 = match text[start..i].parse() {
                Ok(v) => v,
                Err(_) => return err(start, "malformed number"),
            };
            if !value.is_finite() {
                return err(start, "number out of range");
            }
            tokens.push(Token {
                tok: Tok::Number(value),
                offset: start,
            });
        } else if b.is_ascii_alphabetic() || b == b'_' {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            tokens.push(Token {
                tok: Tok::Name(text[start..i].to_string()),
                offset: start,
            });
        } else {
            let c = text[start..].chars().next().unwrap_or('?');
            return err(
                start,
                format!("unexpected character '{}'", c.escape_debug()),
            );
        }
    }
    Ok(tokens)
}

/// An expanded subexpression, with the position of its first variable (for error messages).
#[derive(Clone, Debug)]
struct Value {
    poly: BTreeMap<[u32; 3], f64>,
    degree: u32,
    /// Name and byte offset of the first x, y or z in the subexpression.
    first_variable: Option<(char, usize)>,
}

impl Value {
    fn constant(c: f64) -> Value {
        let mut poly = BTreeMap::new();
        if c != 0.0 {
            poly.insert([0, 0, 0], c);
        }
        Value {
            poly,
            degree: 0,
            first_variable: None,
        }
    }

    /// origin + X along `axis`.
    fn variable(axis: usize, name: char, offset: usize, origin: f64) -> Value {
        let mut e = [0; 3];
        e[axis] = 1;
        let mut poly = BTreeMap::from([(e, 1.0)]);
        if origin != 0.0 {
            poly.insert([0, 0, 0], origin);
        }
        Value {
            poly,
            degree: 1,
            first_variable: Some((name, offset)),
        }
    }

    /// The constant value, if the expansion has no variables left.
    fn as_constant(&self) -> Option<f64> {
        if self.poly.keys().all(|e| *e == [0, 0, 0]) {
            Some(self.poly.get(&[0, 0, 0]).copied().unwrap_or(0.0))
        } else {
            None
        }
    }

    fn merge_first(a: Option<(char, usize)>, b: Option<(char, usize)>) -> Option<(char, usize)> {
        match (a, b) {
            (Some(x), Some(y)) => Some(if x.1 <= y.1 { x } else { y }),
            (x, None) => x,
            (None, y) => y,
        }
    }

    fn recompute_degree(&mut self) {
        self.poly.retain(|_, c| *c != 0.0);
        self.degree = self.poly.keys().map(|e| e.iter().sum()).max().unwrap_or(0);
    }

    fn add_scaled(mut self, other: Value, s: f64) -> Value {
        for (e, c) in other.poly {
            *self.poly.entry(e).or_insert(0.0) += s * c;
        }
        self.first_variable = Value::merge_first(self.first_variable, other.first_variable);
        self.recompute_degree();
        self
    }

    fn sub(self, other: Value) -> Value {
        self.add_scaled(other, -1.0)
    }

    fn scale(mut self, s: f64) -> Value {
        for c in self.poly.values_mut() {
            *c *= s;
        }
        self.recompute_degree();
        self
    }

    /// The product; the caller has checked the degree bound.
    ///
    /// The terms are summed in a dense cube indexed by exponent, in the order a map keyed by
    /// exponent would sum them (the pairs in the order of `self`'s terms, then `other`'s),
    /// so the coefficients are the same bits, at a few nanoseconds a pair.
    fn mul(&self, other: &Value) -> Value {
        let side = (self.degree + other.degree + 1) as usize;
        let index = |e: [u32; 3]| (e[0] as usize * side + e[1] as usize) * side + e[2] as usize;
        let mut dense = vec![0.0f64; side * side * side];
        let mut present = vec![false; side * side * side];
        let b: Vec<([u32; 3], f64)> = other.poly.iter().map(|(e, c)| (*e, *c)).collect();
        for (ea, ca) in &self.poly {
            for &(eb, cb) in &b {
                let i = index([ea[0] + eb[0], ea[1] + eb[1], ea[2] + eb[2]]);
                dense[i] += ca * cb;
                present[i] = true;
            }
        }
        let mut poly = BTreeMap::new();
        for i in (0..dense.len()).filter(|&i| present[i]) {
            let e = [
                (i / (side * side)) as u32,
                (i / side % side) as u32,
                (i % side) as u32,
            ];
            poly.insert(e, dense[i]);
        }
        let mut v = Value {
            poly,
            degree: 0,
            first_variable: Value::merge_first(self.first_variable, other.first_variable),
        };
        v.recompute_degree();
        v
    }

    fn check_finite(&self, offset: usize) -> Result<(), ParseError> {
        if self.poly.values().all(|c| c.is_finite()) {
            Ok(())
        } else {
            err(offset, "a coefficient overflows f64")
        }
    }
}

struct Parser<'a> {
    tokens: &'a [Token],
    pos: usize,
    parameters: &'a HashMap<String, f64>,
    depth: usize,
    end: usize,
    /// The variables stand for origin + X.
    origin: [f64; 3],
    /// Term operations of the expansion so far (bounded by [`MAX_EXPANSION_WORK`]).
    work: u64,
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos)
    }

    fn offset(&self) -> usize {
        self.peek().map_or(self.end, |t| t.offset)
    }

    fn eat(&mut self, tok: &Tok) -> bool {
        if self.peek().is_some_and(|t| &t.tok == tok) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    /// Counts `terms` term operations of the expansion, refusing past the bound.
    fn charge(&mut self, at: usize, terms: usize) -> Result<(), ParseError> {
        self.work += terms as u64;
        if self.work > MAX_EXPANSION_WORK {
            return err(
                at,
                format!(
                    "expanding the equation takes more than {MAX_EXPANSION_WORK} term \
                     operations; factor it or use fewer large powers"
                ),
            );
        }
        Ok(())
    }

    fn enter(&mut self) -> Result<(), ParseError> {
        self.depth += 1;
        if self.depth > MAX_NESTING {
            return err(self.offset(), "expression nested too deeply");
        }
        Ok(())
    }

    fn sum(&mut self) -> Result<Value, ParseError> {
        let mut acc = self.product()?;
        loop {
            let at = self.offset();
            if self.eat(&Tok::Plus) {
                let term = self.product()?;
                self.charge(at, term.poly.len())?;
                acc = acc.add_scaled(term, 1.0);
            } else if self.eat(&Tok::Minus) {
                let term = self.product()?;
                self.charge(at, term.poly.len())?;
                acc = acc.add_scaled(term, -1.0);
            } else {
                break;
            }
            acc.check_finite(at)?;
        }
        Ok(acc)
    }

    fn product(&mut self) -> Result<Value, ParseError> {
        let mut acc = self.unary()?;
        loop {
            let at = self.offset();
            if self.eat(&Tok::Star) {
                let rhs = self.unary()?;
                if acc.degree + rhs.degree > MAX_DEGREE {
                    return err(at, degree_message(f64::from(acc.degree + rhs.degree)));
                }
                self.charge(at, acc.poly.len() * rhs.poly.len())?;
                acc = acc.mul(&rhs);
            } else if self.eat(&Tok::Slash) {
                let divisor_at = self.offset();
                let rhs = self.unary()?;
                match rhs.as_constant() {
                    Some(0.0) => return err(divisor_at, "division by zero"),
                    Some(c) => acc = acc.scale(1.0 / c),
                    None => return err(divisor_at, "division by a non-constant expression"),
                }
            } else {
                break;
            }
            acc.check_finite(at)?;
        }
        Ok(acc)
    }

    fn unary(&mut self) -> Result<Value, ParseError> {
        let sign = if self.eat(&Tok::Minus) {
            -1.0
        } else if self.eat(&Tok::Plus) {
            1.0
        } else {
            return self.power();
        };
        self.enter()?;
        let v = self.unary()?;
        self.depth -= 1;
        Ok(if sign < 0.0 { v.scale(-1.0) } else { v })
    }

    fn power(&mut self) -> Result<Value, ParseError> {
        let base = self.atom()?;
        let at = self.offset();
        if !self.eat(&Tok::Caret) {
            return Ok(base);
        }
        let exp_at = self.offset();
        // x^y^z is right associative: each exponent nests a level.
        self.enter()?;
        let exponent = self.unary()?;
        self.depth -= 1;
        let Some(e) = exponent.as_constant() else {
            return err(exp_at, "exponent must be a non-negative integer");
        };
        if let Some(b) = base.as_constant() {
            let v = b.powf(e);
            if !v.is_finite() {
                return err(at, format!("{b}^{e} is not a finite number"));
            }
            return Ok(Value::constant(v));
        }
        if e < 0.0 || e.fract() != 0.0 {
            return err(exp_at, "exponent must be a non-negative integer");
        }
        if e * f64::from(base.degree) > f64::from(MAX_DEGREE) {
            return err(at, degree_message(e * f64::from(base.degree)));
        }
        let mut n = e as u32;
        let mut result = Value::constant(1.0);
        result.first_variable = base.first_variable;
        let mut square = base;
        while n > 0 {
            if n & 1 == 1 {
                self.charge(at, result.poly.len() * square.poly.len())?;
                result = result.mul(&square);
            }
            n >>= 1;
            if n > 0 {
                self.charge(at, square.poly.len() * square.poly.len())?;
                square = square.mul(&square);
            }
        }
        result.check_finite(at)?;
        Ok(result)
    }

    fn atom(&mut self) -> Result<Value, ParseError> {
        let Some(token) = self.peek() else {
            return err(self.end, "unexpected end of equation");
        };
        let at = token.offset;
        match &token.tok {
            Tok::Number(v) => {
                let v = *v;
                self.pos += 1;
                Ok(Value::constant(v))
            }
            Tok::Open => {
                self.pos += 1;
                self.enter()?;
                let v = self.sum()?;
                self.depth -= 1;
                if !self.eat(&Tok::Close) {
                    return err(self.offset(), "expected ')'");
                }
                Ok(v)
            }
            Tok::Name(name) => {
                let name = name.clone();
                self.pos += 1;
                self.name(&name, at)
            }
            other => err(at, format!("unexpected {}", other.describe())),
        }
    }

    fn name(&mut self, name: &str, at: usize) -> Result<Value, ParseError> {
        match name {
            "x" => return Ok(Value::variable(0, 'x', at, self.origin[0])),
            "y" => return Ok(Value::variable(1, 'y', at, self.origin[1])),
            "z" => return Ok(Value::variable(2, 'z', at, self.origin[2])),
            "pi" => return Ok(Value::constant(std::f64::consts::PI)),
            _ => {}
        }
        let function = FUNCTIONS.iter().find(|(n, _)| *n == name).map(|(_, f)| *f);
        if let Some(function) = function {
            if !self.eat(&Tok::Open) {
                return err(self.offset(), format!("expected '(' after {name}"));
            }
            self.enter()?;
            let arg = self.sum()?;
            self.depth -= 1;
            if !self.eat(&Tok::Close) {
                return err(self.offset(), "expected ')'");
            }
            let Some(c) = arg.as_constant() else {
                let (var, var_at) = arg.first_variable.unwrap_or(('?', at));
                return err(var_at, format!("{var} inside {name} is not a polynomial"));
            };
            let v = function(c);
            if !v.is_finite() {
                return err(at, format!("{name}({c}) is not a finite real number"));
            }
            return Ok(Value::constant(v));
        }
        match self.parameters.get(name) {
            Some(&v) if v.is_finite() => Ok(Value::constant(v)),
            Some(_) => err(at, format!("parameter '{name}' is not a finite number")),
            None => err(at, format!("unknown name '{name}'")),
        }
    }
}

/// A constant function of the grammar: its name and what it computes.
type Function = (&'static str, fn(f64) -> f64);

/// The constant functions the grammar knows.
const FUNCTIONS: [Function; 7] = [
    ("sqrt", f64::sqrt),
    ("sin", f64::sin),
    ("cos", f64::cos),
    ("tan", f64::tan),
    ("exp", f64::exp),
    ("ln", f64::ln),
    ("abs", f64::abs),
];

/// Whether `name` means something to the grammar (a variable, `pi` or a function), so that it
/// cannot name a parameter.
pub fn is_reserved(name: &str) -> bool {
    matches!(name, "x" | "y" | "z" | "pi") || FUNCTIONS.iter().any(|(n, _)| *n == name)
}

fn degree_message(degree: f64) -> String {
    format!("degree {degree} is above the supported maximum {MAX_DEGREE}")
}

#[cfg(test)]
mod tests {

    #[test]
    fn expanding_about_the_surface_keeps_the_digits() {
        let none = HashMap::new();
        let far = "((x-1000)^2+y^2+z^2+0.84)^2-4*((x-1000)^2+y^2)";
        let near = "(x^2+y^2+z^2+0.84)^2-4*(x^2+y^2)";
        let about = parse_equation_about(far, &none, [1000.0, 0.0, 0.0]).expect("parses");
        assert_eq!(about, parse_equation(near, &none).expect("parses"));
        // Expanded about the world origin the same surface has terms of 1e12.
        let world = parse_equation(far, &none).expect("parses");
        assert!(world.max_abs_coefficient() > 1e11);
    }
    use super::*;
    use proptest::prelude::*;

    fn parse(text: &str) -> Result<Polynomial, ParseError> {
        parse_equation(text, &HashMap::new())
    }

    fn coeff(p: &Polynomial, e: [u32; 3]) -> f64 {
        p.terms()
            .iter()
            .find(|t| t.exponents == e)
            .map_or(0.0, |t| t.coefficient)
    }

    #[test]
    fn expands_products_and_powers() {
        let p = parse("(x+y)^2 - 2*x*y").expect("valid");
        assert_eq!(p.terms().len(), 2);
        assert_eq!(coeff(&p, [2, 0, 0]), 1.0);
        assert_eq!(coeff(&p, [0, 2, 0]), 1.0);
        let torus = parse("(x^2+y^2+z^2+0.84)^2-4*(x^2+y^2)").expect("valid");
        assert_eq!(torus.degree(), 4);
        assert!((coeff(&torus, [0, 0, 0]) - 0.84 * 0.84).abs() < 1e-15);
        assert_eq!(coeff(&torus, [2, 2, 0]), 2.0);
    }

    #[test]
    fn numbers_whitespace_equals_unary() {
        let p = parse(" 1e-3 * x ^2 = -  y+.5*z -2.5E+1").expect("valid");
        assert_eq!(coeff(&p, [2, 0, 0]), 1e-3);
        assert_eq!(coeff(&p, [0, 1, 0]), 1.0);
        assert_eq!(coeff(&p, [0, 0, 1]), -0.5);
        assert_eq!(coeff(&p, [0, 0, 0]), 25.0);
        // Unary minus binds looser than ^: -x^2 = -(x^2).
        assert_eq!(coeff(&parse("-x^2+y").expect("valid"), [2, 0, 0]), -1.0);
        // ^ is right associative on constants: 2^3^2 = 2^9.
        assert_eq!(coeff(&parse("2^3^2*x").expect("valid"), [1, 0, 0]), 512.0);
    }

    #[test]
    fn constant_functions_and_parameters() {
        let params = HashMap::from([("a".to_string(), 0.5), ("mu".to_string(), 2.0)]);
        let p = parse_equation(
            "sqrt(4)*x + sin(pi/2)*y + mu*ln(exp(a))*z + abs(-3) + cos(0) + tan(0)",
            &params,
        )
        .expect("valid");
        assert_eq!(coeff(&p, [1, 0, 0]), 2.0);
        assert_eq!(coeff(&p, [0, 1, 0]), 1.0);
        assert!((coeff(&p, [0, 0, 1]) - 1.0).abs() < 1e-15);
        assert_eq!(coeff(&p, [0, 0, 0]), 4.0);
        assert_eq!(coeff(&parse("x/4").expect("valid"), [1, 0, 0]), 0.25);
    }

    #[test]
    fn surfer_barth_sextic_verbatim() {
        let text = "4*((a*(1+sqrt(5))/2)^2*x^2-1*y^2)*((a*(1+sqrt(5))/2)^2*y^2-1*z^2)*((a*(1+sqrt(5))/2)^2*z^2-1*x^2)-1*(1+2*(a*(1+sqrt(5))/2))*(x^2+y^2+z^2-1*1)^2";
        let params = HashMap::from([("a".to_string(), 1.0)]);
        let p = parse_equation(text, &params).expect("SURFER's Barth sextic parses");
        assert_eq!(p.degree(), 6);
        // Compare with the gallery's written-out form at a few points.
        let phi2 = 2.618_033_988_749_895;
        let g = |[x, y, z]: [f64; 3]| {
            4.0 * (phi2 * x * x - y * y) * (phi2 * y * y - z * z) * (phi2 * z * z - x * x)
                - 4.236_067_977_499_79 * (x * x + y * y + z * z - 1.0).powi(2)
        };
        for pt in [[0.1, 0.2, 0.3], [1.0, -0.5, 0.7], [-1.2, 0.9, 0.4]] {
            let (a, b) = (p.eval(pt), g(pt));
            assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()), "{a} vs {b}");
        }
    }

    #[test]
    fn expansion_work_is_bounded() {
        // The largest single power expands, and 64 of them still do.
        let power = "(x+y+z+1)^32";
        assert_eq!(parse(power).expect("valid").terms().len(), 6545);
        // 1000 of them (13 KB) are refused, early: well before the last copy is expanded.
        let many = vec![power; 1000].join("+");
        let t = std::time::Instant::now();
        let e = parse(&many).expect_err("too much work");
        assert!(e.message.contains("term operations"), "{e}");
        assert!(
            e.offset < many.len() / 5,
            "refused at {} of {}",
            e.offset,
            many.len()
        );
        // Not a timed test: a generous sanity bound, far above the ~0.1 s it takes.
        assert!(t.elapsed().as_secs() < 20, "{:?}", t.elapsed());
    }

    /// The dense product sums in the order a map keyed by exponent does: the same bits.
    #[test]
    fn products_are_the_same_bits_as_by_map() {
        let p = parse("(0.1*x+0.7*y-0.3*z+1.3)^5*(x-0.2*y*z+0.11)^3").expect("valid");
        let a = parse("(0.1*x+0.7*y-0.3*z+1.3)^5").expect("valid");
        let b = parse("(x-0.2*y*z+0.11)^3").expect("valid");
        let mut by_map: BTreeMap<[u32; 3], f64> = BTreeMap::new();
        for ta in a.terms() {
            for tb in b.terms() {
                let e = [0, 1, 2].map(|k| ta.exponents[k] + tb.exponents[k]);
                *by_map.entry(e).or_insert(0.0) += ta.coefficient * tb.coefficient;
            }
        }
        by_map.retain(|_, c| *c != 0.0);
        assert_eq!(p.terms().len(), by_map.len());
        for t in p.terms() {
            assert_eq!(
                t.coefficient.to_bits(),
                by_map[&t.exponents].to_bits(),
                "{t:?}"
            );
        }
    }

    #[test]
    fn error_messages_and_offsets() {
        let cases: &[(&str, usize, &str)] = &[
            ("x^2 + q", 6, "unknown name 'q'"),
            ("1 + sqrt(1 + x)", 13, "x inside sqrt is not a polynomial"),
            ("x^-1", 2, "exponent must be a non-negative integer"),
            ("x^1.5", 2, "exponent must be a non-negative integer"),
            ("x^y", 2, "exponent must be a non-negative integer"),
            ("x - x", 0, "the equation is the zero polynomial"),
            ("x^33", 1, "degree 33 is above the supported maximum 32"),
            (
                "x^20*y^20",
                4,
                "degree 40 is above the supported maximum 32",
            ),
            ("1/x", 2, "division by a non-constant expression"),
            ("x/(1-1)", 2, "division by zero"),
            ("x + ", 4, "unexpected end of equation"),
            ("(x + y", 6, "expected ')'"),
            ("x y", 2, "unexpected name 'y'"),
            ("x # 2", 2, "unexpected character '#'"),
            ("sqrt(-1)*x", 0, "sqrt(-1) is not a finite real number"),
            ("1e999*x", 0, "number out of range"),
            (
                "2 = 3",
                0,
                "the equation is a non-zero constant (it has no variables)",
            ),
        ];
        for &(text, offset, message) in cases {
            let e = parse(text).expect_err(text);
            assert_eq!(
                (e.offset, e.message.as_str()),
                (offset, message),
                "for {text:?}"
            );
        }
        assert_eq!(
            parse("x^2 + q").expect_err("unknown").to_string(),
            "unknown name 'q' at 6"
        );
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let text = format!("{}x{}", "(".repeat(100_000), ")".repeat(100_000));
        assert_eq!(
            parse(&text).expect_err("too deep").message,
            "expression nested too deeply"
        );
        let text = format!("{}x", "-".repeat(100_000));
        assert!(parse(&text).is_err());
        // The limit is what SECURITY.md says: 200 levels of parentheses, function calls and
        // unary operators, counted together.
        let nested = |n: usize| format!("{}x{}", "(".repeat(n), ")".repeat(n));
        assert!(parse(&nested(MAX_NESTING)).is_ok());
        assert!(parse(&nested(MAX_NESTING + 1)).is_err());
        assert!(parse(&format!("{}x", "-".repeat(MAX_NESTING))).is_ok());
        assert!(parse(&format!("{}x", "-".repeat(MAX_NESTING + 1))).is_err());
        let text = format!("x^{}1", "1^".repeat(100_000));
        assert!(parse(&text).is_err());
        let calls = |n: usize| format!("x+{}1{}", "sqrt(".repeat(n), ")".repeat(n));
        assert!(parse(&calls(MAX_NESTING)).is_ok());
        assert!(parse(&calls(MAX_NESTING + 1)).is_err());
    }

    #[test]
    fn display_round_trips() {
        let p = parse("(0.1*x - 3*y + z/7)^3 + x*y*z - 1e-5").expect("valid");
        let q = parse(&p.to_string()).expect("printed form parses");
        assert_eq!(p, q);
    }

    const VALID: &[&str] = &[
        "x^2+y^2+z^2-1",
        "(x^2+y^2+z^2+0.84)^2-4*(x^2+y^2)",
        "4*(x^2+y^2+z^2)+16*x*y*z-1",
        "x^2-y^2*z",
        "(2*x^2+y^2+z^2-1)^3-0.1*x^2*z^3-y^2*z^3",
        "1.2*x^2+1.2*z^2-5*(y+0.5)^3*(0.5-y)^3",
        "sqrt(2)*x^3 = y/3 + cos(pi)*z",
    ];

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn random_strings_never_panic(s in "[ -~]{0,40}") {
            let _ = parse(&s);
        }

        #[test]
        fn random_unicode_never_panics(s in "\\PC{0,30}") {
            let _ = parse(&s);
        }

        #[test]
        fn mutated_equations_never_panic(
            which in 0..VALID.len(),
            edits in proptest::collection::vec((0usize..200, 0usize..4, "[-+*/^()=.,0-9xyzpe ]"), 1..6),
        ) {
            let mut s: Vec<char> = VALID[which].chars().collect();
            for (at, kind, insert) in edits {
                let at = at % (s.len() + 1);
                let c = insert.chars().next().unwrap_or(' ');
                match kind {
                    0 if at < s.len() => { s.remove(at); }
                    1 => s.insert(at, c),
                    2 if at < s.len() => s[at] = c,
                    _ => { let tail: Vec<char> = s[at..].to_vec(); s.extend(tail); }
                }
            }
            let text: String = s.into_iter().collect();
            match parse(&text) {
                Ok(p) => prop_assert!(p.degree() >= 1 && p.degree() <= MAX_DEGREE),
                Err(e) => prop_assert!(e.offset <= text.len()),
            }
        }
    }
}
