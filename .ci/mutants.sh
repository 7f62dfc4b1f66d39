#!/usr/bin/env bash
# Mutation testing of one module or of a change (docs/TESTING.md), not part of the README's test
# command: installs cargo-mutants (crates.io, pinned) when it is missing, then runs it on a
# throw-away git worktree of HEAD with --in-place, in a target folder of its own
# (NAVREC_MUTANTS_TARGET, default target-mutants/ beside target/: seeded once from target/ when it
# does not exist yet), so that only navrec is rebuilt per mutant (the Rerun SDK and the other
# dependencies are not) and a build in the checkout can go on meanwhile. navrec is built there
# with 16 codegen units and opt-level 1 instead of 1 and 3 (a mutant builds in well under a
# minute; the tests' answers do not depend on it: Rust does not reorder floating-point maths).
#
#   .ci/mutants.sh src/experiment/report/stats.rs -- --lib --test=suite
#   .ci/mutants.sh src/fuzzy/mod.rs -- --lib                        # unit tests only: fast
#   .ci/mutants.sh --iterate src/fuzzy/mod.rs -- --lib --test=suite # the survivors, with the suite
#   git diff main > /tmp/change.diff && .ci/mutants.sh --in-diff /tmp/change.diff -- --lib
#
# Everything before `--` goes to cargo mutants (a file to mutate, --in-diff FILE, or an option such
# as --iterate, --baseline skip, -F REGEX), everything after it to cargo's build and test of each
# mutant (which test binaries to build and run: every mutant builds only those). Results:
# out/mutants/<files>/mutants.out/, named by the files mutated (not by the tests), so that a
# second run with --iterate tests only the mutants the first one did not catch.
# A mutant's tests are stopped after NAVREC_MUTANTS_TIMEOUT seconds (default 300; the unit tests
# of one module take a few seconds, so 60 finds a mutant that hangs them sooner).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
VERSION=27.1.0
if ! cargo mutants --version 2>/dev/null | grep -q "$VERSION"; then
    cargo install cargo-mutants --locked --version "$VERSION"
fi
mutants_args=()
files=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
    case "$1" in
        --in-diff) mutants_args+=("--in-diff" "$(realpath "$2")"); files+=("$2"); shift 2 ;;
        --baseline|-F|--re|-e|--exclude|-E|--exclude-re|-t|--timeout)
            mutants_args+=("$1" "$2"); shift 2 ;;
        -*) mutants_args+=("$1"); shift ;;
        *) mutants_args+=("-f" "$1"); files+=("$1"); shift ;;
    esac
done
[ "${1:-}" = "--" ] && shift
for a in "$@"; do mutants_args+=("-C" "$a"); done
name=$(printf '%s' "${files[*]:-all}" | sed 's|src/||g' | tr -c 'A-Za-z0-9._-' '_' | tail -c 60)
OUT="$ROOT/out/mutants/$name"
mkdir -p "$OUT"
WT=$(mktemp -d /tmp/navrec-mutants.XXXX)
# A mutant of the atomic writer can replace a device the tests write to (`-o /dev/full`) with a
# regular file, as root: put the devices back when the run ends, and say so.
restore_devices() {
    for dev in "full 1 7" "null 1 3"; do
        set -- $dev
        if [ ! -c "/dev/$1" ] && [ "$(id -u)" -eq 0 ]; then
            echo "warning: /dev/$1 was replaced by a mutant's test; restoring the device" >&2
            rm -f "/dev/$1" && mknod -m 666 "/dev/$1" c "$2" "$3"
        fi
    done
}
trap 'restore_devices; git -C "$ROOT" worktree remove --force "$WT" >/dev/null 2>&1 || true' EXIT
git worktree add --detach "$WT" HEAD >/dev/null
TARGET=${NAVREC_MUTANTS_TARGET:-$ROOT/target-mutants}
if [ ! -d "$TARGET" ] && [ -d "$ROOT/target/release" ]; then
    mkdir -p "$TARGET" && cp -a "$ROOT/target/release" "$TARGET/"
fi
status=0
(cd "$WT" && CARGO_TARGET_DIR="$TARGET" cargo mutants --in-place --profile release \
    --timeout "${NAVREC_MUTANTS_TIMEOUT:-300}" -o "$OUT" -C --config=profile.release.package.navrec.codegen-units=16 \
    -C --config=profile.release.package.navrec.opt-level=1 \
    -C --config=profile.release.incremental=true \
    "${mutants_args[@]}") || status=$?
echo "results: out/mutants/$name/mutants.out/ (caught.txt, missed.txt, unviable.txt, timeout.txt)"
# cargo mutants exits 2 when mutants were missed: that is a finding, not a failure to run.
exit $status
