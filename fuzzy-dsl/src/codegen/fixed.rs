//! Fixed-point Rust (`q15`, `q31`) for grid systems: the integer scheme of
//! [`crate::emit_c::fixed`] (same scaling, same tables, same error bound; the same outputs:
//! closed-form centroids with max aggregation and min or product implication or with sum
//! aggregation, Sugeno weighted average and sum, each output with its own operators), as a
//! Rust module per system, for MCUs without an FPU. `fuzzy_macros::fuzzy_fixed!("file.fz", q15)` puts
//! it into a crate.
//!
//! For a system `S` with inputs `a, b` and outputs `u, v` the module `S` has
//! `pub struct Output { pub u: i16, pub v: i16 }` (`i32` for q31), `pub fn infer(a: i16,
//! b: i16) -> Output`, `DEFAULT`, and the scaling constants `INPUT_SCALING` /
//! `OUTPUT_SCALING` (`(mid, hw)` per variable: an integer `q` stands for
//! `mid + hw * q / 2^B`) and `ERROR_BOUNDS` (per output, in output units; `None` where a cell
//! has no rule for the output).

use crate::emit_c::fixed::{fixed_plan, norm, weighted, FPiece, Fx};
use crate::emit_c::{corner_terms, prepare, refusal, EmitCError, Number};
use crate::model::*;
use proc_macro2::TokenStream;
use std::fmt::Write as _;

/// The fixed-point module of every system of `model`, or the first system it cannot handle.
pub fn generate(model: &Model, number: Number) -> Result<TokenStream, EmitCError> {
    let mut text = String::new();
    for sys in &model.systems {
        text.push_str(&system_text(sys, number)?);
    }
    Ok(text.parse().expect("the fixed-point generator writes valid Rust"))
}

/// An `f64` as Rust source (`f64` literal).
fn flit(x: f64) -> String {
    format!("{x:?}f64")
}

/// The Rust text of one system.
fn system_text(sys: &System, number: Number) -> Result<String, EmitCError> {
    let (grid, plans) = prepare(sys, number)?;
    let plan = fixed_plan(sys, &grid, &plans, number).map_err(|why| refusal(sys, number, why))?;
    let fx = Fx::of(number);
    let (io, uty, ity) = if number == Number::Q15 {
        ("i16", "u32", "i32")
    } else {
        ("i32", "u64", "i64")
    };
    let one = 1u64 << fx.f;
    let half_f = one / 2;
    let top = 1i64 << fx.b;
    let n = grid.m.len();
    let nc = grid.corners();
    let mut s = String::new();
    let name = &sys.name;
    let _ = writeln!(
        s,
        "#[doc = \" Fuzzy system `{name}` in fixed point ({}): integer-only, see `fuzzy_dsl::emit_c::fixed` for the scaling and the error bound.\"]\n#[allow(non_snake_case, non_upper_case_globals, dead_code, clippy::all)]\npub mod {name} {{",
        number.name()
    );
    let fields: Vec<String> = sys
        .outputs
        .iter()
        .map(|o| format!("pub {}: {io}", o.var.name))
        .collect();
    let _ = writeln!(
        s,
        "#[doc = \" The crisp outputs, scaled as `OUTPUT_SCALING` says.\"]\n#[derive(Debug, Clone, Copy, PartialEq, Eq)]\npub struct Output {{ {} }}",
        fields.join(", ")
    );
    let scaling = |u: Universe| format!("({}, {})", flit(0.5 * (u.lo + u.hi)), flit(0.5 * (u.hi - u.lo)));
    let ins: Vec<String> = sys.inputs.iter().map(|v| scaling(v.universe)).collect();
    let outs: Vec<String> = sys.outputs.iter().map(|o| scaling(o.var.universe)).collect();
    let bounds: Vec<String> = plan
        .outputs
        .iter()
        .map(|o| match o {
            Some(o) => o.bound.map_or("None".into(), |b| format!("Some({})", flit(b))),
            None => "Some(0.0f64)".into(),
        })
        .collect();
    let _ = writeln!(
        s,
        "#[doc = \" `(mid, hw)` of each input: the integer `q` stands for `mid + hw * q / 2^{b}`.\"]\npub const INPUT_SCALING: [(f64, f64); {ni}] = [{ins}];\n#[doc = \" `(mid, hw)` of each output.\"]\npub const OUTPUT_SCALING: [(f64, f64); {no}] = [{outs}];\n#[doc = \" The stated error bound of each output against the exact result, in output units (`None`: a cell has no rule for it).\"]\npub const ERROR_BOUNDS: [Option<f64>; {no}] = [{bounds}];",
        b = fx.b,
        ni = sys.inputs.len(),
        no = sys.outputs.len(),
        ins = ins.join(", "),
        outs = outs.join(", "),
        bounds = bounds.join(", ")
    );
    let defaults: Vec<(String, i64)> = sys
        .outputs
        .iter()
        .map(|o| {
            let q = norm(o.var.universe, o.default, fx.b)
                .round()
                .clamp(-(top as f64), (top - 1) as f64) as i64;
            (o.var.name.clone(), q)
        })
        .collect();
    let dv: Vec<String> = defaults.iter().map(|(n, q)| format!("{n}: {q}")).collect();
    let _ = writeln!(
        s,
        "#[doc = \" Each output's default (its value when no rule fires).\"]\npub const DEFAULT: Output = Output {{ {} }};",
        dv.join(", ")
    );
    let _ = writeln!(
        s,
        "#[inline(always)] fn fz_min(a: {uty}, b: {uty}) -> {uty} {{ if a < b {{ a }} else {{ b }} }}\n#[inline(always)] fn fz_max(a: {uty}, b: {uty}) -> {uty} {{ if a > b {{ a }} else {{ b }} }}\n#[inline(always)] fn fz_mul(a: {uty}, b: {uty}) -> {uty} {{ (a * b + {half_f}) >> {f} }}",
        f = fx.f
    );
    let _ = writeln!(
        s,
        "#[inline(always)]\nfn fz_centroid(mut area: i64, mut moment: i64, pre: u32, dflt: {io}) -> {io} {{\n    if pre > 0 {{\n        let h = 1i64 << (pre - 1);\n        area = (area + h) >> pre;\n        moment = if moment >= 0 {{ (moment + h) >> pre }} else {{ -((-moment + h) >> pre) }};\n    }}\n    if area <= 0 {{ return dflt; }}\n    let num = moment * (1i64 << {b});\n    let q = (2 * num + if num >= 0 {{ area }} else {{ -area }}) / (2 * area);\n    (if q > {max} {{ {max} }} else if q < {min} {{ {min} }} else {{ q }}) as {io}\n}}",
        b = fx.b,
        max = top - 1,
        min = -top
    );
    let sat = format!(
        "(if q > {max} {{ {max} }} else if q < {min} {{ {min} }} else {{ q }}) as {io}",
        max = top - 1,
        min = -top
    );
    let _ = writeln!(
        s,
        "#[inline(always)]\nfn fz_rshift(v: i64, s: u32) -> i64 {{ let h = 1i64 << (s - 1); if v >= 0 {{ (v + h) >> s }} else {{ -((-v + h) >> s) }} }}\n#[inline(always)]\nfn fz_wavg(num: i64, den: i64, g: i32, dflt: {io}) -> {io} {{\n    if den <= 0 {{ return dflt; }}\n    let d = if g > 0 {{ den * (1i64 << g) }} else {{ den }};\n    let mut q = (2 * num + if num >= 0 {{ d }} else {{ -d }}) / (2 * d);\n    if g < 0 {{ q *= 1i64 << -g; }}\n    {sat}\n}}\n#[inline(always)]\nfn fz_wsum(num: i64, den: i64, off: i64, s: u32, dflt: {io}) -> {io} {{\n    if den <= 0 {{ return dflt; }}\n    let q = fz_rshift(num + off, s);\n    {sat}\n}}"
    );
    // Inputs.
    let mut fire = String::new();
    for (i, (v, p)) in sys.inputs.iter().zip(&plan.inputs).enumerate() {
        let a = &v.name;
        let list = |v: Vec<String>| v.join(", ");
        let _ = writeln!(
            s,
            "const IN_{a}_T: [{ity}; {m}] = [{}];\nconst IN_{a}_R: [{uty}; {m}] = [{}];\nconst IN_{a}_O: [{uty}; {m}] = [{}];",
            list(p.t.iter().map(|x| x.to_string()).collect()),
            list(p.r.iter().map(|x| x.to_string()).collect()),
            list(p.o.iter().map(|x| x.to_string()).collect()),
            m = p.t.len()
        );
        let cmps: Vec<String> = p.t[1..].iter().map(|&t| format!("(fz_x{i} >= {t}) as usize")).collect();
        let k = if cmps.is_empty() {
            "0usize".to_string()
        } else {
            cmps.join(" + ")
        };
        let _ = writeln!(
            fire,
            "let fz_x{i} = {a} as {ity};\nlet fz_k{i} = {k};\nlet fz_u = (((fz_x{i} - IN_{a}_T[fz_k{i}]) as {uty}) * IN_{a}_R[fz_k{i}] + IN_{a}_O[fz_k{i}] + {h}) >> {sh};\nlet fz_u = if fz_u > {one} {{ {one} }} else {{ fz_u }};\nlet fz_m{i}: [{uty}; 2] = [{one} - fz_u, fz_u];",
            h = 1u64 << (p.s - 1),
            sh = p.s
        );
    }
    let base: Vec<String> = (0..n).map(|i| format!("fz_k{i} * {}", grid.strides[i])).collect();
    let strengths: Vec<String> = (0..nc)
        .map(|j| {
            let terms: Vec<String> = corner_terms(&grid, j)
                .into_iter()
                .map(|(i, b)| format!("fz_m{i}[{b}]"))
                .collect();
            let op = if sys.ops.and == AndOp::Min { "fz_min" } else { "fz_mul" };
            terms[1..]
                .iter()
                .fold(terms[0].clone(), |acc, t| format!("{op}({acc}, {t})"))
        })
        .collect();
    let _ = writeln!(
        fire,
        "let fz_base = {};\nlet fz_s: [{uty}; {nc}] = [{}];\nlet fz_xs: [i64; {n}] = [{}];",
        base.join(" + "),
        strengths.join(", "),
        (0..n).map(|i| format!("fz_x{i} as i64")).collect::<Vec<_>>().join(", ")
    );
    // Outputs.
    let mut fns = String::new();
    for (o, out) in sys.outputs.iter().enumerate() {
        let oname = &out.var.name;
        let _ = writeln!(
            fns,
            "#[inline(always)]\n#[allow(unused_variables)]\nfn out_{oname}(base: usize, s: &[{uty}; {nc}], x: &[i64; {n}]) -> {io} {{"
        );
        let Some(of) = &plan.outputs[o] else {
            let _ = writeln!(fns, "DEFAULT.{oname}\n}}");
            continue;
        };
        let cells = &grid.by_output[o];
        let nt = out.var.terms.len();
        let tv: Vec<String> = cells.iter().map(|c| c.map_or(nt, |(t, _)| t).to_string()).collect();
        let cty = if nt < 256 { "u8" } else { "u16" };
        let _ = writeln!(
            s,
            "static OUT_{oname}_TERM: [{cty}; {}] = [{}];",
            cells.len(),
            tv.join(", ")
        );
        let weighted = weighted(sys, &grid, o);
        if weighted {
            let wv: Vec<String> = cells
                .iter()
                .map(|c| ((c.map_or(0.0, |(_, w)| w) * one as f64).round() as u64).to_string())
                .collect();
            let _ = writeln!(
                s,
                "static OUT_{oname}_WEIGHT: [{uty}; {}] = [{}];",
                cells.len(),
                wv.join(", ")
            );
        }
        let corner = |j: usize| -> (String, String) {
            let cell = format!("base + {}", grid.offset(j));
            let st = if weighted {
                format!("fz_mul(s[{j}], OUT_{oname}_WEIGHT[{cell}])")
            } else {
                format!("s[{j}]")
            };
            (format!("OUT_{oname}_TERM[{cell}] as usize"), st)
        };
        let pa = |w: &str| format!("(({w}) * ({} - ({w})) + {half_f}) >> {}", 2 * one, fx.f);
        let psm = |w: &str| {
            format!(
                "(({w}) * ({} - ((({w}) * ({w}) + {half_f}) >> {f})) + {half_f}) >> {f}",
                3 * one,
                f = fx.f
            )
        };
        if let Some(sg) = &of.sugeno {
            let i64s = |v: &[i64]| v.iter().map(|x| format!("{x}i64")).collect::<Vec<_>>().join(", ");
            let _ = writeln!(s, "static OUT_{oname}_K0: [i64; {}] = [{}];", sg.k0.len(), i64s(&sg.k0));
            if let Some(k) = &sg.k {
                let rows: Vec<String> = k.iter().map(|r| format!("[{}]", i64s(r))).collect();
                let _ = writeln!(
                    s,
                    "static OUT_{oname}_K: [[i64; {n}]; {}] = [{}];",
                    k.len(),
                    rows.join(", ")
                );
            }
            fns.push_str("let mut num = 0i64;\nlet mut den = 0i64;\n");
            for j in 0..nc {
                let (t, st) = corner(j);
                let z = if sg.k.is_some() {
                    let terms: String = (0..n).map(|i| format!(" + OUT_{oname}_K[t][{i}] * x[{i}]")).collect();
                    format!("fz_rshift(OUT_{oname}_K0[t]{terms}, {})", sg.shift)
                } else {
                    format!("OUT_{oname}_K0[t]")
                };
                let _ = writeln!(
                    fns,
                    "let t = {t};\nlet w = ({st}) as i64;\nlet z = {z};\nnum += w * z;\nden += w;"
                );
            }
            if sg.average {
                let _ = writeln!(fns, "fz_wavg(num, den, {}, DEFAULT.{oname})\n}}", sg.g);
            } else {
                let _ = writeln!(
                    fns,
                    "fz_wsum(num, den, {}i64, {}, DEFAULT.{oname})\n}}",
                    sg.offset,
                    fx.f as i32 + sg.g
                );
            }
            continue;
        }
        if let Some((ka, km, ks)) = &of.sum {
            let tab = |sx: &str, v: &[i64]| {
                let vs: Vec<String> = v.iter().map(|x| x.to_string()).collect();
                format!("static OUT_{oname}_{sx}: [i64; {}] = [{}];\n", v.len(), vs.join(", "))
            };
            s.push_str(&tab("AREA", ka));
            s.push_str(&tab("MOMENT", km));
            let min_imp = of.imp == Implication::Min;
            if min_imp {
                s.push_str(&tab("SKEW", ks));
            }
            fns.push_str("let mut area = 0i64;\nlet mut moment = 0i64;\n");
            for j in 0..nc {
                let (t, st) = corner(j);
                let _ = writeln!(fns, "let t = {t};\nlet w = {st};");
                if min_imp {
                    let _ = writeln!(
                        fns,
                        "let a = ({}) as i64;\narea += OUT_{oname}_AREA[t] * a;\nmoment += OUT_{oname}_MOMENT[t] * a + OUT_{oname}_SKEW[t] * (({}) as i64);",
                        pa("w"),
                        psm("w")
                    );
                } else {
                    let _ = writeln!(
                        fns,
                        "area += OUT_{oname}_AREA[t] * (w as i64);\nmoment += OUT_{oname}_MOMENT[t] * (w as i64);"
                    );
                }
            }
        } else {
            let _ = writeln!(fns, "let mut l = [0{uty}; {}];", nt + 1);
            for j in 0..nc {
                let (t, st) = corner(j);
                let _ = writeln!(fns, "let t = {t};\nl[t] = fz_max(l[t], {st});");
            }
            let mut used = std::collections::BTreeSet::new();
            for (_, p) in of.area.iter().chain(&of.moment) {
                used.insert(*p);
            }
            let mut pairs = std::collections::BTreeSet::new();
            for p in &used {
                if let FPiece::R(k) | FPiece::Rt(k) = p {
                    if pairs.insert(*k) {
                        // The pair's one division: t = l_k / (l_k + l_k+1), rounded.
                        let _ = writeln!(
                            fns,
                            "let ts{k} = l[{k}] + l[{k1}];\nlet tt{k}: {uty} = if ts{k} > 0 {{ ((l[{k}] << {f}) + (ts{k} >> 1)) / ts{k} }} else {{ 0 }};\nlet rr{k} = fz_mul(l[{k1}], tt{k});",
                            k1 = k + 1,
                            f = fx.f
                        );
                    }
                }
                let _ = match p {
                    FPiece::A(j) => writeln!(fns, "let a{j} = ({}) as i64;", pa(&format!("l[{j}]"))),
                    FPiece::Sm(j) => writeln!(fns, "let sm{j} = ({}) as i64;", psm(&format!("l[{j}]"))),
                    FPiece::C(k) => writeln!(
                        fns,
                        "let cc{k} = fz_min(fz_min(l[{k}], l[{}]), {half_f});\nlet c{k} = ((cc{k} * ({one} - cc{k}) + {half_f}) >> {}) as i64;",
                        k + 1,
                        fx.f
                    ),
                    FPiece::L(j) => writeln!(fns, "let l{j} = l[{j}] as i64;"),
                    FPiece::R(k) => writeln!(fns, "let r{k} = rr{k} as i64;"),
                    FPiece::Rt(k) => writeln!(fns, "let rt{k} = fz_mul(rr{k}, tt{k}) as i64;"),
                };
            }
            let pname = |p: &FPiece| match p {
                FPiece::A(j) => format!("a{j}"),
                FPiece::Sm(j) => format!("sm{j}"),
                FPiece::C(k) => format!("c{k}"),
                FPiece::L(j) => format!("l{j}"),
                FPiece::R(k) => format!("r{k}"),
                FPiece::Rt(k) => format!("rt{k}"),
            };
            let sum = |v: &[(i64, FPiece)]| -> String {
                v.iter()
                    .map(|(k, p)| format!("({k}i64) * {}", pname(p)))
                    .collect::<Vec<_>>()
                    .join(" + ")
            };
            let _ = writeln!(fns, "let area = {};\nlet moment = {};", sum(&of.area), sum(&of.moment));
        }
        let _ = writeln!(fns, "fz_centroid(area, moment, {}, DEFAULT.{oname})\n}}", of.pre);
    }
    let params: Vec<String> = sys.inputs.iter().map(|v| format!("{}: {io}", v.name)).collect();
    let calls: Vec<String> = sys
        .outputs
        .iter()
        .map(|o| format!("{0}: out_{0}(fz_base, &fz_s, &fz_xs)", o.var.name))
        .collect();
    let _ = writeln!(
        s,
        "#[doc = \" Every output at the given inputs (integer-only).\"]\n#[inline]\npub fn infer({}) -> Output {{\n{fire}Output {{ {} }}\n}}\n{fns}}}",
        params.join(", "),
        calls.join(", ")
    );
    Ok(s)
}

/// The whole `fuzzy_fixed!("path.fz", q15)` expansion (see [`crate::codegen::expand`] for
/// the arguments); a system the scheme cannot handle is a `compile_error!` at the path.
pub fn expand(
    written: &str,
    full: &str,
    contents: std::io::Result<Vec<u8>>,
    span: proc_macro2::Span,
    number: Number,
) -> TokenStream {
    let bytes = match contents {
        Ok(b) => b,
        Err(e) => {
            let msg = format!("cannot read `{written}`: {e}");
            return quote::quote_spanned!(span=> ::core::compile_error!(#msg););
        }
    };
    let mut lit = proc_macro2::Literal::string(full);
    lit.set_span(span);
    let include = quote::quote!(
        const _: &[u8] = include_bytes!(#lit);
    );
    let loaded = match crate::interop::Format::from_path(written) {
        Some(format) => crate::interop::load_as(format, written, &bytes, Default::default()),
        None => crate::load_bytes(written, &bytes),
    };
    let msg = match loaded {
        Ok((model, _)) => match generate(&model, number) {
            Ok(code) => return quote::quote!(#include #code),
            Err(e) => e.to_string(),
        },
        Err(diags) => super::error_message(&diags),
    };
    quote::quote_spanned!(span=> #include ::core::compile_error!(#msg);)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_controller_tokenizes_and_a_general_system_is_refused() {
        let src = include_str!("../../rules/self_tuning.fz");
        let (model, _) = crate::load("self_tuning.fz", src).unwrap();
        let code = generate(&model, Number::Q15).unwrap().to_string();
        assert!(code.contains("pub fn infer (e : i16 , de : i16) -> Output"), "{code}");
        let (model, _) = crate::load(
            "t.fz",
            "system s { input a in [0, 1] { p = gaussian(0.5, 0.1) }\n output y in [0, 1] = triangles(l, h)\n if a is p then y is h }",
        )
        .unwrap();
        assert!(generate(&model, Number::Q31).is_err());
    }
}
