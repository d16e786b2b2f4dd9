#!/usr/bin/env bash
# CTest cli.report.browser (label "browser"): bakes the built-in demo scene, writes its report
# with `overcast report` and loads the page in headless Chromium from file:// with networking
# off (browser_report.js): no console errors, every image decoded, the charts present (and a
# broken page must fail the same check); the
# screenshot is left in WORK_DIR/report.png.
# Usage: browser_report.sh OVERCAST_BINARY WORK_DIR
# Needs node, Chromium ($OVERCAST_CHROMIUM, else /usr/bin/chromium: Debian package chromium) and
# the npm package playwright-core, found at $OVERCAST_PLAYWRIGHT_CORE (its folder), else
# <repo>/.cache/npm/node_modules/playwright-core (tools/bootstrap.sh installs both). Exits 77
# (CTest skip) when one is missing, or 1 (a failure) when OVERCAST_REQUIRE_BROWSER=1 (tools/test.sh
# sets it: a skip in CI would hide a broken install).
set -euo pipefail
# here, root, bin, work and skip MESSAGE:
# shellcheck source=skip_or_fail.sh
. "$(dirname "$0")/skip_or_fail.sh" OVERCAST_REQUIRE_BROWSER "$1" "$2"

command -v node >/dev/null 2>&1 || skip "node is not installed (Debian package nodejs)"
chromium=${OVERCAST_CHROMIUM:-/usr/bin/chromium}
[ -x "$chromium" ] || skip "$chromium not found (Debian package chromium; tools/bootstrap.sh installs it)"
pw=${OVERCAST_PLAYWRIGHT_CORE:-$root/.cache/npm/node_modules/playwright-core}
[ -f "$pw/package.json" ] || skip "playwright-core not found at $pw (tools/bootstrap.sh installs it into .cache/npm)"

rm -rf "$work"
mkdir -p "$work"
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
# Relative names: the page shows them (its screenshot is docs/report.png).
(cd "$work" && "$bin" demo --out demo --no-render --json > demo.json &&
  "$bin" report demo/demo.ovc --scene demo/demo_scene.gltf -o report.html --json > report.json)
OVERCAST_CHROMIUM=$chromium node "$here/browser_report.js" "$pw" "$work/report.html" "$work/report.png"
# The checker itself must catch what it is for: a page with an undecodable image and a network
# reference fails it.
printf '%s' '<!DOCTYPE html><html><body><img src="data:image/png;base64,AAAA" alt="broken"><img src="http://example.invalid/x.png" alt="net"></body></html>' > "$work/bad.html"
if OVERCAST_CHROMIUM=$chromium node "$here/browser_report.js" "$pw" "$work/bad.html" "$work/bad.png" > "$work/bad.log" 2>&1; then
  echo "FAIL: browser_report.js passed a page with a broken image and a network reference"
  exit 1
fi
grep -q "image not decoded: broken" "$work/bad.log" && grep -q "example.invalid" "$work/bad.log" ||
  { echo "FAIL: browser_report.js did not name the broken image and the request:"; cat "$work/bad.log"; exit 1; }
echo "ok: the page passed, a broken page was caught"
