//! Printing a closure as OSL's `printf("%s", closure)` does (`print_closure` and
//! `print_component` in `src/liboslexec/closure.cpp`):
//!
//! ```text
//! (0.25, 0.25, 0.25) * diffuse ((0, 0, 1), "label", "second")
//! <TAB>+ (0.5, 0.5, 0.5) * transparent ()
//! ```
//!
//! * one line per component, in tree order (an `add`'s left operand first), the lines joined
//!   by `"\n\t+ "`; a NULL closure prints nothing;
//! * the weight printed is the product of every `mul` above the component and its own weight;
//! * `name (` then every registered parameter, `", "`-separated: the positionals, then every
//!   declared keyword as `"key", value` (unset ones print their zero value, since OSL zero-fills
//!   the parameter struct and prints all registered parameters), then `)`;
//! * floats print as C++ `ostream << float` does (`%g`, 6 significant digits), triples as
//!   `(x, y, z)`, ints in decimal, strings in double quotes without escaping, closure
//!   parameters (`layer`) as a nested closure with a fresh weight of one.
//!
//! Nested closure parameters more than 64 deep print as `...` rather than risk the stack, and a
//! tree of more than 2^20 nodes (only reachable by sharing, e.g. `c = c + c` in a loop) ends
//! in `...` too.

use std::fmt::Write;

use glam::Vec3;

use super::arena::{ClosureArena, ClosureArg, ClosureRef, NodeView};
use super::registry::ClosureRegistry;

const MAX_NESTING: u32 = 64;
/// Node visits per printed closure: a `c = c + c` loop denotes an exponentially large tree.
const MAX_VISITS: usize = 1 << 20;

impl ClosureArena {
    /// `c` in OSL's printf `%s` format.
    pub fn describe(&self, c: ClosureRef, registry: &ClosureRegistry) -> String {
        let mut s = String::new();
        self.describe_into(c, registry, &mut s);
        s
    }

    /// Appends `c` in OSL's printf `%s` format to `out`.
    pub fn describe_into(&self, c: ClosureRef, registry: &ClosureRegistry, out: &mut String) {
        self.print_closure(c, registry, out, 0);
    }

    fn print_closure(&self, c: ClosureRef, reg: &ClosureRegistry, out: &mut String, depth: u32) {
        if depth > MAX_NESTING {
            out.push_str("...");
            return;
        }
        let mut first = true;
        let mut stack = vec![(c, Vec3::ONE)];
        let mut visits = 0usize;
        while let Some((r, w)) = stack.pop() {
            visits += 1;
            if visits > MAX_VISITS {
                out.push_str(if first { "..." } else { "\n\t+ ..." });
                return;
            }
            match self.node(r) {
                None => {}
                Some(NodeView::Mul { weight, child }) => stack.push((child, weight * w)),
                Some(NodeView::Add { a, b }) => {
                    stack.push((b, w));
                    stack.push((a, w));
                }
                Some(NodeView::Component {
                    id,
                    weight,
                    args,
                    keywords,
                    ..
                }) => {
                    if !first {
                        out.push_str("\n\t+ ");
                    }
                    first = false;
                    write_triple(out, w * weight);
                    out.push_str(" * ");
                    let Some(decl) = reg.get(id) else {
                        let _ = write!(out, "unknown#{} ()", id.0);
                        continue;
                    };
                    out.push_str(decl.name);
                    out.push_str(" (");
                    let mut sep = "";
                    for a in args {
                        out.push_str(sep);
                        sep = ", ";
                        self.print_value(a, reg, out, depth);
                    }
                    for (a, &(key, _)) in keywords.iter().zip(decl.keywords) {
                        out.push_str(sep);
                        sep = ", ";
                        out.push('"');
                        out.push_str(key);
                        out.push_str("\", ");
                        self.print_value(a, reg, out, depth);
                    }
                    out.push(')');
                }
            }
        }
    }

    fn print_value(&self, a: &ClosureArg, reg: &ClosureRegistry, out: &mut String, depth: u32) {
        match a {
            ClosureArg::Float(f) => write_g(out, f64::from(*f)),
            ClosureArg::Int(i) => {
                let _ = write!(out, "{i}");
            }
            ClosureArg::Triple(v) => write_triple(out, *v),
            ClosureArg::Str(s) => {
                out.push('"');
                out.push_str(s);
                out.push('"');
            }
            ClosureArg::Closure(c) => self.print_closure(*c, reg, out, depth + 1),
        }
    }
}

fn write_triple(out: &mut String, v: Vec3) {
    out.push('(');
    write_g(out, f64::from(v.x));
    out.push_str(", ");
    write_g(out, f64::from(v.y));
    out.push_str(", ");
    write_g(out, f64::from(v.z));
    out.push(')');
}

/// C's `%g` with the default precision of 6, which is what `std::ostream << float` produces
/// in the classic locale: `%e` style when the decimal exponent is < -4 or >= 6, `%f` style
/// otherwise, trailing zeros (and a trailing point) removed, exponent with a sign and at least
/// two digits.
pub fn write_g(out: &mut String, x: f64) {
    const P: i32 = 6;
    if x.is_nan() {
        out.push_str(if x.is_sign_negative() { "-nan" } else { "nan" });
        return;
    }
    if x.is_infinite() {
        out.push_str(if x < 0.0 { "-inf" } else { "inf" });
        return;
    }
    if x == 0.0 {
        out.push_str(if x.is_sign_negative() { "-0" } else { "0" });
        return;
    }
    // The exponent %e would print, after rounding to P significant digits.
    let e = format!("{:.*e}", (P - 1) as usize, x);
    let (mant, exp) = e.split_once('e').unwrap_or((&e, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if !(-4..P).contains(&exp) {
        out.push_str(strip_zeros(mant));
        let _ = write!(
            out,
            "e{}{:02}",
            if exp < 0 { '-' } else { '+' },
            exp.unsigned_abs()
        );
    } else {
        let f = format!("{:.*}", (P - 1 - exp) as usize, x);
        out.push_str(strip_zeros(&f));
    }
}

fn strip_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}
