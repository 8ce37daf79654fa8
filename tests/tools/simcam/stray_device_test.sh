#!/bin/sh
# stray_device_test.sh <run-in-own-network> <test_simcam> <gridscan-simcam>: a gridscan-simcam left
# running on 127.0.0.1 cannot answer the GigE tests. In a network namespace standing for the host
# (so that no other process on this machine meets the stray device), a stray simcam serves
# 127.0.0.1; test_simcam through run-in-own-network, as ctest runs it, must pass, and run without
# it must fail at once saying another device answers.
set -eu
wrapper=$1 tests=$2 simcam=$3
if [ "${STRAY_TEST_INSIDE:-}" != 1 ]; then
  if ! unshare --net true 2>/dev/null; then
    echo "stray_device_test: cannot make a network namespace (not root?)" >&2
    exit 1
  fi
  STRAY_TEST_INSIDE=1 exec unshare --net -- sh -c 'ip link set lo up && exec "$0" "$@"' "$0" "$@"
fi

log=$(mktemp)
trap 'kill "$stray" 2>/dev/null; wait "$stray" 2>/dev/null; rm -f "$log"' EXIT
"$simcam" --interface 127.0.0.1 --serial STRAY --sensor 1280x1024 >"$log" 2>&1 &
stray=$!
i=0
until grep -q "serving" "$log"; do
  i=$((i + 1))
  if [ $i -gt 600 ] || ! kill -0 "$stray" 2>/dev/null; then
    echo "stray_device_test: the stray simcam did not come up:" >&2
    cat "$log" >&2
    exit 1
  fi
  sleep 0.1
done

filter='SimcamGige.BadParametersGiveClearErrors:SimcamGige.AProjectorWithNoSimcamSaysSo'
echo "== with the stray simcam serving 127.0.0.1, through $wrapper"
"$wrapper" "$tests" --gtest_filter="$filter"

echo "== and without a namespace of its own"
if out=$("$tests" --gtest_filter="$filter" 2>&1); then
  echo "$out"
  echo "stray_device_test: the tests passed with a stray device answering them" >&2
  exit 1
fi
echo "$out"
expected="another GigE Vision device answers on 127.0.0.1:3956"
if ! echo "$out" | grep -q "$expected"; then
  echo "stray_device_test: they failed, but not saying '$expected'" >&2
  exit 1
fi
echo "== they failed saying: $expected"
