#!/bin/bash
# make vm-test: prepares the kernel and modules (prepare.sh), the initramfs
# (initramfs.sh), boots QEMU once per phase (see guest.sh) with vmhost answering
# on the handshake port and taking screendumps, and ends with one line
#   vm-test: fbdev=PASS|FAIL v4l2=PASS|FAIL usb=PASS|FAIL gpio=PASS|FAIL spi=PASS|FAIL
# exiting non-zero if any is FAIL.
#
# usage: tests/vm/run.sh BUILD          (the guest programs are in BUILD/vm/bin)
# Environment: PL_VM_TIMEOUT (seconds per boot, default 600: a bound for a hung
# guest, far above a run on a loaded host), PL_VM_PHASES
# (default "main fb16"; "v4l2" boots for the V4L2 checks alone, the other ports
# then report FAIL), PL_VM_V4L2 (with phase v4l2: "cli" runs only the
# plrender --port checks), PL_VM_CACHE (see prepare.sh).
set -u

BUILD=${1:-build}
HERE=$(cd "$(dirname "$0")" && pwd)
VM=$BUILD/vm
T0=$(date +%s)
PORTS="fbdev v4l2 usb gpio spi"
TIMEOUT=${PL_VM_TIMEOUT:-600}
PHASES=${PL_VM_PHASES:-"main fb16"}

final() {   # final RESULTS-FILE
	line="vm-test:"; bad=0
	for p in $PORTS; do
		v=FAIL
		if [ -f "$1" ] && grep -q "^$p " "$1"; then
			grep -q "^$p FAIL" "$1" || v=PASS
		fi
		[ $v = PASS ] || bad=1
		line="$line $p=$v"
	done
	if [ -f "$1" ] && grep -q '^\(vm-run\|timeout\|protocol\) FAIL' "$1"; then bad=1; fi
	if [ $bad = 1 ]; then
		# What failed, for a CI log: the failed checks and the end of each console.
		grep -h 'FAIL' "$VM"/run/console-*.log "$VM"/run/host-*.log 2>/dev/null | head -40 >&2
		for c in "$VM"/run/console-*.log; do [ -f "$c" ] && { echo "--- tail of $c" >&2; tail -15 "$c" >&2; }; done
	fi
	echo "vm-test: took $(( $(date +%s) - T0 )) s; details in $VM/run/" >&2
	echo "$line"
	exit $bad
}

mkdir -p "$VM/run"
RES=$VM/run/results
rm -f "$RES" "$RES".* "$VM"/run/*.ppm "$VM"/run/*.log

"$HERE/prepare.sh" "$VM" || final "$RES"
"$HERE/initramfs.sh" "$VM" "$VM/bin" || final "$RES"
KREL=$(cat "$VM/kernel-release")
KERNEL=$VM/kernel/boot/vmlinuz-$KREL

boot() {   # boot PHASE EXTRA-APPEND
	local phase=$1 extra=$2 sock qpid hpid
	sock=$(mktemp -d /tmp/plvm.XXXXXX)
	timeout "$TIMEOUT" qemu-system-x86_64 -accel tcg,thread=multi -cpu max -smp 2 -m 512M \
		-display none -no-reboot -nodefaults -monitor none \
		-device VGA -kernel "$KERNEL" -initrd "$VM/initrd.gz" \
		-append "console=ttyS0 quiet panic=-1 vt.global_cursor_default=0 $extra plvm.phase=$phase" \
		-chardev file,id=con,path="$VM/run/console-$phase.log" -serial chardev:con \
		-chardev socket,id=hs,path="$sock/hs",server=on,wait=off -serial chardev:hs \
		-qmp unix:"$sock/qmp",server=on,wait=off >"$VM/run/qemu-$phase.log" 2>&1 &
	qpid=$!
	PL_VM_DATA="$HERE/../data" PL_VM_PLRENDER="$BUILD/bin/plrender" "$VM/bin/vmhost" "$sock/hs" "$sock/qmp" "$VM/run" "$RES.$phase" "$TIMEOUT" \
		> "$VM/run/host-$phase.log" 2>&1 &
	hpid=$!
	wait $qpid
	local qrc=$?
	wait $hpid
	[ $qrc -eq 0 ] || echo "vm-run FAIL 0 1 (qemu phase $phase exited $qrc)" >> "$RES.$phase"
	rm -rf "$sock"
}

# The phases boot in parallel (PL_VM_PARALLEL=0: one after the other); each
# has its own sockets, logs and results file.
pids=""
for ph in $PHASES; do
	case $ph in
	main) args="vga=0x315 video=Virtual-1:800x600" ;;
	fb16) args="vga=0x317" ;;
	v4l2) args="${PL_VM_V4L2:+plvm.v4l2=$PL_VM_V4L2}" ;;
	*) echo "vm-test: unknown phase $ph" >&2; echo "vm-run FAIL 0 1" >> "$RES.bad"; continue ;;
	esac
	if [ "${PL_VM_PARALLEL:-1}" = 1 ]; then boot $ph "$args" & pids="$pids $!"; else boot $ph "$args"; fi
done
for p in $pids; do wait $p; done
for ph in $PHASES; do
	grep -h '^vmhost: \(screen\|RESULT\)\|FAIL' "$VM/run/host-$ph.log" >&2
	cat "$RES.$ph" >> "$RES" 2>/dev/null || echo "vm-run FAIL 0 1 (no results from phase $ph)" >> "$RES"
done
[ -f "$RES.bad" ] && cat "$RES.bad" >> "$RES"
final "$RES"
