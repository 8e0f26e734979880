#!/usr/bin/env bash
# The README's "Editing rules and reviewing the change", run as written on a copy of the
# repository (issue 13): edit Table 1, row Z, column PS from NS to NM, then
#   fz check → fz test → (update the properties the edit breaks) → fz diff → cargo test
# and check that exactly the reviewable diffs appear: the two snapshots of the paper's
# file (.snap.new) and the three tests that pin the paper's printed tables.
# Run: bash tests/workflow/review_loop.sh   (reuses ./target; takes a few minutes)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$repo/target}"
unset INSTA_UPDATE INSTA_FORCE_PASS || true
fail() { echo "review_loop: FAILED: $*" >&2; exit 1; }
step() { echo; echo "== $*"; }

cd "$repo"
git ls-files --cached --others --exclude-standard -z | while IFS= read -r -d '' f; do
    [ -e "$f" ] || continue
    mkdir -p "$work/$(dirname "$f")"
    cp -p "$f" "$work/$f"
done
cd "$work"
git init -q && git add -A && git -c user.name=ci -c user.email=ci@localhost commit -qm base
fz() { cargo run -q --locked -p fuzzy-dsl --bin fz -- "$@"; }

step "1. edit: Table 1, row Z, column PS: NS -> NM"
row_old='        Z      | PB PS PS Z  NS NS NB'
row_new='        Z      | PB PS PS Z  NM NS NB'
grep -qF "$row_old" rules/self_tuning.fz || fail "row Z of Table 1 not found as printed"
python3 - "$row_old" "$row_new" <<'PY'
import sys
p = "rules/self_tuning.fz"
s = open(p).read()
open(p, "w").write(s.replace(sys.argv[1], sys.argv[2], 1))
PY

step "2. fz check rules/self_tuning.fz (must pass)"
fz check rules/self_tuning.fz || fail "fz check"

step "3. fz test rules/self_tuning.fz (must fail: the edit breaks the odd symmetry, the example at (0.5, 0) and monotonicity within 0.1)"
set +e; out=$(fz test rules/self_tuning.fz 2>&1); code=$?; set -e
echo "$out"
[ "$code" = 1 ] || fail "fz test should exit 1, got $code"
echo "$out" | grep -q "FAIL rules/self_tuning.fz:[0-9]*  u is odd " || fail "u is odd should fail"
echo "$out" | grep -q "FAIL rules/self_tuning.fz:[0-9]*  u(e = 0.5, de = 0) ≈ -0.33 ± 0.01 " || fail "the example at (0.5, 0) should fail"
echo "$out" | grep -q "FAIL rules/self_tuning.fz:[0-9]*  slow u is decreasing in e ± 0.1 " || fail "monotonicity in e should fail"
echo "$out" | grep -q "FAIL rules/self_tuning.fz:[0-9]*  slow u is decreasing in de ± 0.1 " || fail "monotonicity in de should fail"
[ "$(echo "$out" | grep -c '^FAIL ')" = 4 ] || fail "exactly four properties should fail"

step "3b. the change is intended: drop \`u is odd\`, update the example, drop the monotonicity readings; fz test passes"
new_u=$(fz eval rules/self_tuning.fz --at e=0.5,de=0 | tail -1 | cut -d, -f3)
python3 - "$new_u" <<'PY'
import sys
p = "rules/self_tuning.fz"
s = open(p).read()
s = s.replace("        u is odd          # Table 1 is odd-symmetric: u(-e, -de) = -u(e, de)\n", "")
s = s.replace("u(e = 0.5, de = 0) ≈ -0.33 ± 0.01", "u(e = 0.5, de = 0) ≈ %.4f ± 0.01" % float(sys.argv[1]))
s = "".join(l for l in s.splitlines(True) if "slow u is decreasing in" not in l)
open(p, "w").write(s)
PY
fz test rules/self_tuning.fz || fail "fz test after updating the properties"

step "4. fz diff HEAD:rules/self_tuning.fz rules/self_tuning.fz (exit 1, names the cell)"
set +e; out=$(fz diff HEAD:rules/self_tuning.fz rules/self_tuning.fz); code=$?; set -e
echo "$out"
[ "$code" = 1 ] || fail "fz diff should exit 1 (behaviour differs), got $code"
echo "$out" | grep -qF 'table `u`, row Z (de), column PS (e) — de is Z and e is PS: `u is NS` → `u is NM`' || fail "fz diff should name the cell"
echo "$out" | grep -q 'self_tuning.u: max |Δ| = ' || fail "fz diff should give max |Δ| of u"
echo "$out" | grep -q 'self_tuning.alpha: no behaviour change' || fail "alpha does not change"

step "5. cargo test --no-fail-fast -p fuzzy-dsl -p integration-tests (every snapshot test runs)"
set +e
env -u CI cargo test --locked --no-fail-fast -p fuzzy-dsl -p integration-tests > "$work/test.log" 2>&1
set -e
grep -E '^test .* FAILED$' "$work/test.log" | sed 's/^test //; s/ \.\.\. FAILED$//' | LC_ALL=C sort > "$work/failed.txt" || true
echo "failing tests:"; cat "$work/failed.txt"
cat > "$work/expected.txt" <<'EXP'
eval_matches_reference_csv
paper_system_matches_reference_grid
rules_behaviour
self_tuning
table_1_is_not_strictly_monotone
EXP
if ! diff -u "$work/expected.txt" "$work/failed.txt"; then
    tail -100 "$work/test.log"
    fail "unexpected failing tests (left: expected)"
fi
for t in paper_system_matches_reference_grid eval_matches_reference_csv table_1_is_not_strictly_monotone; do
    grep -q "expected .*this file is the paper's Tables 1 and 2 as printed\|pins the README's reading of the paper's Table 1 as printed" "$work/test.log" || fail "$t: the failure should say which value is expected and that the file is the paper's"
done
find . -name '*.snap.new' -not -path './target/*' | sort > "$work/new.txt"
echo "new snapshots:"; cat "$work/new.txt"
printf '%s\n' ./tests/snapshots/codegen_snapshot__self_tuning.snap.new ./tests/snapshots/rule_snapshots__rules_behaviour.snap.new > "$work/expected_new.txt"
diff -u "$work/expected_new.txt" "$work/new.txt" || fail "unexpected snapshots (left: expected)"
echo; echo "review_loop: ok"
