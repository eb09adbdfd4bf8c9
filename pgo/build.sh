#!/usr/bin/env bash
# Builds a profile-guided `crumble` into target/pgo/crumble: the command line and threads
# (features cli, parallel; no viewer), compiled a second time with the branch and call counts of
# a training run of the first, instrumented build. Its results are the default build's, bit for
# bit: a profile changes how the code is laid out and inlined, not the arithmetic (Rust does not
# reorder floating-point operations), and this script checks that the two give the same states.
# For long headless runs: test B, sweeps, calibrations, benchmarks.
#
#   pgo/build.sh                   build, then check the state hashes against the default build
#   pgo/build.sh --report FILE     also time both builds, taking turns (pgo/compare.py), into FILE
#
# Needs llvm-profdata of the compiler's own LLVM: `rustup component add llvm-tools`.
set -euo pipefail
cd "$(dirname "$0")/.."

report=""
case "${1:-}" in
  "") ;;
  --report) report=${2:?"--report needs a file, e.g. docs/profile-guided.md"} ;;
  *) echo "usage: pgo/build.sh [--report FILE]" >&2; exit 2 ;;
esac

if ! command -v python3 >/dev/null; then
  echo "pgo/build.sh: python3 is missing (pgo/compare.py checks the build against the default one)" >&2
  exit 1
fi
host=$(rustc -vV | sed -n 's/^host: //p')
profdata="$(rustc --print sysroot)/lib/rustlib/$host/bin/llvm-profdata"
if [ ! -x "$profdata" ]; then
  echo "pgo/build.sh: $profdata is missing: install it with \`rustup component add llvm-tools\`" >&2
  exit 1
fi

features=(--no-default-features --features cli,parallel)
work="$PWD/target/pgo"
rm -rf "$work/profiles" "$work/training"
mkdir -p "$work/profiles" "$work/training"

echo "pgo/build.sh: 1/4 the instrumented build (target/pgo/instrumented)"
RUSTFLAGS="-Cprofile-generate=$work/profiles" CARGO_TARGET_DIR="$work/instrumented" \
  cargo build --release "${features[@]}" --bin crumble

echo "pgo/build.sh: 2/4 the training runs of pgo/training.txt (their output in target/pgo/training)"
trainee="$work/instrumented/release/crumble"
grep -v '^#' pgo/training.txt | while read -r name args; do
  [ -n "$name" ] || continue
  log="$work/training/$name.log"
  # shellcheck disable=SC2086 # the arguments are words
  if ! "$trainee" run $args --out "$work/training/$name" > "$log" 2>&1; then
    echo "pgo/build.sh: the training run $name (crumble run $args) failed; its log ends:" >&2
    tail -n 20 "$log" >&2
    exit 1
  fi
done

echo "pgo/build.sh: 3/4 merging the profiles (target/pgo/crumble.profdata)"
"$profdata" merge -o "$work/crumble.profdata" "$work"/profiles/*.profraw

echo "pgo/build.sh: 4/4 the profile-guided build (target/pgo/optimized)"
# CRUMBLE_PROFILE_GUIDED tells the benchmarks' reports which build wrote them.
RUSTFLAGS="-Cprofile-use=$work/crumble.profdata" CRUMBLE_PROFILE_GUIDED=1 \
  CARGO_TARGET_DIR="$work/optimized" cargo build --release "${features[@]}" --bin crumble
cp "$work/optimized/release/crumble" "$work/crumble"

echo "pgo/build.sh: checking its states against the default build's (cargo build --release)"
cargo build --release --bin crumble
python3 pgo/compare.py target/release/crumble "$work/crumble" ${report:+--report "$report"}
echo "pgo/build.sh: built target/pgo/crumble"
