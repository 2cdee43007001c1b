#!/usr/bin/env bash
# A ward on this machine, by hand (BENCHMARKS.md): the router, N simulated stations each with a
# headless clock session played by its virtual patient (low spin), a probe station with no app,
# and `rehab-bench ward` as the console through the router.
#   scripts/bench_ward.sh [N] [SECONDS]     (release build: cargo build --release first)
# PRIORITY=normal runs the stations' control loops and haptic threads in the normal class instead
# of SCHED_FIFO (`--loop-priority`, `--haptic-priority`): the same run without real-time threads.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-6}
PRIORITY=${PRIORITY:-fifo}
SECONDS_RUN=${2:-120}
BIN=${BIN:-target/release}
export REHAB_ASSETS="$PWD/assets"
DIR=$(mktemp -d /tmp/rehab-ward-bench.XXXXXX)
PORT=$((20000 + RANDOM % 20000))
trap 'kill $(jobs -p) 2>/dev/null || true; wait 2>/dev/null || true' EXIT
{
  echo "name = \"bench\""
  echo "[router]"
  echo "listen = \"tls/127.0.0.1:$PORT\""
  echo "connect = \"tls/127.0.0.1:$PORT\""
  echo "hosts = [\"127.0.0.1\"]"
  echo "[[station]]"; echo "id = \"probe\""
  for i in $(seq 1 "$N"); do echo "[[station]]"; echo "id = \"bed$i\""; done
  echo "[[console]]"; echo "name = \"bench\""
} > "$DIR/ward.toml"
cd "$DIR"
"$OLDPWD/$BIN/rehab" pki init --dir pki --ward bench > /dev/null
"$OLDPWD/$BIN/rehab" pki issue --dir pki --ward ward.toml > /dev/null
"$OLDPWD/$BIN/rehab" ward config --ward ward.toml --out zenoh > /dev/null
R="$OLDPWD/$BIN/rehab"; D="$OLDPWD/$BIN/rehab-device"; B="$OLDPWD/$BIN/rehab-bench"
"$R" router --config zenoh/router.json5 2> router.log &
ROUTER=$!
sleep 1
LAST=$((SECONDS_RUN + 40))
"$D" --sim planar --id probe --listen "tcp/127.0.0.1:$((PORT + 1))" --spin-us 0 \
  --duration "$LAST" --ward zenoh/station-probe.json5 2> probe.log &
for i in $(seq 1 "$N"); do
  P=$((PORT + 1 + i))
  "$D" --sim planar --patient healthy --id "bed$i" --listen "tcp/127.0.0.1:$P" --spin-us 0 \
    --loop-priority "$PRIORITY" \
    --duration "$LAST" --ward "zenoh/station-bed$i.json5" 2> "bed$i.log" &
done
sleep 2
for i in $(seq 1 "$N"); do
  P=$((PORT + 1 + i))
  "$R" --connect "tcp/127.0.0.1:$P" --data-dir "data$i" session --headless --device "id:bed$i" \
    --exercise clock_planar --duration $((SECONDS_RUN + 20)) --patient-id "p-$i" \
    --haptic-priority "$PRIORITY" \
    > "session$i.log" 2>&1 &
done
sleep 5
STATIONS=probe$(for i in $(seq 1 "$N"); do printf ',bed%s' "$i"; done)
/usr/bin/time -v "$B" ward --config zenoh/console-bench.json5 --probe probe \
  --stations "$STATIONS" --seconds "$SECONDS_RUN" --router-pid "$ROUTER" 2> bench.time
grep -E "Maximum resident" bench.time | sed 's/^\s*/  bench console /'
echo "  router peak RSS: $(grep VmHWM /proc/$ROUTER/status | awk '{print $2, $3}')"
echo "  (files in $DIR)"
