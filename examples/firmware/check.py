#!/usr/bin/env python3
"""Build the firmware, run it under QEMU, compare it with the host's interpreter, and
report code size and instructions per inference.

    python3 examples/firmware/check.py            # report
    python3 examples/firmware/check.py --pinned   # also fail if the figures drift from
                                                  # examples/firmware/figures.txt by > 5 %

Needs the `thumbv7em-none-eabihf` target (`rustup target add thumbv7em-none-eabihf`) and
`qemu-system-arm` (Debian package). Exit status: 0 all good, 1 a mismatch or a failed step.

Every output the firmware prints (the bits of an f64) must be within the type's bound of
`fz eval rules/self_tuning.fz` at the same inputs (see TOL: 1e-12 for f64).
Instructions are counted by QEMU: `-icount shift=0` advances virtual time by 1 ns per
instruction, and the firmware reads SysTick (25 MHz on mps2-an386) around its loops; a
calibration loop of known length gives the instructions per tick.
"""

import os
import struct
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
ELF = os.path.join(HERE, "target", "thumbv7em-none-eabihf", "release", "firmware")
# Per type, per output: how far the firmware may be from the host. f64: the generated
# code's guarantee; f32: the bound tests/codegen_f32.rs states and checks on the host,
# 256 * 2^-24 * the output's universe width (u in [-1, 1], alpha in [0, 1]; the host
# evaluates at the f32-rounded inputs the firmware prints); fixed point: the bound the
# generator states (printed by the firmware).
F32_K = 256 * 2.0 ** -24
TOL = {"f64": {"u": 1e-12, "alpha": 1e-12}, "f32": {"u": F32_K * 2.0, "alpha": F32_K * 1.0}}
QEMU = ["qemu-system-arm", "-cpu", "cortex-m4", "-machine", "mps2-an386", "-nographic",
        "-icount", "shift=0", "-semihosting-config", "enable=on,target=native", "-kernel"]


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{r.stderr}")
    return r.stdout


def elf_sizes(path):
    """Size of .text and of each symbol whose name contains a wrapper's name (32-bit ELF)."""
    data = open(path, "rb").read()
    shoff, = struct.unpack_from("<I", data, 0x20)
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", data, 0x2E)
    secs = [struct.unpack_from("<IIIIIIIIII", data, shoff + i * shentsize) for i in range(shnum)]
    strtab = secs[shstrndx]

    def name(off, tab):
        s = data[tab[4] + off:]
        return s[:s.index(b"\0")].decode()

    sizes = {name(s[0], strtab): s[5] for s in secs}
    syms = {}
    for s in secs:
        if s[1] == 2:  # SHT_SYMTAB
            link = secs[s[6]]
            for k in range(s[5] // 16):
                st_name, _value, st_size, _info, _other, _shndx = struct.unpack_from(
                    "<IIIBBH", data, s[4] + 16 * k)
                n = name(st_name, link)
                for w in ("infer_f64", "infer_f32", "infer_q15", "infer_q31"):
                    if w in n and st_size:
                        syms[w.split("_")[1]] = st_size
    return sizes, syms


def main():
    pinned = "--pinned" in sys.argv
    alone = {}
    for ty in ("f64", "f32", "q15"):
        run(["cargo", "build", "--release", "--locked", "--no-default-features", "--features", ty], cwd=HERE)
        alone[ty] = elf_sizes(ELF)[0][".text"]
    run(["cargo", "build", "--release", "--locked"], cwd=HERE)
    out = subprocess.run(QEMU + [ELF], capture_output=True, text=True, timeout=300).stdout
    lines = out.splitlines()
    if not lines or lines[-1] != "done":
        sys.exit(f"the firmware did not finish:\n{out[-2000:]}")

    points = {}
    calib = timing = None
    timings = {}
    for l in lines:
        f = l.split()
        if f[0] == "point":
            e, de, u, a = (struct.unpack("<d", bytes.fromhex(x)[::-1])[0] for x in f[2:6])
            points.setdefault(f[1], []).append((e, de, u, a))
        elif f[0] == "bound":
            TOL.setdefault(f[1], {})[f[2]] = struct.unpack("<d", bytes.fromhex(f[3])[::-1])[0]
        elif f[0] == "calib":
            calib = (int(f[1]), int(f[2]))
        elif f[0] == "timing":
            timings[f[1]] = tuple(int(x) for x in f[2:5])
    per_tick = 2 * calib[1] / calib[0]

    ok = True
    fz = ["cargo", "run", "-q", "--locked", "-p", "fuzzy-dsl", "--bin", "fz", "--",
          "eval", os.path.join(ROOT, "rules", "self_tuning.fz")]
    report = []
    print(f"stated bounds: {TOL}")
    sizes, syms = elf_sizes(ELF)
    for ty, pts in points.items():
        csv = "e,de\n" + "".join(f"{e!r},{de!r}\n" for e, de, _, _ in pts)
        host = run(fz, cwd=ROOT, input=csv).splitlines()[1:]
        worst = [0.0, 0.0]
        for (e, de, u, a), h in zip(pts, host):
            hu, ha = (float(x) for x in h.split(",")[2:4])
            for i, (out, got, want) in enumerate((("u", u, hu), ("alpha", a, ha))):
                d = abs(got - want)
                worst[i] = max(worst[i], d)
                if not d <= TOL[ty][out] + 1e-12:
                    ok = False
                    print(f"MISMATCH {ty} at e={e!r} de={de!r}: firmware {got!r}, host {want!r}")
        t_infer, t_base, n = timings[ty]
        insn = (t_infer - t_base) * per_tick / n
        report.append((ty, len(pts), worst, syms.get(ty, 0), insn))

    print(f"firmware with every type: .text {sizes['.text']} bytes; {per_tick:g} instructions per SysTick tick")
    figures = {}
    for ty, n, worst, size, insn in report:
        print(f"{ty}: {n} points, worst |firmware - host| u {worst[0]:.1e}, alpha {worst[1]:.1e}; "
              f"firmware with {ty} only: .text {alone[ty]} bytes, inference function {size} bytes; "
              f"{insn:.0f} instructions per inference")
        figures[ty] = (alone[ty], size, insn)

    if pinned:
        for l in open(os.path.join(HERE, "figures.txt")):
            f = l.split()
            if not f or f[0].startswith("#"):
                continue
            ty, want = f[0], [float(x) for x in f[1:4]]
            got = figures.get(ty)
            if got is None:
                ok = False
                print(f"PINNED: no figures for {ty}")
                continue
            for what, g, w in zip((".text", "function", "instructions"), got, want):
                if abs(g - w) > 0.05 * w:
                    ok = False
                    print(f"PINNED: {ty} {what} is {g:.0f}, figures.txt says {w:.0f} (more than 5 % off)")
    print("firmware check: ok" if ok else "firmware check: FAILED")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
