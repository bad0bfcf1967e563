#!/usr/bin/env bash
# A picture of a report's episode viewer alone, as README's docs/report_viewer.png is made:
#   scripts/report_screenshot.sh [REPORT.html [EPISODE [OUT.png]]]
# Defaults: runs/demo/report.html (what scripts/demo.sh leaves), episode 62 (the viewer's list
# index: in the demo a smartway_oracle_predicted episode; past the end shows the last one) and
# docs/report_viewer.png, both paths in this repository; paths given are from the current folder.
# Headless chromium opens REPORT at #episode=EPISODE&only=viewer (report.js then hides every
# other section) and writes a 1300 x 1500 PNG.
# Exit 2: no such report or a bad EPISODE; 1: chromium missing or it wrote no picture.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
report=${1:-$root/runs/demo/report.html}
episode=${2:-62}
out=${3:-$root/docs/report_viewer.png}
if [[ ! -f $report ]]; then
  echo "report_screenshot: no report at $report (scripts/demo.sh writes runs/demo/report.html)" >&2
  exit 2
fi
if [[ ! $episode =~ ^[0-9]+$ ]]; then
  echo "report_screenshot: EPISODE must be a list index (0, 1, ...), got '$episode'" >&2
  exit 2
fi
if ! command -v chromium > /dev/null; then
  echo "report_screenshot: chromium is missing: scripts/install_deps.sh installs it" >&2
  exit 1
fi
tmp="$out.tmp.png"  # written beside OUT and renamed, so a failed run keeps the old picture
profile=$(mktemp -d)
trap 'rm -rf "$profile" "$tmp"' EXIT  # a failed run leaves no temporary picture either
mkdir -p "$(dirname "$out")"
rm -f "$tmp"
chromium --headless=new --no-sandbox --disable-gpu --no-first-run --disable-background-networking \
  --disable-component-update --disable-sync --hide-scrollbars --user-data-dir="$profile" \
  --window-size=1300,1500 --virtual-time-budget=10000 --screenshot="$(realpath -m "$tmp")" \
  "file://$(realpath "$report")#episode=$episode&only=viewer" > "$profile/log.txt" 2>&1 || true
if [[ ! -s $tmp ]]; then
  echo "report_screenshot: chromium wrote no picture; its log:" >&2
  cat "$profile/log.txt" >&2
  exit 1
fi
mv -f "$tmp" "$out"
echo "report_screenshot: $out (episode $episode of $report)"
