# The test plan inside the VM (busybox sh), one phase per boot:
#   main  vesafb 24 bpp (vga=0x315), then bochs-drm 32 bpp, vfb, V4L2 (vivid),
#         USB (dummy_hcd + FunctionFS, the kernel's gud driver, the libusb host),
#         GPIO (gpio-mockup) and the SPI panel model (through a transport seam,
#         then through spidev on spi-plvm), plrender --port for every port
#   fb16  vesafb 16 bpp (vga=0x317)
#   v4l2  only the V4L2 checks (not in the default phases: for iterating on them)
# Each plvm run ends with "RESULT port PASS|FAIL" to the host; a run that dies
# without one is reported here.

phase=$(sed -n 's/.*plvm\.phase=\([a-z0-9]*\).*/\1/p' /proc/cmdline)

# load MODULE [PARAMS]: insmod its dependencies (in order), then it.
load() {
	m=$1; shift
	for d in $(cat /plvm/mods/$m.dep); do
		[ -d /sys/module/$d ] && continue
		if [ "$d" = "$m" ]; then insmod /plvm/mods/$d.ko "$@" || return 1
		else insmod /plvm/mods/$d.ko || return 1; fi
	done
}

# The frame-buffer console draws over pictures: unbind it from the VTs.
unbind_fbcon() {
	for v in /sys/class/vtconsole/vtcon*; do
		grep -q 'frame buffer' $v/name 2>/dev/null && echo 0 > $v/bind
	done
}

wait_for() {   # wait_for PATH [tenths]
	n=${2:-50}
	while [ ! -e "$1" ] && [ $n -gt 0 ]; do sleep 0.1; n=$((n - 1)); done
	[ -e "$1" ]
}

# fb_named NAME-PATTERN: the /dev/fbN whose driver name matches.
fb_named() {
	for f in /sys/class/graphics/fb*; do
		grep -q "$1" $f/name 2>/dev/null && { echo /dev/$(basename $f); return 0; }
	done
	return 1
}

fb_wait() {   # fb_wait NAME-PATTERN [tenths]: prints the device once it is there
	n=${2:-50}
	while ! fb_named "$1" >/dev/null && [ $n -gt 0 ]; do sleep 0.1; n=$((n - 1)); done
	fb_named "$1"
}

run() {   # run PORT CMD ARGS...: a plvm run; a crash counts as a failure
	plvm "$@"
	rc=$?
	[ $rc -gt 1 ] && plvm say "RESULT $1 FAIL plvm $2 exited with status $rc"
	return 0
}

t() { plvm say "LOG phase $phase: $* at $(cut -d' ' -f1 /proc/uptime) s"; }

# V4L2: two vivid instances (single- and multi-planar), each with a capture and
# an output node: inputs S-Video + HDMI, outputs S-Video + HDMI. plvm.v4l2=WHAT
# on the command line (run.sh: PL_VM_V4L2) runs only part of the checks.
v4l2_phase() {
	load vivid n_devs=2 multiplanar=1,2 node_types=0x101,0x101 num_inputs=2,2 \
		input_types=0x0e,0x0e num_outputs=2,2 output_types=0x2,0x2 ||
		plvm say "RESULT v4l2 FAIL insmod vivid"
	run v4l2 v4l2 $(sed -n 's/.*plvm\.v4l2=\([a-z0-9-]*\).*/\1/p' /proc/cmdline)
}

case $phase in
main)
	unbind_fbcon
	t "vesafb 24 bpp"
	run fbdev fbdev-screen vesa24 /dev/fb0 bgr888

	t "bochs-drm"
	load bochs || plvm say "RESULT fbdev FAIL insmod bochs"
	# bochs replaces vesafb's fb0: wait for bochs' own (bounded, generous).
	fb_wait bochs 300 >/dev/null
	unbind_fbcon
	fb=$(fb_named bochs) || fb=/dev/fb0
	run fbdev fbdev-screen bochs32 $fb xrgb8888
	run fbdev fbdemo bochs32 $fb
	run fbdev plrender-fbdev bochs32 $fb

	t "vfb"
	load vfb vfb_enable=1 videomemorysize=8388608 || plvm say "RESULT fbdev FAIL insmod vfb"
	unbind_fbcon
	fb=$(fb_named 'Virtual FB') && run fbdev fbdev-vfb $fb || plvm say "RESULT fbdev FAIL no vfb device"

	t "v4l2 (vivid)"
	v4l2_phase

	t "usb (dummy_hcd + FunctionFS)"
	load configfs && mount -t configfs none /sys/kernel/config
	load dummy_hcd && load libcomposite && load usb_f_fs || plvm say "RESULT usb FAIL insmod usb"
	G=/sys/kernel/config/usb_gadget/gud
	mkdir -p $G/strings/0x409 $G/configs/c.1/strings/0x409 $G/functions/ffs.gud
	echo 0x1d50 > $G/idVendor        # a VID:PID the kernel's gud driver binds
	echo 0x614d > $G/idProduct
	echo plvm > $G/strings/0x409/manufacturer
	echo "plvm GUD test display" > $G/strings/0x409/product
	echo 0001 > $G/strings/0x409/serialnumber
	echo gud > $G/configs/c.1/strings/0x409/configuration
	ln -s $G/functions/ffs.gud $G/configs/c.1/
	mkdir -p /dev/ffs-gud && mount -t functionfs gud /dev/ffs-gud
	gudev /dev/ffs-gud /tmp/gudev.sock $G 320 240 2>/tmp/gudev.log &
	wait_for /tmp/gudev.sock 300
	# The kernel's gud driver first (it binds as the device enumerates) ...
	load gud || plvm say "RESULT usb FAIL insmod gud"
	ls /sys/class/udc > $G/UDC
	fb=$(fb_wait gud 300)
	if [ -n "$fb" ]; then run usb gud-kernel $fb /tmp/gudev.sock
	else plvm say "RESULT usb FAIL the kernel's gud driver made no frame buffer"; dmesg | tail -20; fi
	# ... then the project's libusb host on the same device (it detaches the kernel driver).
	plvm-usb usb gud-host /tmp/gudev.sock
	[ $? -gt 1 ] && plvm say "RESULT usb FAIL plvm-usb crashed"
	sleep 1    # the re-attached kernel driver flushes its first frame: let it finish
	rmmod gud
	plvm-usb usb gud-host2 /tmp/gudev.sock
	[ $? -gt 1 ] && plvm say "RESULT usb FAIL plvm-usb crashed"
	run usb plrender-gud /tmp/gudev.sock
	cat /tmp/gudev.log

	t "gpio (gpio-mockup) and spi (controller model on real lines)"
	load gpio_mockup gpio_mockup_ranges=-1,8 gpio_mockup_named_lines=1 || plvm say "RESULT gpio FAIL insmod gpio-mockup"
	chip=$(ls /sys/kernel/debug/gpio-mockup/ 2>/dev/null | head -1)
	run gpio gpio ${chip:-gpiochip0}
	run spi spi ${chip:-gpiochip0}
	# spidev on spi-plvm (an SPI controller that records each transfer with the
	# D/C line's level: gpio-mockup's line 0, by its global number).
	base=$(sed -n "s/^ *${chip:-gpiochip0}: GPIOs \([0-9]*\)-.*/\1/p" /sys/kernel/debug/gpio | head -1)
	load spi_plvm dc_gpio=${base:--1} || plvm say "RESULT spi FAIL insmod spi-plvm"
	echo spidev > /sys/bus/spi/devices/spi0.0/driver_override
	echo spi0.0 > /sys/bus/spi/drivers/spidev/bind
	if wait_for /dev/spidev0.0 100; then run spi plrender-spi ${chip:-gpiochip0} /dev/spidev0.0
	else plvm say "RESULT spi FAIL spidev did not bind to spi-plvm"; ls /sys/bus/spi/devices; fi
	;;
v4l2)
	t "v4l2 (vivid) alone"
	v4l2_phase
	;;
fb16)
	unbind_fbcon
	t "vesafb 16 bpp"
	run fbdev fbdev-screen vesa16 /dev/fb0 rgb565
	run fbdev fbdemo vesa16 /dev/fb0
	run fbdev plrender-fbdev vesa16 /dev/fb0
	;;
*)
	plvm say "LOG unknown phase '$phase'"
	;;
esac
