#!/usr/bin/env bash
# Builds the browser viewer into web/pkg/ (the wasm module and its JavaScript glue).
# Needs the wasm32-unknown-unknown target and wasm-bindgen-cli of exactly the wasm-bindgen
# version in Cargo.lock. Serve it with: python3 -m http.server -d web 8080 --bind 127.0.0.1
set -euo pipefail
cd "$(dirname "$0")/.."

# The wasm-bindgen version the crate links against; the CLI must be the same version.
wanted=$(awk '$0 == "name = \"wasm-bindgen\"" { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
if [ -z "$wanted" ]; then
  echo "error: no wasm-bindgen in Cargo.lock" >&2
  exit 1
fi
have=$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }' || true)
if [ "$have" != "$wanted" ]; then
  echo "error: web/build.sh needs wasm-bindgen-cli $wanted (the version in Cargo.lock); found: ${have:-none}" >&2
  echo "install it with:  cargo install wasm-bindgen-cli --version $wanted" >&2
  exit 1
fi
if command -v rustup >/dev/null && ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  echo "error: the wasm32 target is missing; add it with:  rustup target add wasm32-unknown-unknown" >&2
  exit 1
fi

# CARGO_TARGET_DIR or a config file may move the target directory; cargo knows where it is.
target_dir=$(cargo metadata --format-version 1 --no-deps | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
# The viewer without the command line (feature `cli`: clap, indicatif) nor threads;
# no debug line tables (the native release profile keeps them for perf): a smaller module.
CARGO_PROFILE_RELEASE_DEBUG=false \
  cargo build --lib --release --no-default-features --features gui --target wasm32-unknown-unknown
rm -rf web/pkg
wasm-bindgen --target web --no-typescript --out-dir web/pkg \
  "$target_dir/wasm32-unknown-unknown/release/crumble.wasm"
echo "web/pkg: $(du -sh web/pkg | cut -f1) ($(du -h web/pkg/crumble_bg.wasm | cut -f1) wasm)"
