#!/usr/bin/env bash
# Checks in a real browser (headless Chromium) that a sweep report renders and shows its
# plots: loads the page, lets its script measure every plot after layout, reads the
# result back from the DOM (--dump-dom), and takes a screenshot.
#
#   bash scripts/check-report.sh [REPORT.html]
#
# Without an argument it makes a report first: `sweeps/ci-smoke.toml` run locally with
# target/debug/seaband (SEABAND overrides), merged and reported into a temporary
# directory. Installs Debian's chromium if it is missing. The screenshot is left at
# SHOT (default: a temporary file, printed).
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$(date +%s)
say() { printf '[check-report %3ss] %s\n' "$(($(date +%s) - t0))" "$*"; }

if ! command -v chromium >/dev/null; then
  say "installing chromium"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends chromium fonts-dejavu-core >/dev/null
fi

tmp=$(mktemp -d /tmp/seaband-check-report.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
report=${1:-}
if [ -z "$report" ]; then
  seaband=${SEABAND:-target/debug/seaband}
  [ -n "${SEABAND:-}" ] || cargo build -q -p seaband-sim --bin seaband
  "$seaband" sweep sweeps/ci-smoke.toml --out "$tmp/shards" --quiet >/dev/null
  "$seaband" sweep merge "$tmp/shards" -o "$tmp/results.parquet" >/dev/null
  "$seaband" sweep report "$tmp/results.parquet" -o "$tmp/report.html" >/dev/null
  report="$tmp/report.html"
fi
[ -s "$report" ] || { echo "no report at $report" >&2; exit 2; }
url="file://$(cd "$(dirname "$report")" && pwd)/$(basename "$report")"
shot=${SHOT:-$tmp/report.png}

chrome() {
  timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --disable-dev-shm-usage --hide-scrollbars --user-data-dir="$tmp/profile-$1" "${@:2}" 2>"$tmp/chromium-$1.log"
}
chrome dom --dump-dom "$url" > "$tmp/dom.html" || { cat "$tmp/chromium-dom.log" >&2; exit 1; }
chrome shot --window-size=1400,3600 --screenshot="$shot" "$url" >/dev/null || { cat "$tmp/chromium-shot.log" >&2; exit 1; }

body=$(grep -o '<body[^>]*>' "$tmp/dom.html" | head -n1)
attr() { sed -n "s/.* $1=\"\\([^\"]*\\)\".*/\\1/p" <<<"$body"; }
expected=$(attr data-plots-expected)
plots=$(attr data-plots)
drawn=$(attr data-plots-drawn)
sizes=$(attr data-plot-sizes)
say "expected $expected plots; the browser found ${plots:-none}, drawn ${drawn:-none}: $sizes"
[ -n "$expected" ] && [ "$expected" -gt 0 ] || { echo "the page declares no plots" >&2; exit 1; }
[ "$plots" = "$expected" ] && [ "$drawn" = "$expected" ] || { echo "not every plot rendered" >&2; exit 1; }
for s in $sizes; do # WIDTHxHEIGHT:MARKS
  w=${s%%x*}; rest=${s#*x}; h=${rest%%:*}; marks=${s##*:}
  [ "$w" -ge 300 ] && [ "$h" -ge 200 ] && [ "$marks" -ge 10 ] || { echo "a plot rendered too small or empty: $s" >&2; exit 1; }
done
[ -s "$shot" ] || { echo "no screenshot" >&2; exit 1; }
if [ -z "${SHOT:-}" ]; then cp "$shot" /tmp/seaband-report-check.png; shot=/tmp/seaband-report-check.png; fi
say "PASS: the report renders in $(chromium --version 2>/dev/null | head -n1) with all $drawn plots; screenshot $shot"
