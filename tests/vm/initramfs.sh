#!/bin/bash
# Builds the VM's initramfs: busybox-static, /init, the guest test plan, the test
# programs (static ones as they are, dynamic ones with the libraries ldd names),
# the scene files, and the kernel modules the tests load, each with its
# dependencies in load order (from modules.dep; modinfo for out-of-tree ones).
#
# usage: tests/vm/initramfs.sh VMDIR BINDIR      -> VMDIR/initrd.gz
set -eu

VM=${1:?usage: initramfs.sh VMDIR BINDIR}
BIN=${2:?usage: initramfs.sh VMDIR BINDIR}
VM=$(cd "$VM" && pwd)
BIN=$(cd "$BIN" && pwd)
HERE=$(cd "$(dirname "$0")" && pwd)
TOP=$(cd "$HERE/../.." && pwd)
KREL=$(cat "$VM/kernel-release")
K=$VM/kernel/lib/modules/$KREL
R=$VM/root

MODINFO=$(command -v modinfo || echo /sbin/modinfo)
die() { printf 'vm-initramfs: error: %s\n' "$*" >&2; exit 1; }

rm -rf "$R"
mkdir -p "$R"/bin "$R"/dev "$R"/proc "$R"/sys "$R"/tmp "$R"/mnt "$R"/plvm/mods "$R"/plvm/data
cp /bin/busybox "$R/bin/busybox"
cp "$HERE/init" "$R/init"
cp "$HERE/guest.sh" "$R/plvm/guest.sh"
chmod 755 "$R/init" "$R/plvm/guest.sh"
cp "$TOP"/tests/data/*.bpt "$R/plvm/data/"

# Test programs; dynamic ones bring their libraries and the loader.
for f in "$BIN"/*; do
	[ -f "$f" ] && [ -x "$f" ] || continue
	case $(basename "$f") in vmhost) continue ;; esac
	cp "$f" "$R/plvm/"
	if ldd "$f" >/dev/null 2>&1; then
		ldd "$f" | awk '/=> \//{print $3} /^[ \t]*\/[^ ]*ld-linux/{print $1}' | while read -r lib; do
			mkdir -p "$R$(dirname "$lib")"
			cp -L "$lib" "$R$lib"
		done
	fi
done

# Module dependencies: modules.dep, plus lines in its format for the out-of-tree
# modules (from modinfo); resolved depth-first, dependencies first, by awk.
DEP=$VM/modules.dep.all
cp "$K/modules.dep" "$DEP"
for ko in "$VM"/mod/*/*.ko; do
	printf '%s:' "$ko"
	for d in $("$MODINFO" -F depends "$ko" | tr ',' ' '); do
		printf ' %s' "$(grep -m1 -E "(^|/)$d.ko:|(^|/)${d//_/-}.ko:" "$K/modules.dep" | cut -d: -f1)"
	done
	echo
done >> "$DEP"
awk -v K="$K" -v R="$R/plvm/mods" -v TOPS="vfb vivid bochs configfs dummy_hcd libcomposite usb_f_fs gud gpio_mockup spi_plvm" '
function nm(p,   n) { n = p; sub(/.*\//, "", n); sub(/\.ko$/, "", n); gsub(/-/, "_", n); return n }
function visit(n,   i, k, d) {
	if (seen[n]) return
	seen[n] = 1
	k = split(deps[n], d, " ")
	for (i = 1; i <= k; i++) visit(nm(d[i]))
	order[++no] = n
}
{
	p = $1; sub(/:$/, "", p); n = nm(p)
	path[n] = (p ~ /^\//) ? p : K "/" p
	deps[n] = $0; sub(/^[^:]*:/, "", deps[n])
}
END {
	nt = split(TOPS, tops, " ")
	for (t = 1; t <= nt; t++) {
		if (!(tops[t] in path)) { print "module " tops[t] " not found" > "/dev/stderr"; exit 1 }
		delete seen; no = 0
		visit(tops[t])
		f = R "/" tops[t] ".dep"
		for (i = 1; i <= no; i++) { print order[i] > f; print path[order[i]] " " R "/" order[i] ".ko" }
		close(f)
	}
}' "$DEP" | sort -u | while read -r from to; do cp "$from" "$to"; done
[ -s "$R/plvm/mods/gud.dep" ] || die "module dependencies could not be resolved"

(cd "$R" && find . | LC_ALL=C sort | cpio -o -H newc --quiet) | gzip -1 > "$VM/initrd.gz"
printf 'vm-initramfs: %s (%s)\n' "$VM/initrd.gz" "$(du -h "$VM/initrd.gz" | cut -f1)" >&2
