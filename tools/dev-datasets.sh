#!/usr/bin/env bash
# Unpacks the development set of the smartphone benchmark (84 recordings, <datasets>/tyrex-dev/tyrex-dev.tar.xz)
# once per machine into the attitude cache, after verifying its checksum, and prints the folder it is in.
#
#   tools/dev-datasets.sh [DATASETS]   unpack if needed; print the unpacked root (the folder holding manifest.csv)
#
# Datasets: ATTITUDE_DATASETS, else DATASETS, else ../shared/datasets beside the checkout. Cache: ATTITUDE_CACHE, else
# $XDG_CACHE_HOME/attitude, else ~/.cache/attitude. The archive is never unpacked beside itself (that folder
# may be read-only). The folder is named after the archive's checksum, so a new archive unpacks afresh; an
# interrupted unpack leaves only a temporary folder, removed by the next call. Without the archive it prints
# nothing and exits 0 (the configs and tests then use the six recordings of <datasets>/tyrex).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
datasets=${ATTITUDE_DATASETS:-${1:-$root/../shared/datasets}}
cache=${ATTITUDE_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/attitude}
archive=$datasets/tyrex-dev/tyrex-dev.tar.xz
sums=$datasets/tyrex-dev/SHA256SUMS

[ -f "$archive" ] && [ -f "$sums" ] || exit 0
expected=$(awk '$2 == "tyrex-dev.tar.xz" || $2 == "*tyrex-dev.tar.xz" {print $1}' "$sums")
[ -n "$expected" ] || { echo "$sums: no line for tyrex-dev.tar.xz" >&2; exit 1; }
dest=$cache/tyrex-dev
mkdir -p "$cache"
# One unpacker at a time (two test runs may start together); the others wait and find it done.
exec 9>"$cache/.tyrex-dev.lock"
flock 9
if [ -f "$dest/.sha256" ] && [ "$(cat "$dest/.sha256")" = "$expected" ] && [ -f "$dest/tyrex/manifest.csv" ]; then
  echo "$dest/tyrex"
  exit 0
fi
actual=$(sha256sum "$archive" | awk '{print $1}')
if [ "$actual" != "$expected" ]; then
  echo "$archive: checksum $actual, expected $expected (SHA256SUMS): not unpacked" >&2
  exit 1
fi
rm -rf "$cache"/tyrex-dev.tmp-*
tmp=$(mktemp -d "$cache/tyrex-dev.tmp-XXXXXX")
echo "unpacking $archive into $dest (once per machine)" >&2
xz -dc "$archive" | tar -x -C "$tmp"
[ -f "$tmp/tyrex/manifest.csv" ] || { echo "$archive: no tyrex/manifest.csv inside" >&2; rm -rf "$tmp"; exit 1; }
echo "$expected" >"$tmp/.sha256"
rm -rf "$dest"
mv "$tmp" "$dest"
echo "$dest/tyrex"
