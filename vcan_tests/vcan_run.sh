#!/bin/sh
# vcan_run.sh — runs one command against a real Linux SocketCAN stack with interfaces vcan0 and vcan1.
#
#   vcan_run.sh [--mode auto|host|uml] [--timeout SECONDS] [--workdir DIR] -- COMMAND [ARGS...]
#
# host: the host kernel has vcan. COMMAND runs in a fresh user + network namespace (`unshare -rn`) where
#       vcan0/vcan1 are created, so no privileges are needed and nothing leaks onto the host's network.
# uml:  the host kernel has no CAN. A User-Mode Linux kernel (Debian's user-mode-linux, with the host file
#       system as its root through hostfs) boots, loads vcan/can-raw/can-bcm/can-gw, creates the
#       interfaces, runs COMMAND and powers off. UML itself always exits 0, so COMMAND's exit status
#       comes back through a file in DIR.
# auto (default): host when a vcan interface can be created in a namespace, else uml.
# gtest discovery (--gtest_list_tests) needs no kernel and runs COMMAND directly.
# Every step is bounded by a timeout; a missing kernel, a failed boot or a timeout is a failure (exit 2-4)
# with a message on stderr, never a silent pass.
set -u
mode=${NAVGW_VCAN_MODE:-auto}
timeout_s=${NAVGW_VCAN_TIMEOUT:-180}
workdir=""
while [ $# -gt 0 ]; do
  case "$1" in
    --mode) mode=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --workdir) workdir=$2; shift 2 ;;
    --) shift; break ;;
    *) break ;;
  esac
done
[ $# -gt 0 ] || { echo "vcan_run: no command given" >&2; exit 2; }
for arg in "$@"; do
  case "$arg" in --gtest_list_tests*) exec "$@" ;; esac
done
PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin:$PATH
export PATH

make_interfaces='ip link add dev vcan0 type vcan && ip link add dev vcan1 type vcan && ip link set up vcan0 && ip link set up vcan1'

host_has_vcan() {
  command -v unshare >/dev/null 2>&1 || return 1
  timeout 10 unshare -rn sh -c 'ip link add dev vcanprobe type vcan' >/dev/null 2>&1
}

if [ "$mode" = auto ]; then
  if host_has_vcan; then mode=host; else mode=uml; fi
fi

case "$mode" in
host)
  exec timeout -k 5 "$timeout_s" unshare -rn sh -c "$make_interfaces && exec \"\$@\"" vcan_run "$@"
  ;;
uml) ;;
*) echo "vcan_run: unknown mode '$mode' (auto, host or uml)" >&2; exit 2 ;;
esac

uml_kernel=${NAVGW_UML_KERNEL:-/usr/bin/linux.uml}
if [ ! -x "$uml_kernel" ]; then
  echo "vcan_run: the host kernel has no vcan and no User-Mode Linux kernel is installed at $uml_kernel" \
       "(Debian package user-mode-linux; run ./setup.sh)" >&2
  exit 3
fi
moddir=$(ls -d /usr/lib/uml/modules/*/ 2>/dev/null | head -n 1)
if [ -z "$moddir" ]; then
  echo "vcan_run: no UML kernel modules under /usr/lib/uml/modules (package user-mode-linux)" >&2
  exit 3
fi
kver=$(basename "$moddir")

if [ -z "$workdir" ]; then workdir=$(mktemp -d "${TMPDIR:-/tmp}/navgw-vcan.XXXXXX"); fi
mkdir -p "$workdir" || exit 2
workdir=$(cd "$workdir" && pwd)
# modprobe -d wants <dir>/lib/modules/<version>; point it at the package's module tree.
mkdir -p "$workdir/modroot/lib/modules"
ln -sfn "$moddir" "$workdir/modroot/lib/modules/$kver"
rm -f "$workdir/rc" "$workdir/booted"

# The command, quoted for the guest script.
cmd=""
for arg in "$@"; do
  q=$(printf '%s' "$arg" | sed "s/'/'\\\\''/g")
  cmd="$cmd '$q'"
done
inner_timeout=$((timeout_s > 20 ? timeout_s - 10 : timeout_s))

cat > "$workdir/guest-init" <<GUEST
#!/bin/sh
PATH=$PATH
export PATH HOME=/root TMPDIR=/tmp
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t tmpfs tmpfs /run
mount -t tmpfs tmpfs /dev/shm 2>/dev/null
touch '$workdir/booted'
ip link set up lo
# vcan, CAN_RAW, BCM and the gateway are required; sch_tbf lets tests shape a TX queue.
for m in vcan can-raw can-bcm can-gw sch_tbf; do
  modprobe -d '$workdir/modroot' \$m || echo "vcan_run: cannot load module \$m in the guest" >&2
done
if lsmod | grep -q '^vcan' && lsmod | grep -q '^can_raw' && $make_interfaces; then
  cd '$(pwd)'
  timeout -k 5 $inner_timeout $cmd
  echo \$? > '$workdir/rc.tmp'
else
  echo "vcan_run: could not load vcan or create the interfaces inside the guest" >&2
  echo 3 > '$workdir/rc.tmp'
fi
mv '$workdir/rc.tmp' '$workdir/rc'
sync
poweroff -f
GUEST
chmod +x "$workdir/guest-init"

# The guest's console is this process's stdin/stdout; its memory backing file goes to TMPDIR.
# Lines the UML kernel itself prints at boot and power-off carry no information for the user: drop them
# (sed -u keeps the guest's output live).
{
  TMPDIR=${TMPDIR:-/tmp} timeout -k 5 "$timeout_s" "$uml_kernel" mem=384M root=/dev/root rootfstype=hostfs \
    rootflags=/ rw "init=$workdir/guest-init" quiet con=null con0=fd:0,fd:1 </dev/null 2>&1
  echo $? > "$workdir/uml-status"
} | sed -u -e '/^SELinux: /d' -e '/^mmapper_init - find_iomem failed/d' -e '/^Failed to initialize ubd device/d' \
        -e '/^Warning: tempdir .* is not on tmpfs/d' -e '/^Powering off/d' -e '/^reboot: System halted/d'
uml_status=$(cat "$workdir/uml-status" 2>/dev/null || echo unknown)

if [ ! -f "$workdir/booted" ]; then
  echo "vcan_run: the UML guest did not boot (kernel exit status $uml_status, workdir $workdir)" >&2
  exit 4
fi
if [ ! -f "$workdir/rc" ]; then
  echo "vcan_run: the UML guest did not report a result within ${timeout_s}s (status $uml_status)" >&2
  exit 4
fi
rc=$(cat "$workdir/rc")
exit "$rc"
