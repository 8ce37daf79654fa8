#!/bin/sh
# vm.systemd_unit's checks (docs/systemd.md, "Tests"), run as root by gridscan-vm-test.service in
# the Debian root tests/systemd/vm/run boots, once multi-user.target is up: gridscand's installed
# unit under the real systemd. Each check prints one "report:" line; the exit status is the number
# of checks that failed.
set -u

here=/usr/local/lib/gridscan-vm-test
export PYTHONPATH=$here/python
config=/usr/local/etc/gridscan/gridscand.toml
unit=gridscand.service
failed=0

report() { echo "report: $*"; }
verdict() {  # verdict NAME TRUE-OR-NOT DETAILS...
  name=$1 ok=$2
  shift 2
  if [ "$ok" = yes ]; then report "$name: ok: $*"; else report "$name: FAILED: $*"; failed=$((failed + 1)); fi
}
prop() { systemctl show -p "$1" --value "$unit"; }
journal() { journalctl --sync; journalctl -u "$unit" -o cat --no-pager; }
# wait_for CONDITION: polls a shell condition once a second, for at most 120 tries of the guest's
# clock; a bound against a hang, not a timing assertion.
wait_for() {
  tries=0
  until eval "$1"; do
    tries=$((tries + 1))
    [ $tries -lt 120 ] || return 1
    sleep 1
  done
}
# A client as a member of the group gridscan, as docs/systemd.md says may use the ipc sockets.
client() { setpriv --reuid=tester --regid=tester --init-groups python3 "$here/scan.py" "$@"; }

# What docs/systemd.md's "Install and enable" does after `cmake --install` (done before boot), and
# a small sensor: TCG is slow, and what matters is that the scan goes through the unit.
cat >>"$config" <<'EOF'

# vm.systemd_unit: a small simulated sensor for the VM.
[simulation]
sensor = [160, 128]
EOF
systemd-sysusers
udevadm control --reload && udevadm trigger
systemctl daemon-reload
useradd --no-create-home --groups gridscan tester
report "setup: $(id gridscan)"

# 1. READY=1: `systemctl enable --now` (docs/systemd.md) of a Type=notify unit returns once it
# came. Enabled, the unit stays loaded when it is stopped, so its exit status can be read then.
systemctl enable --now "$unit"
rc=$?
active=$(prop ActiveState) status=$(prop StatusText) pid=$(prop MainPID)
user=$(stat -c %U "/proc/$pid")
ok=no
case "$status" in "idle, "*) [ $rc = 0 ] && [ "$active" = active ] && [ "$user" = gridscan ] && ok=yes ;; esac
verdict ready $ok "systemctl enable --now exit $rc, ActiveState=$active, StatusText=\"$status\", MainPID $pid runs as $user"

# 2. A scan through the Python client over the unit's ipc socket.
if out=$(client scan); then
  set -- $out
  scanned=$1
  verdict scan yes "1 patch over ipc:///run/gridscan/control as a member of group gridscan: id $1, $2 of $3 depth values finite"
else
  scanned=""
  verdict scan no "the client failed: $out"
fi

# 3. The watchdog: a 3 s WatchdogSec drop-in, then SIGSTOP stops the whole process, acquisition
# loop included; systemd must kill it and restart it, and the spool keeps the patch.
mkdir -p /run/systemd/system/$unit.d
printf '[Service]\nWatchdogSec=3s\n' >/run/systemd/system/$unit.d/watchdog.conf
systemctl daemon-reload
systemctl restart "$unit"
hung=$(prop MainPID) before=$(prop NRestarts)
kill -STOP "$hung"
wait_for '[ "$(prop NRestarts)" = 1 ] && [ "$(prop ActiveState)" = active ]'
after=$(prop NRestarts) active=$(prop ActiveState) pid=$(prop MainPID)
timeouts=$(journal | grep -c "Watchdog timeout")
listed=$(client list | tr '\n' ' ')
ok=no
[ "$before" = 0 ] && [ "$after" = 1 ] && [ "$active" = active ] && [ "$pid" != "$hung" ] &&
  [ "$timeouts" -ge 1 ] && [ -n "$scanned" ] && echo " $listed" | grep -q " $scanned " && ok=yes
verdict watchdog $ok "WatchdogSec=3s, MainPID $hung stopped: $timeouts watchdog timeout(s) logged," \
  "NRestarts $before -> $after, MainPID $pid, ActiveState=$active, stored ids after: $listed(scanned $scanned)"
rm -r /run/systemd/system/$unit.d
systemctl daemon-reload
systemctl restart "$unit"

# 4. The hardening, in the service's own mount namespace as its user: only the state directory
# (and a /tmp of its own) is writable.
pid=$(prop MainPID)
as_service() { nsenter -t "$pid" -m setpriv --reuid=gridscan --regid=gridscan --init-groups "$@"; }
ok=yes details=""
# ProtectSystem=strict makes /usr, /etc and /var/lib read-only (EROFS, not only the EACCES of
# their owners); ProtectHome=yes leaves /home and /root inaccessible.
for dir in /usr /etc /var/lib /home /root; do
  if err=$(as_service sh -c "echo x >$dir/gridscan-probe" 2>&1); then
    ok=no details="$details $dir: written;"
  else
    case "$dir:$err" in
      /home:*"Permission denied"* | /root:*"Permission denied"* | *"Read-only file system"*) ;;
      *) ok=no ;;
    esac
    details="$details $dir: ${err##*: };"
  fi
done
# Root in that namespace too: the file system is read-only, not just owned by another user.
if err=$(nsenter -t "$pid" -m sh -c "echo x >/usr/gridscan-probe" 2>&1); then
  ok=no details="$details /usr as root: written;"
else
  case "$err" in *"Read-only file system"*) ;; *) ok=no ;; esac
  details="$details /usr as root: ${err##*: };"
fi
state=$(tr '\0' '\n' <"/proc/$pid/environ" | sed -n 's/^STATE_DIRECTORY=//p')
if [ "$state" = /var/lib/gridscan ] && as_service sh -c "echo x >$state/gridscan-probe && rm $state/gridscan-probe"; then
  details="$details \$STATE_DIRECTORY $state: written;"
else
  ok=no details="$details \$STATE_DIRECTORY '$state': not writable;"
fi
if as_service sh -c "echo x >/tmp/gridscan-probe" && [ ! -e /tmp/gridscan-probe ]; then
  details="$details /tmp: its own"
else
  ok=no details="$details /tmp: shared with the host's"
fi
verdict hardening_files $ok "as gridscan in MainPID $pid's mount namespace:$details"

# DevicePolicy=closed: the unit's device cgroup refuses /dev/vda even to root, which may read it
# outside; /dev/null, a standard pseudo device, opens.
cgroup=/sys/fs/cgroup$(prop ControlGroup)
outside=$(dd if=/dev/vda of=/dev/null bs=512 count=1 2>/dev/null && echo read)
inside=$(sh -c 'echo $$ >"$1/cgroup.procs" && exec dd if=/dev/vda of=/dev/null bs=512 count=1' sh "$cgroup" 2>&1)
null=$(sh -c 'echo $$ >"$1/cgroup.procs" && dd if=/dev/null of=/dev/null count=1 2>/dev/null && echo read' sh "$cgroup")
ok=no
case "$inside" in *"Operation not permitted"*) [ "$outside" = read ] && [ "$null" = read ] && ok=yes ;; esac
verdict hardening_devices $ok "/dev/vda outside the unit's cgroup: $outside; inside: ${inside##*: }; /dev/null inside: $null"

# 5. systemctl stop: SIGTERM, gridscand logs that it stops and exits 0.
earlier=$(journal | grep -c "^gridscand: stopping")
systemctl stop "$unit"
rc=$?
code=$(prop ExecMainCode) status=$(prop ExecMainStatus) result=$(prop Result)
stopping=$(($(journal | grep -c "^gridscand: stopping") - earlier))
ok=no
[ $rc = 0 ] && [ "$code" = 1 ] && [ "$status" = 0 ] && [ "$result" = success ] && [ "$stopping" = 1 ] && ok=yes
verdict stop $ok "systemctl stop exit $rc, ExecMainCode=$code (1: exited) ExecMainStatus=$status, Result=$result, \"gridscand: stopping\" logged $stopping time(s) by this stop"

# 4, continued: a store outside the state directory fails the start, the daemon saying why.
cp "$config" "$config.orig"
printf '\n[store]\ndirectory = "/var/lib/elsewhere"\n' >>"$config"
systemctl start "$unit"
rc=$?
systemctl stop "$unit"  # Restart=on-failure would keep trying
line=$(journal | grep -m1 "^gridscand: /var/lib/elsewhere: ")
mv "$config.orig" "$config"
systemctl reset-failed "$unit"
ok=no
# Read-only, not only owned by root: the hardening refuses it.
case "$line" in *"Read-only file system"*) [ $rc != 0 ] && [ ! -e /var/lib/elsewhere ] && ok=yes ;; esac
verdict hardening_store $ok "store.directory /var/lib/elsewhere: systemctl start exit $rc; the journal: \"$line\""

exit $failed
