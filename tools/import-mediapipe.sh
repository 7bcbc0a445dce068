#!/usr/bin/env bash
# Reproducibly import the MediaPipe canonical face mesh into oris-face's assets.
#
#   tools/import-mediapipe.sh            # writes crates/oris-face/assets/mediapipe/canonical_face.obj
#
# Fetches the pinned npm package with `npm pack` (the npm registry is the only
# network it needs), unpacks it in a temp dir and runs the
# oris-import-mediapipe tool on it. The output is deterministic: running this
# again must leave `git diff` empty.
set -euo pipefail

PACKAGE="@mediapipe/face_mesh"
VERSION="0.4.1657299874"

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$root/crates/oris-face/assets/mediapipe/canonical_face.obj"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

echo "fetching $PACKAGE@$VERSION" >&2
tarball="$(cd "$tmp" && npm pack --silent "$PACKAGE@$VERSION" | tail -n 1)"
tar -xzf "$tmp/$tarball" -C "$tmp"

mkdir -p "$(dirname "$out")"
cd "$root"
cargo run -q -p oris-import-mediapipe -- "$tmp/package" "$out"
