#!/bin/sh
# vm.systemd_unit's first stage, in vm-run's busybox initramfs: mounts the Debian root (the first
# disk, /dev/vda) at /newroot and unpacks the run's payload (the second disk, /dev/vdb: a tar file
# as it is; tests/systemd/vm/run) into it, after which vm-run's init hands PID 1 to the root's
# systemd (--switch-root /newroot).
set -e
modprobe virtio_pci
modprobe virtio_blk
# ext4's checksums; busybox modprobe does not follow ext4's soft dependency on it.
modprobe crc32c_generic
modprobe ext4
tries=0
until [ -b /dev/vda ] && [ -b /dev/vdb ]; do
  tries=$((tries + 1))
  [ $tries -lt 100 ] || { echo "mount-root.sh: no /dev/vda and /dev/vdb: the disks did not appear"; exit 1; }
  sleep 0.1
done
mkdir -p /newroot
mount -t ext4 /dev/vda /newroot
# -m: the folders keep the root's times, so /usr stays older than /etc/.updated (build-debian-root).
tar -x -m -f /dev/vdb -C /newroot
