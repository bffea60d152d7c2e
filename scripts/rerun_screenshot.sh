#!/usr/bin/env bash
# A screenshot of a Rerun recording in Rerun's web viewer, in headless Chromium (software WebGL):
#   scripts/rerun_screenshot.sh out/run/run.rrd docs/img/rerun_example.png [wait_s]
# Needs rerun-sdk (its `rerun` command), Debian's chromium and Node.js; playwright-core is installed
# with npm into a temporary folder. The depth images (not in the layout) are filtered out of the copy
# shown, and the copy is compacted (`rerun rrd optimize`: the paper's example's ~2,900
# chunks into ~130), so the web viewer, which ingests a few chunks per frame and renders each frame in
# software here, loads the whole run; it follows the data as it loads, so the picture shows the
# recording up to where it got within wait_s (default 240 s).
set -euo pipefail
RRD=$1; OUT=$(realpath -m "$2"); WAIT=${3:-240}
BIN=${RERUN:-$(dirname "${PYTHON:-.venv/bin/python}")/rerun}
TMP=$(mktemp -d)
export RERUN_ANALYTICS=0
"$BIN" rrd filter --drop-entity /world/robot/base/head_camera/depth "$RRD" -o "$TMP/filtered.rrd"
"$BIN" rrd optimize --max-rows 4096 --max-size 4MiB "$TMP/filtered.rrd" -o "$TMP/small.rrd"
"${PYTHON:-.venv/bin/python}" -c "
import rerun as rr, sys
from quadrupedgpt.agent.rerun import blueprint
from quadrupedgpt.world.scenarios import make_world
blueprint(rr, make_world('bed_grass_clothes')).save('quadrupedgpt', sys.argv[1])" "$TMP/layout.rbl"
if (exec 3<>/dev/tcp/127.0.0.1/9093) 2>/dev/null; then
  echo "error: port 9093 is taken (a viewer left running?); stop it first" >&2; exit 2
fi
"$BIN" --web-viewer --web-viewer-port 9093 --port 9879 --renderer webgl "$TMP/small.rrd" "$TMP/layout.rbl" > "$TMP/viewer.log" 2>&1 &
VIEWER=$!
# the `rerun` command is a wrapper: the viewer is its child, which must go too (else it keeps serving
# this recording on the port, to the next run of this script)
trap 'pkill -P $VIEWER 2>/dev/null || true; kill $VIEWER 2>/dev/null || true; rm -rf "$TMP"' EXIT
(cd "$TMP" && npm install --silent playwright-core@1 > /dev/null)
cat > "$TMP/shot.js" <<'JS'
const { chromium } = require('playwright-core');
(async () => {
  const [url, out, waitMs] = process.argv.slice(2);
  const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox',
    '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync', '--ignore-gpu-blocklist'] });
  const page = await browser.newPage({ viewport: { width: 1600, height: 1000 } });
  await page.goto(url);
  await page.waitForTimeout(parseInt(waitMs));
  await page.screenshot({ path: out, timeout: 240000, animations: 'disabled' });
  await browser.close();
})();
JS
sleep 3
(cd "$TMP" && node shot.js "http://127.0.0.1:9093/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A9879%2Fproxy&renderer=webgl" "$OUT" $((WAIT * 1000)))
echo "wrote $OUT"
