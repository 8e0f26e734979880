#!/usr/bin/env python3
"""Where the instructions of `hybrid-sim`'s simulation loop go, from a callgrind profile.

    python3 hybrid-sim/benches/callgrind_groups.py callgrind.out REV

`callgrind.out` from `valgrind --tool=callgrind --toggle-collect='hybrid_sim::sim::run*'
target/release/deps/run-<hash> --bench --profile-time 2 'uncertain_exp_6s/pd$'` (see
hybrid-sim/README.md, "Performance"); REV is the git revision the bench was built from (the
source whose line numbers the profile refers to). Sums the self cost of every source line,
groups the lines by the function of hybrid-sim/src they belong to (the hot path is inlined
into `sim::run`, so function names alone say little) and prints a Markdown table per run,
a run being one call of `Plant::stepper`.
"""
import re,sys,subprocess,collections
out,rev=sys.argv[1],sys.argv[2]
TOP=subprocess.run(['git','rev-parse','--show-toplevel'],capture_output=True,text=True).stdout.strip()
src_cache={}
def enclosing(path,line):
    # name of the innermost `fn` at or above `line` in hybrid-sim source at rev
    if path not in src_cache:
        rel='hybrid-sim/src/'+path.split('/hybrid-sim/src/')[-1]
        try:
            txt=subprocess.run(['git','-C',TOP,'show',f'{rev}:{rel}'],capture_output=True,text=True,check=True).stdout.split('\n')
        except Exception: txt=[]
        fns=[]
        for i,l in enumerate(txt,1):
            m=re.search(r'\bfn ([a-zA-Z_0-9]+)',l)
            if m: fns.append((i,m.group(1)))
        src_cache[path]=fns
    best='?'
    for i,n in src_cache[path]:
        if i<=line: best=n
        else: break
    return best
names={};files={};fn=None;fl=None;cur=None;last=0;skip=False
cost=collections.Counter();runs=0;total=0
for l in open(out):
    l=l.rstrip('\n')
    m=re.match(r'^(fl|fi|fe|fn|cfn|cfi|cfl|ob|cob)=\((\d+)\)(?: (.*))?$',l)
    if m:
        k,i,n=m.groups()
        if k in('fl','fi','fe','cfi','cfl'):
            if n: files[i]=n
            if k=='fl': fl=files[i]; cur=fl
            elif k in('fi','fe'): cur=files[i]
        elif k in('fn','cfn'):
            if n: names[i]=n
            if k=='fn': fn=names[i]; cur=fl
            else: cfn=names[i]
        continue
    m=re.match(r'^calls=(\d+)',l)
    if m:
        if cfn.endswith('Plant::stepper'): runs+=int(m.group(1))
        skip=True; continue
    m=re.match(r'^summary: (\d+)',l)
    if m: total=int(m.group(1)); continue
    m=re.match(r'^([+-]?\d+|\*) (\d+)$',l)
    if m:
        p,c=m.groups()
        if p=='*': pass
        elif p[0] in '+-': last+=int(p)
        else: last=int(p)
        if skip: skip=False; continue
        cost[(fn,cur,last)]+=int(c)
def cat(fn,f,line):
    f=f or '?'
    if 'sincos' in (fn or '') or 'exp' in (fn or '') or '/sysdeps/' in f or 'libm' in f:
        return 'libm (sin_cos, exp)'
    if fn and ('control::' in fn or 'trajectory::' in fn or 'rules::' in fn or 'fuzzy' in fn):
        return 'controller'
    if '/hybrid-sim/src/' in f:
        e=enclosing(f,line); base=f.split('/')[-1]
        if base=='dynamics.rs' and e in('near','rotated','rotated_by','small_sin_cos','new'): return 'stage trig terms'
        if base=='plant.rs' and e in('trig_at',): return 'stage trig terms'
        if base=='plant.rs' and e in('derivative','acceleration'): return 'eq. (2) in the stages'
        if base=='dynamics.rs' and e in('torque','joint'): return 'eq. (2) in the stages'
        if base=='environment.rs' and e=='normal_force': return 'eq. (2) in the stages'
        if base=='integrator.rs': return 'RK4 vector arithmetic'
        if base=='plant.rs' and e in('to_vector','from_vector','step','eval'): return 'RK4 vector arithmetic'
        if base=='sim.rs' and e=='observe': return 'loop (samples, guards, trace)'
        if base=='sim.rs': return 'loop (samples, guards, trace)'
        return f'other hybrid-sim ({base}:{e})'
    if 'nalgebra' in f or 'simba' in f or '/rustc/' in f:
        if fn and fn.startswith('hybrid_sim::plant::Stepper::step'): return 'RK4 vector arithmetic'
        return 'library glue (nalgebra, core ops, memcpy) in ' + (fn or '?').split('::')[-1][:30]
    return 'other: '+(fn or '?')[:40]
agg=collections.Counter()
for (fn,f,line),c in cost.items(): agg[cat(fn,f,line)]+=c
print(f"{total} instructions in {runs} runs, {total/runs/1e6:.2f} M per run")
print("| where (self cost of the lines of) | per run | share |")
print("| --- | --- | --- |")
merged=collections.Counter()
for k,c in agg.items():
    if k.startswith('other') or c<0.005*total: k='other (setup, energy guard, small helpers)'
    if k.startswith('library glue'): k='core/nalgebra operations outside the above (copies, abs, compares)'
    merged[k]+=c
for k,c in merged.most_common():
    print(f"| {k} | {c/runs/1e6:.2f} M | {100*c/total:.1f} % |")
