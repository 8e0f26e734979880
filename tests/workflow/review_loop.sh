#!/usr/bin/env bash
# The README's "Editing rules and reviewing the change", run as written (issue 13), twice:
#
#   A. on a rule file of the user's own: `rules/my_controller.fz`, a copy of the paper's file
#      whose behaviour snapshot is accepted first, then edited;
#   B. on the paper's file, `rules/self_tuning.fz`;
#
# each time Table 1, row Z, column PS from NS to NM, then
#   fz check → fz test → (update the properties the edit breaks) → fz diff → cargo test
# and checks that exactly the reviewable diffs appear: for A one `.snap.new` (the file's
# behaviour snapshot) and one failing test; for B the paper's two snapshots and the two
# tests that pin the paper's printed tables against the reference grid, whose messages say so.
#
# It works in the checkout itself, as a reader would, so the build is the one a reader's
# edit costs: the crates that compile the rule file with `fuzzy!` or `include_str!` rebuild,
# nothing else. (A copy of the repository cannot share `target/`: Cargo records the rule
# files, which sit outside the crates that read them, by absolute path, and the test binaries
# carry `CARGO_MANIFEST_DIR`, so a copy would silently test the original.) It refuses to run
# when `rules/` or the snapshots have uncommitted changes, and on exit (also on failure or
# Ctrl-C) puts back `rules/self_tuning.fz` with a fresh modification time, so the next build
# recompiles what the edit touched, and removes every file it created.
#
# The tests it runs are those that read the rule files (the others cannot see the edit);
# the script checks that list against the sources, so a new test that reads `rules/` is not
# silently left out. Two long binaries run only their tests of the paper's file.
#
# Run: bash tests/workflow/review_loop.sh   (CI runs it after `cargo test --workspace`)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
cd "$repo"
tmp=$(mktemp -d)
unset INSTA_UPDATE INSTA_FORCE_PASS INSTA_GLOB_FILTER || true
fail() { echo "review_loop: FAILED: $*" >&2; exit 1; }
step() { echo; echo "== [${SECONDS}s] $*"; }
# `fz` is the binary `cargo test --workspace` builds (the README's `cargo run -q -p fuzzy-dsl
# --bin fz --` is the same program, but `-p` resolves the dependencies' features without the
# other members and dev-dependencies, so it would build fuzzy-dsl and some of its
# dependencies once more).
fz_bin=$(cargo metadata --locked --format-version 1 --no-deps \
    | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')/debug/fz
fz() { "$fz_bin" "$@"; }
mine=rules/my_controller.fz
mine_snap=tests/snapshots/rule_snapshots__rules_behaviour@my_controller.fz.snap

snapshots_new() { git ls-files --others --ignored --exclude-standard -- '*.snap.new' '*.pending-snap' | LC_ALL=C sort; }

# --- preconditions and restoring --------------------------------------------------------
[ -z "$(git status --porcelain -- rules tests/snapshots fuzzy-dsl/tests/snapshots)" ] \
    || fail "rules/ or the snapshots have uncommitted changes; commit or stash them first"
[ -z "$(snapshots_new)" ] || fail "pending .snap.new files; review them first (cargo insta review)"
[ ! -e "$mine" ] || fail "$mine exists; this script creates and removes it"
cp rules/self_tuning.fz "$tmp/self_tuning.fz"

restore() {
    cp "$tmp/self_tuning.fz" rules/self_tuning.fz
    touch rules/self_tuning.fz
    rm -f "$mine" "$mine_snap" "$mine_snap.new"
    snapshots_new | while IFS= read -r f; do rm -f "$f"; done
    rm -rf "$tmp"
    git diff --quiet -- rules tests/snapshots fuzzy-dsl/tests/snapshots \
        || echo "review_loop: WARNING: rules/ or snapshots differ from HEAD after restoring" >&2
}
trap restore EXIT
trap 'exit 130' INT TERM

# --- the tests that read the rule files --------------------------------------------------
# Binaries whose sources read `rules/` (by path or by walking the tree), per package.
dsl_tests="cli cli_emit_c cli_mutations convert_layout coverage diff fcl fis fll fmt hostile lsp plot properties trace"
int_tests="codegen_agree codegen_f32 codegen_fixed codegen_nostd codegen_snapshot emit_c properties reference rule_snapshots"
# Of those, the ones that see a new file in `rules/` (they list the directory or walk the tree).
dir_tests="fmt rule_snapshots"
found=$( { grep -l 'rules/\|join("rules")' fuzzy-dsl/tests/*.rs tests/*.rs; grep -l 'walk(&root()' fuzzy-dsl/tests/*.rs; } \
    | xargs -n1 basename | sed 's/\.rs$//' | LC_ALL=C sort -u | tr '\n' ' ')
listed=$(echo $dsl_tests $int_tests | tr ' ' '\n' | LC_ALL=C sort -u | tr '\n' ' ')
[ "$found" = "$listed" ] || fail "the tests that read rules/ changed: sources say [$found], the script runs [$listed]"
src_readers=$(grep -rl 'rules/self_tuning.fz")' fuzzy-dsl/src | LC_ALL=C sort | tr '\n' ' ')
[ "$src_readers" = "fuzzy-dsl/src/codegen/fixed.rs fuzzy-dsl/src/lsp/analysis.rs " ] \
    || fail "the unit tests that read rules/ changed: [$src_readers]"

# Run `cargo test` (not as CI: insta writes .snap.new, as on a reader's machine) on the
# binaries named in $1 (a subset of $dsl_tests and $int_tests), or with `all` on every one of
# them, the long codegen_agree and fuzzy-dsl's unit tests only on their tests of the paper's
# file (the other tests cannot see the edit); print "target test" for each failing test,
# sorted. Every run selects `--workspace` and the binaries by name (`--test NAME`, `--lib`),
# so the features resolve as for `cargo test --workspace` and CI's build of that is reused
# (with `-p fuzzy-dsl -p integration-tests` they resolve without the other members, and
# fuzzy-dsl and its dependents built again). A name selects that binary in every member:
# `cli` and `hostile` also run hybrid-sim's, and `--lib` every member's unit tests with the
# same filters.
run_tests() {
    local which=$1 log=$tmp/test.log args=()
    for t in $dsl_tests $int_tests; do
        if [ "$which" = all ]; then
            [ "$t" = codegen_agree ] || args+=(--test "$t")
        else
            case " $which " in *" $t "*) args+=(--test "$t") ;; esac
        fi
    done
    : > "$log"
    set +e
    # The f32 worst-error table (codegen_f32) is a deployment measurement over every fixture,
    # not a behaviour to review; its two-digit figures for the paper's file may move with an
    # edit, so the loop leaves that one test out (session 5: not yet measured whether they do).
    env -u CI cargo test --locked --no-fail-fast --workspace "${args[@]}" \
        -- --skip f32_agrees_with_the_f64_interpreter_on_every_fixture >> "$log" 2>&1
    if [ "$which" = all ]; then
        env -u CI cargo test --locked --no-fail-fast --workspace --lib -- lsp::analysis codegen::fixed >> "$log" 2>&1
        env -u CI cargo test --locked --no-fail-fast --workspace --test codegen_agree -- self_tuning per_output >> "$log" 2>&1
    fi
    set -e
    grep -q '^error\[E[0-9]*\]\|^error: could not compile\|^error: no \(test \)\?target' "$log" && { cat "$log" >&2; fail "cargo test did not build"; }
    awk '/^ *Running /{t=$2; sub(/^.*\//, "", t); sub(/\.rs$/, "", t)} /^ *Running unittests/{t="lib"}
         /^test .* \.\.\. FAILED$/{n=$2; print t " " n}' "$log" | LC_ALL=C sort
}

# The failing tests and the new snapshots must be exactly $1 and $2 (newline-separated).
expect() {
    local failed=$1 want_failed=$2 want_new=$3
    echo "failing tests:"; echo "${failed:-  (none)}"
    echo "new snapshots:"; snapshots_new
    if [ "$failed" != "$want_failed" ]; then
        echo "--- expected failing tests:"; echo "$want_failed"
        tail -150 "$tmp/test.log"
        fail "unexpected failing tests"
    fi
    [ "$(snapshots_new)" = "$want_new" ] || fail "unexpected snapshots; expected: $want_new"
}

edit_cell() { # Table 1, row Z, column PS: NS -> NM, in file $1
    python3 - "$1" <<'PY'
import sys
p = sys.argv[1]
old, new = "        Z      | PB PS PS Z  NS NS NB", "        Z      | PB PS PS Z  NM NS NB"
s = open(p).read()
if old not in s:
    sys.exit("row Z of Table 1 not found as printed in " + p)
open(p, "w").write(s.replace(old, new, 1))
PY
}

# fz test must fail with exactly the four properties the edit breaks, then pass once they
# are updated (the change is intended: drop `u is odd` and the monotonicity readings, write
# the new value into the example).
test_and_update_properties() {
    local f=$1 out code new_u
    set +e; out=$(fz test "$f" 2>&1); code=$?; set -e
    echo "$out" | grep -E '^(ok|FAIL) |properties,'
    [ "$code" = 1 ] || fail "fz test $f should exit 1, got $code"
    echo "$out" | grep -q "^FAIL $f:[0-9]*  u is odd " || fail "u is odd should fail"
    echo "$out" | grep -q "^FAIL $f:[0-9]*  u(e = 0.5, de = 0) ≈ -0.33 ± 0.01 " || fail "the example at (0.5, 0) should fail"
    echo "$out" | grep -q "^FAIL $f:[0-9]*  slow u is decreasing in e ± 0.1 " || fail "monotonicity in e should fail"
    echo "$out" | grep -q "^FAIL $f:[0-9]*  slow u is decreasing in de ± 0.1 " || fail "monotonicity in de should fail"
    [ "$(echo "$out" | grep -c '^FAIL ')" = 4 ] || fail "exactly four properties should fail"
    new_u=$(fz eval "$f" --at e=0.5,de=0 | tail -1 | cut -d, -f3)
    python3 - "$f" "$new_u" <<'PY'
import sys
p, u = sys.argv[1], float(sys.argv[2])
s = open(p).read()
s = s.replace("        u is odd          # Table 1 is odd-symmetric: u(-e, -de) = -u(e, de)\n", "")
s = s.replace("u(e = 0.5, de = 0) ≈ -0.33 ± 0.01", "u(e = 0.5, de = 0) ≈ %.4f ± 0.01" % u)
s = "".join(l for l in s.splitlines(True) if "slow u is decreasing in" not in l)
open(p, "w").write(s)
PY
    fz test "$f" | tail -1 || fail "fz test $f after updating the properties"
}

# fz diff OLD NEW exits 1 and names the cell; alpha is unchanged.
diff_names_the_cell() {
    local out code
    set +e; out=$(fz diff "$1" "$2"); code=$?; set -e
    echo "$out"
    [ "$code" = 1 ] || fail "fz diff should exit 1 (behaviour differs), got $code"
    echo "$out" | grep -qF 'table `u`, row Z (de), column PS (e) — de is Z and e is PS: `u is NS` → `u is NM`' \
        || fail "fz diff should name the cell"
    echo "$out" | grep -q 'self_tuning.u: max |Δ| = ' || fail "fz diff should give max |Δ| of u"
    echo "$out" | grep -q 'self_tuning.alpha: no behaviour change' || fail "alpha does not change"
}

step "0. build fz and the tests that read the rule files (no-op when CI has built them)"
failed=$(run_tests "$dir_tests") # fmt is fuzzy-dsl's: its build builds fz
[ -x "$fz_bin" ] || fail "cargo test did not build $fz_bin"
[ -z "$failed" ] || { tail -100 "$tmp/test.log"; fail "the tests fail before any edit: $failed"; }

# --- A. a rule file of the user's own --------------------------------------------------
step "A0. cp rules/self_tuning.fz $mine; its behaviour snapshot is reviewed and accepted"
cp rules/self_tuning.fz "$mine"
failed=$(run_tests "$dir_tests")
expect "$failed" "rule_snapshots rules_behaviour" "$mine_snap.new"
mv "$mine_snap.new" "$mine_snap" # what `cargo insta accept` does
failed=$(run_tests "$dir_tests")
expect "$failed" "" ""

step "A1. edit $mine: Table 1, row Z, column PS: NS -> NM"
cp "$mine" "$tmp/mine_before.fz"
edit_cell "$mine"

step "A2. fz check $mine (passes)"
fz check "$mine" || fail "fz check $mine"

step "A3. fz test $mine (four properties fail; the change is intended: update them)"
test_and_update_properties "$mine"

step "A4. fz diff (the version before the edit) $mine"
diff_names_the_cell "$tmp/mine_before.fz" "$mine"

step "A5. cargo test --no-fail-fast: only $mine's behaviour snapshot"
failed=$(run_tests "$dir_tests")
expect "$failed" "rule_snapshots rules_behaviour" "$mine_snap.new"
grep -q "behaviour snapshots changed or missing for: $mine" "$tmp/test.log" \
    || fail "rules_behaviour should name $mine"
rm -f "$mine" "$mine_snap" "$mine_snap.new"

# --- B. the paper's file -----------------------------------------------------------------
step "B1. edit rules/self_tuning.fz: Table 1, row Z, column PS: NS -> NM"
edit_cell rules/self_tuning.fz

step "B2. fz check rules/self_tuning.fz (passes)"
fz check rules/self_tuning.fz || fail "fz check"

step "B3. fz test rules/self_tuning.fz (four properties fail; update them)"
test_and_update_properties rules/self_tuning.fz

step "B4. fz diff HEAD:rules/self_tuning.fz rules/self_tuning.fz"
diff_names_the_cell HEAD:rules/self_tuning.fz rules/self_tuning.fz

step "B5. cargo test --no-fail-fast: the paper's two snapshots and the two reference-grid tests"
failed=$(run_tests all)
expect "$failed" "$(printf '%s\n' \
    'cli eval_matches_reference_csv' \
    'codegen_snapshot self_tuning' \
    'reference paper_system_matches_reference_grid' \
    'rule_snapshots rules_behaviour')" "$(printf '%s\n' \
    'tests/snapshots/codegen_snapshot__self_tuning.snap.new' \
    'tests/snapshots/rule_snapshots__rules_behaviour@self_tuning.fz.snap.new')"
# Each of the two tests' panic messages (found by their own opening words, wherever libtest
# puts them in the log) says which value is expected and that the file is the paper's.
note="this file is the paper's Tables 1 and 2 as printed"
check_message() { # $1 test name, $2 the opening words of its assertion message (a regex)
    grep -q "^$2.*expected .*$note" "$tmp/test.log" && return
    echo "--- what the log says about $1:"
    grep -n -A12 "$1" "$tmp/test.log" | head -60
    fail "$1: its message should say which value is expected and that the file is the paper's"
}
check_message eval_matches_reference_csv 'fz eval rules/self_tuning\.fz: \(u\|alpha\) at ('
check_message paper_system_matches_reference_grid 'rules/self_tuning\.fz: \(u\|alpha\)('
echo; echo "review_loop: ok (${SECONDS}s)"
