//! The general strategy: every membership and every rule's firing strength in straight-line
//! code, then the kernel's defuzzifiers (`::fuzzy::kernel`, the interpreter's too).

use super::{f64_lit, usize_lit, FloatType, Parts};
use crate::model::*;
use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};
use std::collections::BTreeSet;

/// A term as a `kernel::Mf` constant expression.
fn mf(shape: &Shape, ft: FloatType) -> TokenStream {
    let m = shape.to_mf();
    let (name, params, n) = m.parts();
    let name = format_ident!("{}", name);
    if let fuzzy_kernel::Mf::Pts(points) = m {
        let pairs = points.iter().map(|&(x, m)| {
            let (x, m) = (ft.lit(x), ft.lit(m));
            quote!((#x, #m))
        });
        return quote!(kernel::Mf::Pts(&[#(#pairs),*]));
    }
    if n == 0 {
        return quote!(kernel::Mf::#name);
    }
    let p = params[..n].iter().map(|&x| ft.lit(x));
    quote!(kernel::Mf::#name(#(#p),*))
}

fn mu_ident(input: usize, term: usize) -> Ident {
    format_ident!("mu_{}_{}", input, term)
}

/// The local holding the activation degree of `output is term` (a chained system).
fn degree_ident(output: usize, term: usize) -> Ident {
    format_ident!("__d_{}_{}", output, term)
}

/// A chained system's firing strengths: one `let __w<r>` per rule in
/// [`System::rule_order`], each preceded by the activation degrees it reads, folded with
/// `kernel::accumulate` from 0 over the concluding rules in source order (as the
/// interpreter folds them); each activation method other than `general` applied after its
/// block's last rule there ([`System::activation_points`]), shadowing the block's strengths
/// and setting its `__on<r>` (the other rules fire); then the strengths in rule order, and
/// whether each rule fires.
fn chained_strengths(
    sys: &System,
    strengths: &[TokenStream],
    ft: FloatType,
) -> (TokenStream, Vec<Ident>, Vec<TokenStream>) {
    let (ty, zero) = (ft.ty(), ft.zero());
    let ws: Vec<Ident> = (0..sys.rules.len()).map(|r| format_ident!("__w{}", r)).collect();
    let mut ons: Vec<TokenStream> = vec![quote!(true); sys.rules.len()];
    let points = sys.activation_points();
    let gated: BTreeSet<usize> = points.iter().flat_map(|p| p.1.clone()).collect();
    let mut body = TokenStream::new();
    let mut done = BTreeSet::new();
    for r in sys.rule_order() {
        for (o, t) in sys.rules[r].antecedent.output_reads() {
            if t >= sys.outputs.get(o).map_or(0, |out| out.var.terms.len()) || !done.insert((o, t)) {
                continue;
            }
            let agg = snorm_code(sys.output_ops(o).aggregation, quote!(kernel::SNorm));
            let mut acc = quote!(#zero);
            // The conclusion's hedges, and 0 for a rule its method did not choose, as the
            // interpreter's degree read (`System::conclusions_of`).
            for (q, h) in sys.conclusions_of(o, t) {
                let w = &ws[q];
                let w = if h.is_empty() {
                    quote!(#w)
                } else if !gated.contains(&q) {
                    hedge_chain(&h, quote!(#w))
                } else {
                    let on = &ons[q];
                    let hw = hedge_chain(&h, quote!(#w));
                    quote!((if #on { #hw } else { #zero }))
                };
                acc = quote!(kernel::accumulate(#agg, #acc, #w));
            }
            let d = degree_ident(o, t);
            body.extend(quote!(let #d: #ty = #acc;));
        }
        let (w, s) = (&ws[r], &strengths[r]);
        body.extend(quote!(let #w: #ty = #s;));
        for (_, rules, a) in points.iter().filter(|p| p.0 == r) {
            let act = activation(*a);
            let n = usize_lit(rules.len());
            let mine = &ws[rules.clone()];
            let on: Vec<Ident> = rules.clone().map(|q| format_ident!("__on{}", q)).collect();
            for (q, id) in rules.clone().zip(&on) {
                ons[q] = quote!(#id);
            }
            body.extend(quote! {
                let mut __a: [#ty; #n] = [#(#mine),*];
                let mut __o = [true; #n];
                kernel::activate(#act, &mut __a, &mut __o);
                let [#(#mine),*] = __a;
                let [#(#on),*] = __o;
            });
        }
    }
    (body, ws, ons)
}

fn collect_tests(a: &Antecedent, out: &mut BTreeSet<(usize, usize)>) {
    match a {
        Antecedent::Is { input, term } => {
            out.insert((*input, *term));
        }
        Antecedent::Output { .. } => {}
        Antecedent::Not(a) | Antecedent::Hedge(_, a) | Antecedent::HedgeFunction(_, a) => collect_tests(a, out),
        Antecedent::Any { .. } => {}
        Antecedent::And(l) | Antecedent::Or(l) => l.iter().for_each(|a| collect_tests(a, out)),
    }
}

/// The antecedent as an expression, folding as the interpreter does.
/// `norms`: the AND and OR of the rule's block ([`System::rule_norms`]).
fn antecedent(sys: &System, a: &Antecedent, ft: FloatType, norms: (AndOp, OrOp)) -> TokenStream {
    let (zero, one) = (ft.zero(), ft.one());
    match a {
        Antecedent::Is { input, term } => {
            if sys.inputs.get(*input).is_some_and(|v| *term < v.terms.len()) {
                let m = mu_ident(*input, *term);
                quote!(#m)
            } else {
                quote!(#zero)
            }
        }
        Antecedent::Output { output, term } => {
            if sys.outputs.get(*output).is_some_and(|o| *term < o.var.terms.len()) {
                let d = degree_ident(*output, *term);
                quote!(#d)
            } else {
                quote!(#zero)
            }
        }
        Antecedent::Not(a) => {
            let a = antecedent(sys, a, ft, norms);
            quote!((1.0 - #a))
        }
        Antecedent::Hedge(h, a) => {
            let a = antecedent(sys, a, ft, norms);
            hedge(*h, a)
        }
        Antecedent::HedgeFunction(h, a) => {
            let a = antecedent(sys, a, ft, norms);
            let f = format_ident!("__hedge_{}", *h);
            quote!(#f(#a))
        }
        Antecedent::Any { .. } => quote!(#one),
        Antecedent::And(list) => fold(
            list.iter().map(|p| antecedent(sys, p, ft, norms)),
            norm_fn(
                norms.0.named().map(|t| format!("{t:?}")),
                norms.0,
                quote!(kernel::TNorm),
            ),
            quote!(#one),
        ),
        Antecedent::Or(list) => fold(
            list.iter().map(|p| antecedent(sys, p, ft, norms)),
            norm_fn(
                norms.1.named().map(|s| format!("{s:?}")),
                norms.1,
                quote!(kernel::SNorm),
            ),
            quote!(#zero),
        ),
    }
}

/// What an output's core function returns when the output takes its default: the default,
/// or NaN for an output with `lock_previous` or `lock_range`, whose value is settled after
/// (see `settle` in `codegen.rs`, the interpreter's `settle`).
pub(crate) fn core_default(out: &Output, ft: FloatType) -> TokenStream {
    if out.ops.lock_previous || out.ops.lock_range {
        let t = ft.ty();
        quote!(#t::NAN)
    } else {
        ft.lit(out.default)
    }
}

/// The activation method as a `kernel::Activation` expression.
fn activation(a: Activation) -> TokenStream {
    let n = |k: u32| proc_macro2::Literal::u32_unsuffixed(k);
    match a {
        Activation::General => quote!(kernel::Activation::General),
        Activation::Proportional => quote!(kernel::Activation::Proportional),
        Activation::First { n: k, threshold } | Activation::Last { n: k, threshold } => {
            let v = format_ident!(
                "{}",
                if matches!(a, Activation::First { .. }) {
                    "First"
                } else {
                    "Last"
                }
            );
            let (k, t) = (n(k), f64_lit(threshold));
            quote!(kernel::Activation::#v { n: #k, threshold: #t })
        }
        Activation::Highest { n: k } | Activation::Lowest { n: k } => {
            let v = format_ident!(
                "{}",
                if matches!(a, Activation::Highest { .. }) {
                    "Highest"
                } else {
                    "Lowest"
                }
            );
            let k = n(k);
            quote!(kernel::Activation::#v { n: #k })
        }
        Activation::Threshold { op, threshold } => {
            let op = format_ident!("{}", format!("{op:?}"));
            let t = f64_lit(threshold);
            quote!(kernel::Activation::Threshold { op: kernel::Comparator::#op, threshold: #t })
        }
    }
}

/// `kernel::Hedge::H.apply(x)`.
fn hedge(h: Hedge, x: TokenStream) -> TokenStream {
    let h = format_ident!("{}", format!("{h:?}"));
    quote!(kernel::Hedge::#h.apply(#x))
}

/// The firing strength of rule `r` under the hedges of one of its consequents (the last
/// written first), as [`Hedges::apply`] computes it; with `gated` (an activation method
/// other than `general`), 0 when the method did not choose the rule, as the interpreter.
pub(crate) fn hedged_strength(r: usize, hedges: &Hedges, gated: bool) -> TokenStream {
    let rl = usize_lit(r);
    let h = hedge_chain(hedges, quote!(f.w[#rl]));
    if gated && !hedges.is_empty() {
        quote!((if f.on[#rl] { #h } else { 0.0 }))
    } else {
        h
    }
}

/// `x` under a conclusion's hedges, the last written first ([`Hedges::apply`]): a built-in
/// hedge through the kernel, an expression hedge through its `__hedge_<i>`.
fn hedge_chain(hedges: &Hedges, x: TokenStream) -> TokenStream {
    hedges.as_slice().iter().rev().fold(x, |x, &h| match h {
        HedgeOp::Named(h) => hedge(h, x),
        HedgeOp::Function(i) => {
            let f = format_ident!("__hedge_{}", i);
            quote!(#f(#x))
        }
    })
}

/// `norm(norm(a, b), c)...` folded left from the first part, as the kernel's `fold` (and
/// fuzzylite) computes it; `empty` when there are no parts. `norm` is the function to call
/// (`kernel::TNorm::Min.apply`, or a formula's `__norm_<i>`).
fn fold(parts: impl Iterator<Item = TokenStream>, norm: TokenStream, empty: TokenStream) -> TokenStream {
    let mut acc: Option<TokenStream> = None;
    for p in parts {
        acc = Some(match acc {
            None => p,
            Some(a) => quote!(#norm(#a, #p)),
        });
    }
    acc.unwrap_or(empty)
}

/// The function computing a norm: `PATH::Name.apply` for a named one (`name`), the
/// formula's `__norm_<i>` (see [`formula_fns`]) for a formula.
fn norm_fn<N>(name: Option<String>, norm: crate::model::Norm<N>, path: TokenStream) -> TokenStream {
    match (name, norm) {
        (_, crate::model::Norm::Function(i)) => {
            let f = format_ident!("__norm_{}", i);
            quote!(#f)
        }
        (Some(n), _) => {
            let n = format_ident!("{}", n);
            quote!(#path::#n.apply)
        }
        (None, _) => quote!(#path::Min.apply),
    }
}

/// A T-norm as a kernel argument: `PATH::Name`, or `kernel::NormFunction(__norm_<i>)`.
pub(crate) fn tnorm_code(t: AndOp, path: TokenStream) -> TokenStream {
    match t {
        crate::model::Norm::Named(n) => {
            let n = format_ident!("{}", format!("{n:?}"));
            quote!(#path::#n)
        }
        crate::model::Norm::Function(i) => {
            let f = format_ident!("__norm_{}", i);
            quote!(kernel::NormFunction(#f))
        }
    }
}

/// An S-norm as a kernel argument: `PATH::Name`, or `kernel::NormFunction(__norm_<i>)`.
pub(crate) fn snorm_code(s: OrOp, path: TokenStream) -> TokenStream {
    match s {
        crate::model::Norm::Named(n) => {
            let n = format_ident!("{}", format!("{n:?}"));
            quote!(#path::#n)
        }
        crate::model::Norm::Function(i) => {
            let f = format_ident!("__norm_{}", i);
            quote!(kernel::NormFunction(#f))
        }
    }
}

/// One function per formula of the system's norms (`fn __norm_<i>(a, b)`) and expression
/// hedges (`fn __hedge_<i>(x)`), computed as the interpreter computes them: in `f64` (the
/// `f32` values widened), rounded to `f32` for `f32` (as function terms are).
pub(crate) fn formula_fns(sys: &System, ft: FloatType) -> TokenStream {
    let t = ft.ty();
    let libm = quote!(::fuzzy::kernel::libm);
    let widen = |v: TokenStream| match ft {
        FloatType::F64 => v,
        FloatType::F32 => quote!((#v as f64)),
    };
    let round = |e: TokenStream| match ft {
        FloatType::F64 => quote!((#e)),
        FloatType::F32 => quote!(((#e) as f32)),
    };
    let mut out = TokenStream::new();
    for (i, f) in sys.norms.iter().enumerate() {
        let name = format_ident!("__norm_{}", i);
        let e = round(f.expr.emit(&libm, &[widen(quote!(__a)), widen(quote!(__b))]));
        let d = format!(" The norm `function(\"{}\")` (fuzzylite's `NormFunction`).", f.text);
        out.extend(quote! {
            #[doc = #d]
            #[allow(dead_code, unused_variables, unused_parens)]
            #[inline]
            fn #name(__a: #t, __b: #t) -> #t { #e }
        });
    }
    for (i, f) in sys.hedges.iter().enumerate() {
        let name = format_ident!("__hedge_{}", i);
        let e = round(f.expr.emit(&libm, &[widen(quote!(__x))]));
        let d = format!(" The hedge `{}` (fuzzylite's `HedgeFunction`).", f.name);
        out.extend(quote! {
            #[doc = #d]
            #[allow(dead_code, unused_variables, unused_parens)]
            #[inline]
            fn #name(__x: #t) -> #t { #e }
        });
    }
    out
}

/// Emit the code of the system.
pub(crate) fn emit(sys: &System, ft: FloatType) -> Parts {
    let t = ft.ty();
    let n = sys.inputs.len();
    let nr = sys.rules.len();
    let mut prelude = TokenStream::new();
    prelude.extend(formula_fns(sys, ft));
    let mut used = BTreeSet::new();
    for r in &sys.rules {
        collect_tests(&r.antecedent, &mut used);
    }
    for v in &sys.inputs {
        let c = format_ident!("IN_{}_TERMS", v.name);
        let nt = v.terms.len();
        let ts = v.terms.iter().map(|t| mf(&t.shape, ft));
        let d = format!(" The terms of `{}`.", v.name);
        prelude.extend(quote!(#[doc = #d] const #c: [kernel::Mf<'static, #t>; #nt] = [#(#ts),*];));
    }
    let xs: Vec<Ident> = (0..n).map(|i| format_ident!("__x{}", i)).collect();
    let mut body = TokenStream::new();
    for (i, v) in sys.inputs.iter().enumerate() {
        let x = &xs[i];
        let (lo, hi) = (ft.lit(v.universe.lo), ft.lit(v.universe.hi));
        body.extend(quote!(let #x = if #x < #lo { #lo } else if #x > #hi { #hi } else { #x };));
    }
    for &(i, t) in &used {
        let Some(v) = sys.inputs.get(i) else { continue };
        if t >= v.terms.len() {
            continue;
        }
        let m = mu_ident(i, t);
        let c = format_ident!("IN_{}_TERMS", v.name);
        let x = &xs[i];
        let tl = usize_lit(t);
        if let Shape::Function { formula, .. } = &v.terms[t].shape {
            // A membership function of the input's value over every clipped input.
            let mut scope: Vec<TokenStream> = xs.iter().map(|x| quote!(#x)).collect();
            scope.push(quote!(__m));
            let f = membership_closure(formula, scope, ft);
            body.extend(quote!(let #m = kernel::Mf::Fn(kernel::Formula(&#f)).at(#x);));
            continue;
        }
        body.extend(quote!(let #m = #c[#tl].at(#x);));
    }
    let strengths: Vec<TokenStream> = sys
        .rules
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let a = antecedent(sys, &r.antecedent, ft, sys.rule_norms(i));
            if r.weight == 1.0 {
                a
            } else {
                let w = ft.lit(r.weight);
                quote!(#a * #w)
            }
        })
        .collect::<Vec<_>>();
    let uses_x = sys.outputs.iter().enumerate().any(|(o, out)| {
        let sugeno = sys.output_ops(o).defuzzifier.is_sugeno();
        out.var.terms.iter().any(|t| match t.shape {
            Shape::Linear { .. } => sugeno,
            Shape::Function { .. } => true,
            _ => false,
        })
    });
    let (xfield, xinit) = if uses_x {
        (
            quote!(/// The clipped inputs.
            x: [#t; #n],),
            quote!(x: [#(#xs),*],),
        )
    } else {
        (TokenStream::new(), TokenStream::new())
    };
    let mut chained_on = None;
    let strengths: Vec<TokenStream> = if sys.reads_outputs() {
        let (lets, ws, ons) = chained_strengths(sys, &strengths, ft);
        body.extend(lets);
        chained_on = Some(ons);
        ws.iter().map(|w| quote!(#w)).collect()
    } else {
        strengths
    };
    let fired = if !sys.gated() {
        body.extend(quote! {
            __Fired { #xinit w: [#(#strengths),*] }
        });
        quote!({
            #xfield
            /// The firing strength of every rule, weight included, in rule order.
            w: [#t; #nr],
        })
    } else {
        if let Some(ons) = chained_on {
            // The activation methods are applied already, among the rules (see
            // `chained_strengths`).
            body.extend(quote! {
                __Fired { #xinit w: [#(#strengths),*], on: [#(#ons),*] }
            });
        } else if sys.has_blocks() {
            // Each block's activation method on its rules (the others fire).
            let acts = sys
                .activations()
                .into_iter()
                .filter(|(_, a)| *a != Activation::General)
                .map(|(rules, a)| {
                    let act = activation(a);
                    let (lo, hi) = (usize_lit(rules.start), usize_lit(rules.end));
                    quote!(kernel::activate(#act, &mut w[#lo..#hi], &mut on[#lo..#hi]);)
                });
            body.extend(quote! {
                let mut w = [#(#strengths),*];
                let mut on = [true; #nr];
                #(#acts)*
                __Fired { #xinit w, on }
            });
        } else {
            let act = activation(sys.ops.activation);
            body.extend(quote! {
                let mut w = [#(#strengths),*];
                let mut on = [false; #nr];
                kernel::activate(#act, &mut w, &mut on);
                __Fired { #xinit w, on }
            });
        }
        quote!({
            #xfield
            /// The firing strength of every rule, weight included, after the activation
            /// method (0 for a rule it does not choose), in rule order.
            w: [#t; #nr],
            /// Whether the activation method chose each rule.
            on: [bool; #nr],
        })
    };
    let mut outputs = Vec::new();
    for (o, out) in sys.outputs.iter().enumerate() {
        let (p, f) = output(sys, o, out, ft);
        prelude.extend(p);
        outputs.push(f);
    }
    let _ = &prelude;
    Parts {
        prelude,
        fired,
        fire: body,
        outputs,
        needs_rt: true,
    }
}

/// `(rule, term, hedges)` of every consequent on output `o`, in rule order.
fn consequents(sys: &System, o: usize) -> Vec<(usize, usize, Hedges)> {
    let nt = sys.outputs[o].var.terms.len();
    let mut v = Vec::new();
    for (r, rule) in sys.rules.iter().enumerate() {
        for c in &rule.consequents {
            if c.output == o && c.term < nt {
                v.push((r, c.term, c.hedges));
            }
        }
    }
    v
}

fn output(sys: &System, o: usize, out: &Output, ft: FloatType) -> (TokenStream, TokenStream) {
    let (t, zero) = (ft.ty(), ft.zero());
    let gated = sys.gated();
    let name = &out.var.name;
    let fname = format_ident!("__out_{}", name);
    let default = core_default(out, ft);
    let cons = consequents(sys, o);
    let ops = sys.output_ops(o);
    let terms = &out.var.terms;
    let all_sugeno = terms.iter().all(|t| t.shape.is_sugeno());
    let any_sugeno = terms.iter().any(|t| t.shape.is_sugeno());
    // The earlier outputs its formulas read, passed by the caller (settled values).
    let reads = sys.formula_reads(o);
    let params: Vec<Ident> = reads.iter().map(|&j| earlier_ident(sys, j)).collect();
    let earlier = earlier_vars(sys, &reads);
    if (sys.is_tsukamoto(o) || (sys.is_inverse_tsukamoto(o) && !any_sugeno)) && !cons.is_empty() {
        return tsukamoto_output(sys, o, out, &cons, (&params, &earlier), ft);
    }
    let invalid = if sys.is_inverse_tsukamoto(o) {
        true
    } else if ops.defuzzifier.is_sugeno() {
        !all_sugeno
    } else {
        any_sugeno
    };
    if invalid || cons.is_empty() {
        let unused = params.iter().map(|_| quote!(, _: #t));
        let f = quote!(#[inline(always)] fn #fname(_f: &__Fired #(#unused)*) -> #t { #default });
        return (TokenStream::new(), f);
    }
    if ops.defuzzifier.is_sugeno() {
        let n_in = sys.inputs.len();
        let value = |t: usize| match &terms[t].shape {
            Shape::Singleton { x } => ft.lit(*x),
            Shape::Constant { c } => ft.lit(*c),
            Shape::Linear { coeffs } => {
                let parts = (0..n_in.min(coeffs.len())).map(|i| {
                    let c = ft.lit(coeffs[i]);
                    let il = usize_lit(i);
                    quote!(+ #c * f.x[#il])
                });
                let k = ft.lit(coeffs.get(n_in).copied().unwrap_or(0.0));
                quote!((0.0 #(#parts)* + #k))
            }
            Shape::Function { formula, .. } => function_value(formula, n_in, &earlier, ft),
            _ => {
                let ty = ft.ty();
                quote!(#ty::NAN)
            }
        };
        let mut steps = TokenStream::new();
        match sys.sugeno_aggregation(o) {
            // Each rule's activation on its own: Σ w_r z_r (the code as before grouping).
            None => {
                for &(r, t, ref h) in &cons {
                    let w = hedged_strength(r, h, gated);
                    let z = value(t);
                    steps.extend(quote! {
                        let w = #w;
                        if w > 0.0 {
                            sw += w;
                            swz += w * #z;
                        }
                    });
                }
            }
            // The activations of each term grouped with `kernel::accumulate` first (the
            // interpreter's `sugeno_grouped`), the terms in order of first conclusion.
            Some(agg) => {
                let agg = snorm_code(agg, quote!(kernel::SNorm));
                let mut order: Vec<usize> = Vec::new();
                for &(_, t, _) in &cons {
                    if !order.contains(&t) {
                        order.push(t);
                    }
                }
                for &t in &order {
                    let mut acc = quote!(#zero);
                    for &(r, _, ref h) in cons.iter().filter(|&&(_, u, _)| u == t) {
                        let w = hedged_strength(r, h, gated);
                        acc = quote!(kernel::accumulate(#agg, #acc, #w));
                    }
                    let z = value(t);
                    steps.extend(quote! {
                        let w = #acc;
                        if w > 0.0 {
                            sw += w;
                            swz += w * #z;
                        }
                    });
                }
            }
        }
        let result = if ops.defuzzifier == Defuzzifier::WeightedAverage {
            quote!(swz / sw)
        } else {
            quote!(swz)
        };
        let f = quote! {
            #[inline(always)]
            fn #fname(f: &__Fired #(, #params: #t)*) -> #t {
                let (mut sw, mut swz) = (#zero, #zero);
                #steps
                if !(sw > 0.0) {
                    return #default;
                }
                let v = #result;
                if v.is_finite() { v } else { #default }
            }
        };
        return (TokenStream::new(), f);
    }
    let nt = terms.len();
    let (sets, k) = if ops.aggregation == Aggregation::Max {
        let mut s = quote!(let mut l = [#zero; #nt];);
        for &(r, t, ref h) in &cons {
            let tl = usize_lit(t);
            let w = hedged_strength(r, h, gated);
            if h.is_empty() {
                s.extend(quote!(if #w > l[#tl] { l[#tl] = #w; }));
            } else {
                let ty = ft.ty();
                s.extend(quote!({ let w: #ty = #w; if w > l[#tl] { l[#tl] = w; } }));
            }
        }
        let items = (0..nt).map(|t| {
            let tl = usize_lit(t);
            quote!(kernel::ImpliedSet::new(#tl, l[#tl]))
        });
        s.extend(quote!(let sets = [#(#items),*];));
        (s, nt)
    } else {
        let items = cons.iter().map(|&(r, t, ref h)| {
            let tl = usize_lit(t);
            let w = hedged_strength(r, h, gated);
            quote!(kernel::ImpliedSet::new(#tl, #w))
        });
        (quote!(let sets = [#(#items),*];), cons.len())
    };
    let (p, call) = defuzz_call(ops, out, k, (sys.inputs.len(), &earlier), ft);
    let f = quote! {
        #[inline(always)]
        fn #fname(f: &__Fired #(, #params: #t)*) -> #t {
            #sets
            #call
        }
    };
    (p, f)
}

/// A Tsukamoto output ([`System::is_tsukamoto`]): each concluded term's degree folded with
/// `kernel::accumulate` over its rules in rule order, in order of first conclusion (as
/// [`System::term_degrees`]), then `kernel::tsukamoto`; no value gives the default. An
/// inverse Tsukamoto output ([`System::is_inverse_tsukamoto`]) the same with
/// `kernel::inverse_tsukamoto` (its function terms closures over the inputs `f.x`).
fn tsukamoto_output(
    sys: &System,
    o: usize,
    out: &Output,
    cons: &[(usize, usize, Hedges)],
    (params, earlier): (&[Ident], &[TokenStream]),
    ft: FloatType,
) -> (TokenStream, TokenStream) {
    let (t, zero) = (ft.ty(), ft.zero());
    let name = &out.var.name;
    let fname = format_ident!("__out_{}", name);
    let default = core_default(out, ft);
    let tab = format_ident!("OUT_{}_TERMS", name);
    let nt = out.var.terms.len();
    let inverse = sys.is_inverse_tsukamoto(o);
    let with_functions = inverse && out.var.terms.iter().any(|t| t.shape.is_function_membership());
    let (prelude, table) = if with_functions {
        // The inputs `f.x`, `x` (the degree) and the earlier outputs the formulas read.
        let mut scope = f_inputs(sys.inputs.len());
        scope.push(quote!(__m));
        scope.extend(earlier.iter().cloned());
        let ts = out.var.terms.iter().map(|t| match &t.shape {
            Shape::Function { formula, .. } => {
                let f = membership_closure(formula, scope.clone(), ft);
                quote!(kernel::Mf::Fn(kernel::Formula(&#f)))
            }
            shape => mf(shape, ft),
        });
        (
            TokenStream::new(),
            quote!(let #tab: [kernel::Mf<'_, #t>; #nt] = [#(#ts),*];),
        )
    } else {
        let ts = out.var.terms.iter().map(|t| mf(&t.shape, ft));
        let d = format!(" The terms of `{name}`.");
        (
            quote!(#[doc = #d] static #tab: [kernel::Mf<'static, #t>; #nt] = [#(#ts),*];),
            TokenStream::new(),
        )
    };
    let ops = sys.output_ops(o);
    let gated = sys.ops.activation != Activation::General;
    let agg = snorm_code(ops.aggregation, quote!(kernel::SNorm));
    let mut order: Vec<usize> = Vec::new();
    for &(_, t, _) in cons {
        if !order.contains(&t) {
            order.push(t);
        }
    }
    let degrees = order.iter().map(|&t| {
        let mut acc = quote!(#zero);
        for &(r, _, ref h) in cons.iter().filter(|&&(_, u, _)| u == t) {
            let w = hedged_strength(r, h, gated);
            acc = quote!(kernel::accumulate(#agg, #acc, #w));
        }
        let tl = usize_lit(t);
        quote!((#tl, #acc))
    });
    let average = matches!(
        ops.defuzzifier,
        Defuzzifier::WeightedAverage | Defuzzifier::InverseTsukamoto { average: true }
    );
    let kernel_fn = if inverse {
        format_ident!("inverse_tsukamoto")
    } else {
        format_ident!("tsukamoto")
    };
    let f = quote! {
        #[inline(always)]
        fn #fname(f: &__Fired #(, #params: #t)*) -> #t {
            #table
            let degrees = [#(#degrees),*];
            let v = kernel::#kernel_fn(&#tab, &degrees, #average);
            if v.is_finite() { v } else { #default }
        }
    };
    (prelude, f)
}

/// The defuzzification of Mamdani output `out` from a local `sets: [kernel::ImpliedSet<f64>;
/// k]` (zero strengths are ignored) with the output's operators `ops`, and the constant
/// term table it uses (a local of the function instead when the output has function terms:
/// closures over the system's `n_in` clipped inputs `f.x` and the earlier outputs'
/// values `earlier`, see [`earlier_vars`]).
pub(crate) fn defuzz_call(
    ops: Operators,
    out: &Output,
    k: usize,
    (n_in, earlier): (usize, &[TokenStream]),
    ft: FloatType,
) -> (TokenStream, TokenStream) {
    let (t, zero) = (ft.ty(), ft.zero());
    let name = &out.var.name;
    let terms = &out.var.terms;
    let tab = format_ident!("OUT_{}_TERMS", name);
    let nt = terms.len();
    let d = format!(" The terms of `{name}`.");
    // With function terms the table is built in the function: their memberships read the
    // inputs (`f.x`), so they are closures there.
    let with_functions = terms.iter().any(|t| t.shape.is_function_membership());
    let (mut prelude, table) = if with_functions {
        let mut scope = f_inputs(n_in);
        scope.push(quote!(__m));
        scope.extend(earlier.iter().cloned());
        let ts = terms.iter().map(|t| match &t.shape {
            Shape::Function { formula, .. } => {
                let f = membership_closure(formula, scope.clone(), ft);
                quote!(kernel::Mf::Fn(kernel::Formula(&#f)))
            }
            shape => mf(shape, ft),
        });
        (
            TokenStream::new(),
            quote!(let #tab: [kernel::Mf<'_, #t>; #nt] = [#(#ts),*];),
        )
    } else {
        let ts = terms.iter().map(|t| mf(&t.shape, ft));
        (
            quote!(#[doc = #d] static #tab: [kernel::Mf<'static, #t>; #nt] = [#(#ts),*];),
            TokenStream::new(),
        )
    };
    let (lo, hi) = (ft.lit(out.var.universe.lo), ft.lit(out.var.universe.hi));
    let default = core_default(out, ft);
    let imp = tnorm_code(ops.implication, quote!(kernel::Imp));
    let agg = snorm_code(ops.aggregation, quote!(kernel::Agg));
    let kind = format_ident!(
        "{}",
        format!("{:?}", ops.defuzzifier.kind().unwrap_or(fuzzy_kernel::Kind::Mean))
    );
    let args = quote!(&#tab, &sets, #imp, #agg);
    let pwl = crate::interpret::closed_form(out, ops.implication, ops.aggregation);
    let sizes = crate::interpret::scratch_sizes(out, ops, k);
    let scratch = format_ident!("OUT_{}_SCRATCH", name);
    let fuzzy_kernel::Sizes {
        points,
        lines,
        splits,
        pieces,
    } = sizes;
    let (points, lines, splits, pieces) = (
        usize_lit(points),
        usize_lit(lines),
        usize_lit(splits),
        usize_lit(pieces),
    );
    let sizes_item = {
        let d = format!(" The kernel's scratch space for `{name}` (at most {k} implied sets at once).");
        quote! {
            #[doc = #d]
            const #scratch: kernel::Sizes = kernel::Sizes { points: #points, lines: #lines, splits: #splits, pieces: #pieces };
        }
    };
    let value = match ops.defuzzifier.resolution() {
        Some(Sampling { n, grid }) => {
            let n = proc_macro2::Literal::u32_unsuffixed(n);
            let grid = format_ident!("{}", format!("{:?}", grid.kernel()));
            quote! {
                let v = kernel::defuzzify::sampled(
                    &|y: #t| kernel::aggregate_at(#args, y), #lo, #hi, #n, kernel::Grid::#grid, kernel::Kind::#kind
                );
            }
        }
        None if pwl => {
            prelude.extend(sizes_item);
            quote! {
                let mut points = [#zero; #scratch.points];
                let mut lines = [(#zero, #zero); #scratch.lines];
                let mut splits = [#zero; #scratch.splits];
                let mut scratch = kernel::defuzzify::PwlScratch { points: &mut points, lines: &mut lines, splits: &mut splits };
                let v = kernel::defuzzify::pwl(#args, #lo, #hi, kernel::Kind::#kind, &mut scratch);
            }
        }
        None => {
            prelude.extend(sizes_item);
            quote! {
                let mut points = [#zero; #scratch.points];
                let mut pieces = [kernel::Piece::ZERO; #scratch.pieces];
                let mut scratch = kernel::defuzzify::SmoothScratch { points: &mut points, pieces: &mut pieces };
                let v = kernel::defuzzify::smooth(#args, #lo, #hi, kernel::Kind::#kind, &mut scratch);
            }
        }
    };
    (prelude, quote!(#table #value kernel::finish(v, #lo, #hi, #default)))
}

/// A function term's value, written by [`crate::expr::Expr::emit`] over the clipped inputs
/// `f.x[i]`, the firing strength `w` (the formula's `x`) and the earlier outputs' values
/// `earlier` ([`earlier_vars`]): the interpreter's [`crate::shapes::Formula::eval`] bit for
/// bit in `f64`. With `f32` the formula is computed in `f64` from the `f32` values (the
/// `libm` functions exist in `f64` only) and rounded.
fn function_value(
    formula: &crate::shapes::Formula,
    n_in: usize,
    earlier: &[TokenStream],
    ft: FloatType,
) -> TokenStream {
    let mut scope = f_inputs(n_in);
    scope.push(quote!(w));
    scope.extend(earlier.iter().cloned());
    formula_expr(formula, scope, ft)
}

/// The `n_in` clipped inputs as an output's functions read them: `f.x[i]`.
fn f_inputs(n_in: usize) -> Vec<TokenStream> {
    (0..n_in)
        .map(|i| {
            let il = usize_lit(i);
            quote!(f.x[#il])
        })
        .collect()
}

/// The parameter (and the caller's local) holding the settled value of output `j`, for the
/// outputs declared after it whose formulas read it: `__y_<name>`.
pub(crate) fn earlier_ident(sys: &System, j: usize) -> Ident {
    format_ident!("__y_{}", sys.outputs[j].var.name)
}

/// The outputs' part of a formula's scope (after the inputs and `x`): output `j` as its
/// parameter [`earlier_ident`] up to the last one `reads` lists (the others are never
/// named: [`crate::expr::Expr::emit`] writes only the variables a formula reads).
fn earlier_vars(sys: &System, reads: &[usize]) -> Vec<TokenStream> {
    let n = reads.last().map_or(0, |&j| j + 1);
    (0..n)
        .map(|j| {
            let y = earlier_ident(sys, j);
            quote!(#y)
        })
        .collect()
}

/// A function term used as a membership function: the closure `|__m| formula(scope)`
/// (a `kernel::Membership`), `scope` the formula's variables with `__m` for `x`.
fn membership_closure(formula: &crate::shapes::Formula, scope: Vec<TokenStream>, ft: FloatType) -> TokenStream {
    let t = ft.ty();
    let e = formula_expr(formula, scope, ft);
    quote!(|__m: #t| -> #t { #e })
}

/// The formula over its whole scope `scope` (the inputs, `x`, the earlier outputs, in
/// order), as [`function_value`] writes it: in `f64` (the `f32` values widened), rounded to
/// `f32` for `f32`.
fn formula_expr(formula: &crate::shapes::Formula, scope: Vec<TokenStream>, ft: FloatType) -> TokenStream {
    let libm = quote!(::fuzzy::kernel::libm);
    let widen = |t: TokenStream| match ft {
        FloatType::F64 => t,
        FloatType::F32 => quote!((#t as f64)),
    };
    let vars: Vec<TokenStream> = scope.into_iter().map(widen).collect();
    let e = formula.expr.emit(&libm, &vars);
    match ft {
        FloatType::F64 => quote!((#e)),
        FloatType::F32 => quote!(((#e) as f32)),
    }
}
