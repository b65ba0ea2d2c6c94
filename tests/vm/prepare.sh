#!/bin/bash
# Prepares everything the VM test boots, from a clean machine, cached under $VM:
#   - host packages (installed with apt-get when missing: there is no SKIP)
#   - Debian's kernel package (apt-get download + dpkg -x, never installed), depmod
#   - out-of-tree modules built at test time from Debian's linux-source-6.1 against
#     linux-headers + linux-kbuild: gud (unchanged) and gpio-mockup (irq_sim built
#     in, irq_to_desc replaced, see tests/vm/README.md), and spi-plvm from
#     tests/vm/spi-plvm.c (an SPI controller that records transfers)
# Kernel sources are fetched here and never committed.
#
# usage: tests/vm/prepare.sh VMDIR      (VMDIR is build/vm under make)
# Environment: PL_VM_CACHE = where the .deb files are kept (default VMDIR/dl),
#              PL_VM_KERNEL = a linux-image package name to use instead of the
#              one linux-image-amd64 depends on.
set -eu

VM=${1:?usage: prepare.sh VMDIR}
mkdir -p "$VM"
VM=$(cd "$VM" && pwd)
DL=${PL_VM_CACHE:-$VM/dl}
mkdir -p "$DL"
DL=$(cd "$DL" && pwd)

say() { printf 'vm-prepare: %s\n' "$*" >&2; }
die() { printf 'vm-prepare: error: %s\n' "$*" >&2; exit 1; }

# ---- host packages -----------------------------------------------------------
need=""
for p in qemu-system-x86 busybox-static cpio socat kmod xz-utils make gcc \
         libusb-1.0-0-dev libgpiod-dev liblz4-dev; do
	dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || need="$need $p"
done
if [ -n "$need" ]; then
	say "installing:$need"
	if [ "$(id -u)" = 0 ]; then SUDO=""; elif command -v sudo >/dev/null; then SUDO="sudo -n"; else
		die "missing packages:$need (run: apt-get install -y$need)"; fi
	$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $need >/dev/null ||
	{ $SUDO apt-get update >/dev/null && $SUDO env DEBIAN_FRONTEND=noninteractive \
	  apt-get install -y --no-install-recommends $need >/dev/null; } ||
	die "could not install:$need"
fi

# ---- which kernel --------------------------------------------------------------
IMG=${PL_VM_KERNEL:-$(apt-cache depends linux-image-amd64 2>/dev/null |
	sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*-amd64\)$/\1/p' | head -1)}
[ -n "$IMG" ] || die "apt-cache knows no linux-image-amd64 (run apt-get update)"
KREL=${IMG#linux-image-}                    # 6.1.0-58-amd64
KABI=${KREL%-amd64}                         # 6.1.0-58
KVER=$(apt-cache show --no-all-versions "$IMG" | sed -n 's/^Version: //p' | head -1)
KSER=$(echo "$KREL" | sed 's/^\([0-9]*\.[0-9]*\).*/\1/')   # 6.1
[ -n "$KVER" ] || die "no version for $IMG"
echo "$KREL" > "$VM/kernel-release"

# apt-get download into $DL unless the .deb is already there.
fetch() {   # fetch PACKAGE VERSION
	local f
	f=$(ls "$DL/$1"_"${2//:/%3a}"_*.deb 2>/dev/null | head -1 || true)
	if [ -z "$f" ]; then
		say "downloading $1 $2"
		( cd "$DL" && apt-get download -q "$1=$2" >/dev/null 2>"$DL/.apt.err" ) ||
		( cd "$DL" && grep -v '^W:' "$DL/.apt.err" >&2; die "apt-get download $1=$2 failed" )
		f=$(ls "$DL/$1"_"${2//:/%3a}"_*.deb | head -1)
	fi
	printf '%s\n' "$f"
}

IMG_DEB=$(fetch "$IMG" "$KVER")
HDR_DEB=$(fetch "linux-headers-$KREL" "$KVER")
COM_DEB=$(fetch "linux-headers-$KABI-common" "$KVER")
KBD_DEB=$(fetch "linux-kbuild-$KSER" "$KVER")
SRC_DEB=$(fetch "linux-source-$KSER" "$KVER")

# ---- kernel image and modules --------------------------------------------------
K=$VM/kernel
if [ ! -e "$K/.done-$KVER" ]; then
	say "unpacking $IMG $KVER"
	rm -rf "$K"; mkdir -p "$K"
	dpkg -x "$IMG_DEB" "$K"
	"$(command -v depmod || echo /sbin/depmod)" -b "$K" "$KREL"
	touch "$K/.done-$KVER"
fi

# ---- headers tree for out-of-tree modules ------------------------------------------
H=$VM/kbuild
if [ ! -e "$H/.done-$KVER" ]; then
	say "unpacking headers and kbuild"
	rm -rf "$H"; mkdir -p "$H"
	for d in "$HDR_DEB" "$COM_DEB" "$KBD_DEB"; do dpkg -x "$d" "$H"; done
	# The arch headers' Makefile includes the common tree by its installed path.
	echo "include $H/usr/src/linux-headers-$KABI-common/Makefile" \
		> "$H/usr/src/linux-headers-$KREL/Makefile"
	touch "$H/.done-$KVER"
fi
HDIR=$H/usr/src/linux-headers-$KREL

# ---- the few source files the modules need ----------------------------------------
S=$VM/ksrc
if [ ! -e "$S/.done-$KVER" ]; then
	say "extracting gud, gpio-mockup and irq_sim from linux-source-$KSER"
	rm -rf "$S"; mkdir -p "$S"
	p=linux-source-$KSER
	dpkg-deb --fsys-tarfile "$SRC_DEB" | tar -x -O "./usr/src/$p.tar.xz" | xz -dc |
		tar -x -C "$S" --wildcards "$p/drivers/gpu/drm/gud/*" "$p/include/drm/gud.h" \
		"$p/drivers/gpio/gpio-mockup.c" "$p/drivers/gpio/gpiolib.h" "$p/kernel/irq/irq_sim.c"
	touch "$S/.done-$KVER"
fi
SRC=$S/linux-source-$KSER

# ---- out-of-tree modules ---------------------------------------------------------------
M=$VM/mod
kbuild() {   # kbuild DIR
	make -s -C "$HDIR" M="$1" modules >"$1/build.log" 2>&1 ||
	{ tail -30 "$1/build.log" >&2; die "module build in $1 failed"; }
}
if [ ! -e "$M/gud/.done-$KVER" ]; then
	say "building gud.ko"
	rm -rf "$M/gud"; mkdir -p "$M/gud"
	cp "$SRC"/drivers/gpu/drm/gud/*.[ch] "$M/gud/"
	printf 'obj-m := gud.o\ngud-y := gud_drv.o gud_pipe.o gud_connector.o\n' > "$M/gud/Kbuild"
	kbuild "$M/gud"
	touch "$M/gud/.done-$KVER"
fi
if [ ! -e "$M/gpio-mockup/.done-$KVER" ]; then
	say "building gpio-mockup.ko"
	rm -rf "$M/gpio-mockup"; mkdir -p "$M/gpio-mockup"
	cp "$SRC/drivers/gpio/gpio-mockup.c" "$M/gpio-mockup/gpio-mockup-main.c"
	cp "$SRC/drivers/gpio/gpiolib.h" "$SRC/kernel/irq/irq_sim.c" "$M/gpio-mockup/"
	# irq_to_desc() is not exported to modules; generic_handle_irq() does the same here.
	sed -i 's/handle_simple_irq(irq_to_desc(irqnum))/generic_handle_irq(irqnum)/' \
		"$M/gpio-mockup/irq_sim.c"
	grep -q 'generic_handle_irq(irqnum)' "$M/gpio-mockup/irq_sim.c" ||
		die "irq_sim.c changed upstream: the irq_to_desc edit no longer applies"
	printf 'obj-m := gpio-mockup.o\ngpio-mockup-y := gpio-mockup-main.o irq_sim.o\n' \
		> "$M/gpio-mockup/Kbuild"
	kbuild "$M/gpio-mockup"
	touch "$M/gpio-mockup/.done-$KVER"
fi
# spi-plvm: the VM's SPI controller (our own source, tests/vm/spi-plvm.c), rebuilt
# when the source changes.
HERE=$(cd "$(dirname "$0")" && pwd)
SUM=$(cksum < "$HERE/spi-plvm.c" | cut -d' ' -f1)
if [ ! -e "$M/spi-plvm/.done-$KVER-$SUM" ]; then
	say "building spi-plvm.ko"
	rm -rf "$M/spi-plvm"; mkdir -p "$M/spi-plvm"
	cp "$HERE/spi-plvm.c" "$M/spi-plvm/"
	printf 'obj-m := spi-plvm.o\n' > "$M/spi-plvm/Kbuild"
	kbuild "$M/spi-plvm"
	touch "$M/spi-plvm/.done-$KVER-$SUM"
fi
say "kernel $KREL ($KVER) ready"
