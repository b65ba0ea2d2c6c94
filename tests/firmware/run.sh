#!/bin/sh
# The firmware test (make firmware-test): links examples/firmware for each board,
# runs it under QEMU with a time limit, compares every frame byte for byte with
# the host's render of the same const scene (tests/firmware/fwref, the memory
# port), counts instructions per frame and measures flash, RAM and peak stack.
#
#   m3    mps2-an385 (Cortex-M3), every method of the build, raster + interlaced
#   m4    mps2-an386 (Cortex-M4), the same
#   rv32  qemu virt (RV32IMAC), the same
#   oled  lm3s6965evb: gray4 128x64 into the SSD0323 OLED over SPI, interlaced;
#         QEMU's screendump against the host's gray4 render
#
# Instruction counts: the TCG plugin tests/firmware/insn.c counts every executed
# instruction and records the count at each call of fw_mark() (before and after
# each frame); the images run under -icount shift=0 so the board counters (FPGAIO
# on mps2, minstret on RV32) give a second, independent figure. frames/s at 72 MHz
# assumes 1 instruction = 1 cycle (QEMU has no timing model).
#
# Sizes: flash = .text + .rodata + .ARM.exidx + .data (its initial values); RAM =
# .data + .bss (the static arena lives there) + the measured peak stack (painted
# at reset, scanned after the frames). Exit status 0 when every comparison holds.
#
# Environment (set by the Makefile): BUILD FW_DIR FW_PATTERN FW_TIMEOUT CROSS_M3
# CROSS_M4 CROSS_RV CPPFLAGS; FW_METHODS="m1 m2" limits the methods, FW_ARENA=bound
# sizes the arena by pl_render_arena_bytes(). Needs qemu-system-arm and
# qemu-system-riscv32.
set -u

BUILD=${BUILD:-build}
FW_DIR=${FW_DIR:-$BUILD/firmware}
FW_PATTERN=${FW_PATTERN:-0}
FW_TIMEOUT=${FW_TIMEOUT:-300}
# The static arena: "peak" = what the host's render of this very frame held
# (scene2c's NAME_ARENA_PEAK), "bound" = pl_render_arena_bytes() (any view).
FW_ARENA=${FW_ARENA:-peak}
CROSS_M3=${CROSS_M3:-arm-none-eabi-gcc -mcpu=cortex-m3 -mthumb -Os -ffreestanding -ffunction-sections -fdata-sections}
CROSS_M4=${CROSS_M4:-arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -Os -ffreestanding -ffunction-sections -fdata-sections}
CROSS_RV=${CROSS_RV:-riscv64-unknown-elf-gcc -march=rv32imac -mabi=ilp32 -Os -ffreestanding -ffunction-sections -fdata-sections -misa-spec=2.2 -Iexamples/firmware/libc}

F=examples/firmware
SCENE=tests/data/teapot.bpt
SCENE2C=$BUILD/bin/scene2c
FWREF=$FW_DIR/fwref
PLUGIN=$(cd "$FW_DIR" && pwd)/libinsn.so
W=320
H=240
FMT=rgb565
OLED_W=128
OLED_H=64
WARN="-std=c99 -Wall -Wextra -Wpedantic -Werror"
MHZ=72

for t in qemu-system-arm qemu-system-riscv32 arm-none-eabi-gcc riscv64-unknown-elf-gcc; do
	command -v $t >/dev/null 2>&1 || { echo "firmware: $t missing (apt-get install qemu-system-arm qemu-system-misc gcc-arm-none-eabi libnewlib-arm-none-eabi gcc-riscv64-unknown-elf)"; exit 1; }
done
for f in "$SCENE2C" "$FWREF" "$PLUGIN" "$FW_DIR/scene/fw_scene.c" "$FW_DIR/lean-check"; do
	[ -e "$f" ] || { echo "firmware: $f missing (run make firmware)"; exit 1; }
done

mkdir -p "$FW_DIR/img"
SUMMARY=$FW_DIR/summary.txt
: > "$SUMMARY"
ok=1

# The lean core the m3 and OLED images link (examples/firmware/fw_config.h), on
# the host under ASan+UBSan: what it leaves out is refused with
# PL_ERR_UNSUPPORTED, what it keeps renders.
if [ "$FW_PATTERN" != 1 ]; then
	if "$FW_DIR/lean-check" > "$FW_DIR/lean-check.txt" 2>&1; then
		echo "firmware: lean core (fw_config.h) on the host: $(tail -1 "$FW_DIR/lean-check.txt")"
	else
		echo "firmware: lean core (fw_config.h) on the host FAILED:"; sed 's/^/firmware:   /' "$FW_DIR/lean-check.txt"
		ok=0
	fi
fi

# ---- per-method settings ----------------------------------------------------------
# mopts METHOD: the settings the issue measures a method with, as scene2c/fwref
# options; mdefs METHOD: the same as the image's -D settings.
mopts() {
	case $1 in
	watkins) echo "--dice 8 --shading gouraud" ;;
	hybrid) echo "--tol 0.1" ;;
	*) echo "" ;;
	esac
}
mdefs() {
	set -- $(mopts "$1")
	while [ $# -ge 2 ]; do
		case $1 in
		--dice) printf ' -DFW_DICE=%s' "$2" ;;
		--shading) printf ' -DFW_SHADING=PL_SHADE_%s' "$(echo "$2" | tr a-z A-Z)" ;;
		--tol) printf ' -DFW_TOL_DEG=%s' "$(awk -v t="$2" 'BEGIN { printf "%d", t * 65536 + 0.5 }')" ;;
		esac
		shift 2
	done
}

# ---- which methods --------------------------------------------------------------
# fwref --list: name, arena bytes, frame-buffer bytes, streams (1/0) at 320x240.
if [ "$FW_PATTERN" = 1 ]; then
	METHODS=pattern
	HOSTDEF=-DFW_PATTERN
	echo "firmware: FW_PATTERN=1: the interim test pattern, not pl_render"
else
	HOSTDEF=
	"$FWREF" --list --size ${W}x$H --format $FMT > "$FW_DIR/methods.txt" || { echo "firmware: fwref --list failed"; exit 1; }
	METHODS=$(awk '$2 != "error" { print $1 }' "$FW_DIR/methods.txt")
	awk '$2 == "error" { printf "firmware: method %s: the host cannot render it at %sx%s (pl_err %s): skipped\n", $1, W, H, $3 }' \
		W=$W H=$H "$FW_DIR/methods.txt"
	if [ -n "${FW_METHODS:-}" ]; then   # FW_METHODS="watkins hybrid": only these
		keep=
		for m in $METHODS; do case " $FW_METHODS " in *" $m "*) keep="$keep $m" ;; esac; done
		METHODS=$keep
		echo "firmware: FW_METHODS: only$METHODS"
	fi
	[ -n "$METHODS" ] || { echo "firmware: the host build renders with no method"; exit 1; }
	awk '$2 != "error" { printf "firmware: method %s: arena bound %s bytes at %sx%s, frame buffer %s, streams %s\n", $1, $2, W, H, $3, $4 }' \
		W=$W H=$H "$FW_DIR/methods.txt"
	for m in $METHODS; do [ -n "$(mopts $m)" ] && echo "firmware: method $m measured with $(mopts $m)"; done
fi

# m3lib METHOD: the lean core an m3 image links (build/cross-m3: fw_config.h;
# cross-m3g: the same without per-pixel shading in the polygon methods, for the
# Watkins + Gouraud image); m3defs METHOD: the -D that goes with it.
m3lib() { case $1 in watkins) echo cross-m3g ;; *) echo cross-m3 ;; esac; }
m3defs() { case $1 in watkins) echo -DFW_GOURAUD_ONLY -fconserve-stack ;; esac; }

# ---- building an image ------------------------------------------------------------
# hdr METHOD W H FORMAT: scene2c's header for these settings (cached per settings,
# made again when scene2c, and so the core it measures the arena with, is newer).
hdr() {
	h=$FW_DIR/hdr/$1-${2}x$3-$4.h
	if [ ! -f "$h" ] || [ "$SCENE2C" -nt "$h" ]; then
		mkdir -p "$FW_DIR/hdr"
		if [ "$1" = pattern ]; then
			"$SCENE2C" $SCENE -o /dev/null --header "$h.tmp" --name fw || return 1
		else
			"$SCENE2C" $SCENE -o /dev/null --header "$h.tmp" --name fw \
				--size ${2}x$3 --algo "$1" --format "$4" $(mopts "$1") || return 1
		fi
		mv "$h.tmp" "$h"
	fi
	echo "$h"
}

# build_image TAG TARGET METHOD WIDTH HEIGHT FORMAT ORDERS [extra -D...]
# Leaves $FW_DIR/img/TAG/fw.elf; returns 1 (with the log in build.log) on failure.
build_image() {
	tag=$1 target=$2 method=$3 iw=$4 ih=$5 ifmt=$6 orders=$7
	shift 7
	dir=$FW_DIR/img/$tag
	rm -rf "$dir"
	mkdir -p "$dir/obj" "$dir/run"
	case $target in
	m3)   cc="$CROSS_M3 $(m3defs "$method")"; lib=$BUILD/$(m3lib "$method")/libpatchline.a; board="arm/startup.c arm/mps2.c sink_semihost.c"; ld="-T $F/arm/mps2.ld -L$F/arm" ;;
	m4)   cc="$CROSS_M4 -DFW_CPU_M4"; lib=$BUILD/cross-arm/libpatchline.a; board="arm/startup.c arm/mps2.c sink_semihost.c"; ld="-T $F/arm/mps2.ld -L$F/arm" ;;
	rv32) cc=$CROSS_RV; lib=$BUILD/cross-fwrv32/libpatchline.a; board="rv32/virt.c rv32/start.S sink_semihost.c"; ld="-T $F/rv32/virt.ld" ;;
	oled) cc="$CROSS_M3 $(m3defs "$method")"; lib=$BUILD/$(m3lib "$method")/libpatchline.a; board="arm/startup.c arm/lm3s.c arm/sink_ssd0323.c"; ld="-T $F/arm/lm3s6965.ld -L$F/arm" ;;
	esac
	h=$(hdr "$method" $iw $ih "$ifmt") || { echo "scene2c failed" >> "$dir/build.log"; return 1; }
	cp "$h" "$dir/fw_scene.h"
	if [ "$method" = pattern ]; then
		mdef="-DFW_PATTERN"
		extra=pattern.c
	else
		# the method's object: pl_method_<name, '-' as '_'>
		mdef="-DFW_METHOD=$(echo "$method" | tr - _) $(mdefs "$method")"
		extra=
	fi
	fmtc=PL_FMT_$(echo "$ifmt" | tr a-z A-Z)
	[ "$FW_ARENA" = bound ] && mdef="$mdef -DFW_ARENA_BOUND"
	defs="$mdef -DFW_TAG=\"$tag\" -DFW_WIDTH=$iw -DFW_HEIGHT=$ih -DFW_FORMAT=$fmtc -DFW_ORDERS=$orders $*"
	objs=
	for s in main.c frame.c port.c semihost.c crt.c $extra $board; do
		o=$dir/obj/$(echo "$s" | tr / _ | sed 's/\.[cS]$/.o/')
		$cc $WARN -Iinclude -I$F -I"$dir" $defs -c $F/$s -o "$o" >> "$dir/build.log" 2>&1 || return 1
		objs="$objs $o"
	done
	$cc $WARN -fno-builtin -fno-tree-loop-distribute-patterns -c $F/libc/string.c -o "$dir/obj/string.o" >> "$dir/build.log" 2>&1 || return 1
	$cc $WARN -Iinclude -c "$FW_DIR/scene/fw_scene.c" -o "$dir/obj/fw_scene.o" >> "$dir/build.log" 2>&1 || return 1
	$cc -nostdlib -Wl,--gc-sections $ld $objs "$dir/obj/string.o" "$dir/obj/fw_scene.o" "$lib" -lgcc \
		-Wl,-Map="$dir/fw.map" -o "$dir/fw.elf" >> "$dir/build.log" 2>&1 || return 1
	return 0
}

# too_big TAG: the last build failed because the image does not fit the board
too_big() {
	grep -q "overflowed\|will not fit" "$FW_DIR/img/$1/build.log" 2>/dev/null
}

# short_by TAG: bytes the arena lacked in the last run (0 when it sufficed)
short_by() {
	sed -n 's/.*arena_short=\([0-9]*\).*/\1/p' "$FW_DIR/img/$1/run/fw.log" 2>/dev/null |
		awk '$1 > m { m = $1 } END { print m + 0 }'
}

# sizes ELF PREFIX -> "flash data bss text rodata" (bss: .bss + .psram, where
# the mps2 images keep an arena too large for the SRAM)
sizes() {
	$2-size -A "$1" | awk '
		$1 == ".text" { t = $2 } $1 == ".rodata" { r = $2 } $1 == ".ARM.exidx" { x = $2 }
		$1 == ".data" { d = $2 } $1 == ".bss" || $1 == ".psram" { b += $2 }
		END { printf "%d %d %d %d %d\n", t + r + x + d, d, b, t, r + x }'
}

# stack_static TAG METHOD: the deepest static call path of an m3 image (GCC's
# -fcallgraph-info of the core and the image's objects, tests/firmware/stack.sh)
# into $dir/stack.txt; prints its first line. The indirect calls of the frame:
# the method table, the port's operations, hybrid's span callback, the Y scan's
# row callback.
stack_static() {
	sdir=$FW_DIR/img/$1
	ind="pl_render>$(echo "$2" | tr - _)_render pl_render>op_frame_begin pl_render>op_frame_end"
	ind="$ind pl_line_end>op_line pl_line_end>op_sync pl_yscan_init>prim_rows"
	[ "$2" = hybrid ] && ind="$ind ps_row_piece>hyb_span transparent_row.part.0>hyb_span"
	cdir=$BUILD/$(m3lib "$2")/obj
	ls "$cdir"/*.ci "$sdir"/obj/*.ci > /dev/null 2>&1 || { echo "stack_static=?"; return; }
	sh tests/firmware/stack.sh fw_crt_start "$ind" "$cdir"/*.ci "$sdir"/obj/*.ci > "$sdir/stack.txt"
	head -1 "$sdir/stack.txt"
}

# core_text MAP LIB: .text bytes the image took from the core library (map file)
core_text() {
	awk -v lib="$(basename "$2")" '
		function hex(x,  i, v) { x = tolower(x); sub(/^0x/, "", x); v = 0
			for (i = 1; i <= length(x); i++) v = v * 16 + index("0123456789abcdef", substr(x, i, 1)) - 1
			return v }
		/^Linker script and memory map/ { on = 1 }
		on && /^ \.text/ { if (NF == 1) { getline nxt; $0 = $0 " " nxt } if (index($0, lib "(")) s += hex($3) }
		END { print s + 0 }' "$1" 2>/dev/null || echo 0
}

# modules MAP: flash bytes (.text + .rodata) per linked object, largest first
modules() {
	awk '
		function hex(x,  i, v) { x = tolower(x); sub(/^0x/, "", x); v = 0
			for (i = 1; i <= length(x); i++) v = v * 16 + index("0123456789abcdef", substr(x, i, 1)) - 1
			return v }
		/^Linker script and memory map/ { on = 1 }
		on && /^ \.(text|rodata)/ {
			if (NF == 1) { getline nxt; $0 = $0 " " nxt }
			o = $4; sub(/^.*\//, "", o); sub(/\)$/, "", o); s[o] += hex($3) }
		END { for (k in s) printf "%8d %s\n", s[k], k }' "$1" | sort -rn
}

# ---- running an image -------------------------------------------------------------
# run_semi TAG QEMU-ARGS...: runs in $dir/run, leaves fw.log, insn.txt, prof.txt.
run_semi() {
	tag=$1
	shift
	dir=$FW_DIR/img/$tag
	case $tag in rv32*) nmp=riscv64-unknown-elf-nm ;; *) nmp=arm-none-eabi-nm ;; esac
	mark=0x$($nmp "$dir/fw.elf" | awk '$3 == "fw_mark" { print $1 }')
	( cd "$dir/run" && rm -f ./*.raw insn.txt prof.txt &&
	  timeout "$FW_TIMEOUT" "$@" -display none -monitor none -serial null \
		-semihosting-config enable=on,target=native -icount shift=0,sleep=off \
		-kernel ../fw.elf -plugin "$PLUGIN,mark=$mark,out=insn.txt,prof=prof.txt" > qemu.out 2> fw.log )
}

# run_oled TAG: the lm3s6965evb with its OLED; when the image says "frame sent",
# takes QEMU's screendump (oled.ppm) through the monitor and quits.
run_oled() {
	(
		cd "$FW_DIR/img/$1/run" || exit 1
		rm -f mon.in oled.ppm fw.log
		mkfifo mon.in
		exec 3<>mon.in
		timeout "$FW_TIMEOUT" qemu-system-arm -M lm3s6965evb -display none -serial null \
			-semihosting-config enable=on,target=native -monitor stdio -kernel ../fw.elf \
			<mon.in >monitor.out 2>fw.log &
		qp=$!
		i=0
		while [ $i -lt $((FW_TIMEOUT * 10)) ]; do
			grep -q "^fw: frame sent\|^fw: failed\|FAULT" fw.log 2>/dev/null && break
			kill -0 $qp 2>/dev/null || break
			sleep 0.1
			i=$((i + 1))
		done
		printf 'screendump oled.ppm\nquit\n' >&3
		wait $qp
	)
}

# fit_and_run TAG TARGET METHOD W H FORMAT ORDERS RUNNER [extra -D...]
# Builds and runs the image. The arena is sized by the host's measured peak; a
# 32-bit target can need a little more (other struct layouts), so when the run
# reports arena_short=N the image is rebuilt with at least N more bytes (up to 4
# times, at least doubling the extra each time).
# Returns 0 after a run, 2 when the image does not fit the board, 1 when the
# build failed otherwise.
fit_and_run() {
	ftag=$1 ftarget=$2 fmethod=$3 fw=$4 fh=$5 ffmt=$6 forders=$7 frunner=$8
	shift 8
	more=0
	tries=0
	while :; do
		if ! build_image "$ftag" $ftarget "$fmethod" $fw $fh $ffmt $forders -DFW_ARENA_EXTRA=$more "$@"; then
			too_big "$ftag" && return 2
			return 1
		fi
		$frunner "$ftag"
		n=$(short_by "$ftag")
		[ "$n" -gt 0 ] && [ $tries -lt 4 ] || return 0
		# grow by what was missing, at least doubling (a method's need can
		# grow with the arena it is given)
		[ $n -gt $more ] || n=$more
		more=$((more + (n + 63) / 64 * 64))
		tries=$((tries + 1))
		echo "firmware: $ftag: the arena was $n bytes short on the target; again with $more more"
	done
}

run_m3() { run_semi "$1" qemu-system-arm -M mps2-an385; }
# now_s: seconds since the epoch (for the wall time of each image in the log)
now_s() { date +%s; }
run_m4() { run_semi "$1" qemu-system-arm -M mps2-an386; }
run_rv32() { run_semi "$1" qemu-system-riscv32 -M virt -bios none; }

# check_frames TAG METHOD W H: compares the image's frames with the host's.
# Prints per order BITEXACT/DIFFERS and the instruction counts; returns 1 on any
# difference or missing frame.
check_frames() {
	tag=$1 method=$2 cw=$3 ch=$4
	dir=$FW_DIR/img/$tag
	res=0
	k=0
	for order in raster interlaced; do
		ref=$dir/run/ref-$order.raw
		got=$dir/run/$tag-$order.raw
		"$FWREF" --method "$method" --size ${cw}x$ch --format $FMT --order $order $(mopts "$method") -o "$ref" || { res=1; continue; }
		insn=$(awk '$1 == "mark" { m[n++] = $2 } END { if (n >= 2 * (k + 1)) printf "%.0f\n", m[2 * k + 1] - m[2 * k]; else print "?" }' k=$k "$dir/run/insn.txt" 2>/dev/null)
		ticks=$(grep "tag=$tag-$order " "$dir/run/fw.log" | sed -n 's/.* ticks=\([0-9]*\) insn_per_tick=\([0-9]*\).*/\1 \2/p')
		est=$(echo "$ticks" | awk 'NF == 2 && $2 > 0 { printf "%.0f\n", $1 * $2 }')
		if [ -f "$got" ] && cmp -s "$ref" "$got"; then v=BITEXACT; else v=DIFFERS; res=1; fi
		printf 'firmware: %-22s %-10s %-8s insn/frame=%s (counter: %s)\n' "$tag" "$order" "$v" "$insn" "${est:-?}"
		if [ $v = DIFFERS ]; then
			grep "tag=$tag-$order " "$dir/run/fw.log" | sed 's/^/firmware:   image: /'
			if [ -f "$got" ]; then cmp "$ref" "$got" 2>&1 | head -1 | sed 's/^/firmware:   /'; else echo "firmware:   no frame file $got"; fi
		fi
		echo "$tag $order $v $insn ${cw}x$ch" >> "$SUMMARY"
		k=$((k + 1))
	done
	return $res
}

# ram_parts TAG METHOD DATA BSS ARENA PEAK: where an m3 image's RAM goes. The
# arena is static, sized at compile time by the peak a host render of this very
# frame held (scene2c's NAME_ARENA_PEAK; the 32-bit target's own peak is in its
# log), not by the pl_render_arena_bytes() bound; the image checks every frame's
# return code, so a frame that needed more fails with PL_ERR_NOMEM instead of
# overrunning. The stack: measured by painting, and the deepest static path.
ram_parts() {
	rdir=$FW_DIR/img/$1
	hpeak=$(sed -n 's/^#define FW_ARENA_PEAK \([0-9]*\)u*$/\1/p' "$rdir/fw_scene.h")
	bound=$(sed -n 's/^#define FW_ARENA_BYTES \([0-9]*\)u*$/\1/p' "$rdir/fw_scene.h")
	tpeak=$(sed -n 's/.* arena_peak=\([0-9]*\).*/\1/p' "$rdir/run/fw.log" | sort -n | tail -1)
	st=$(stack_static "$1" "$2")
	echo "firmware: $1: ram=$(($3 + $4 + $6)) = data $3 + bss $4 (arena $5: the host's peak for this frame $hpeak, the target's $tpeak, pl_render_arena_bytes() bound $bound; other bss $(($4 - $5))) + stack $6 (painted; static call graph: ${st#stack_static=}, path in $rdir/stack.txt)"
	echo "$1 ram $(($3 + $4 + $6)) $3 $4 $5 ${hpeak:-0} ${tpeak:-0} ${bound:-0} $6 ${st#stack_static=}" >> "$SUMMARY"
}

# ---- m3, m4, rv32: every method -------------------------------------------------
# At 320x240; a method whose image does not fit the board there (a frame-buffer
# method on the 4 MiB mps2) is proven at 160x120 instead, and one that fits at no
# size is reported as such (no firmware build can include it).
verdict_m3=BITEXACT
verdict_m4=BITEXACT
verdict_rv=BITEXACT
for method in $METHODS; do
	for target in m3 m4 rv32; do
		tag=$target-$method
		case $target in m3|m4) sz=arm-none-eabi; lib=$BUILD/$( [ $target = m3 ] && m3lib "$method" || echo cross-arm)/libpatchline.a ;;
		rv32) sz=riscv64-unknown-elf; lib=$BUILD/cross-fwrv32/libpatchline.a ;; esac
		v=BITEXACT
		r=2
		t0=$(now_s)
		# the mps2 boards: an arena too large for the 4 MiB SRAM goes to the
		# 16 MiB PSRAM (FW_ARENA_PSRAM) before the frame is made smaller
		case $target in m3|m4) fits="${W}x$H ${W}x$H:psram 160x120:psram" ;; *) fits="${W}x$H 160x120" ;; esac
		for try in $fits; do
			size=${try%:*} iw=${size%x*} ih=${size#*x}
			case $try in *:psram) pdef=-DFW_ARENA_PSRAM ;; *) pdef= ;; esac
			fit_and_run "$tag" $target "$method" $iw $ih $FMT 3 run_$target $pdef
			r=$?
			[ $r -eq 2 ] || break
			echo "firmware: $tag: does not fit the board at $size${pdef:+ with the arena in PSRAM} ($(grep -o "overflowed by [0-9]* bytes" "$FW_DIR/img/$tag/build.log" | head -1))"
		done
		dir=$FW_DIR/img/$tag
		if [ $r -eq 2 ]; then
			echo "firmware: $tag: n/a (fits the board at no size tried)"
			continue
		elif [ $r -ne 0 ]; then
			echo "firmware: $tag: build failed:"; tail -5 "$dir/build.log"; v=DIFFERS
		else
			rc=0
			grep -q "^fw: done" "$dir/run/fw.log" || { echo "firmware: $tag: the image did not finish:"; tail -4 "$dir/run/fw.log"; v=DIFFERS; }
			check_frames "$tag" "$method" $iw $ih || v=DIFFERS
			set -- $(sizes "$dir/fw.elf" $sz)
			flash=$1 data=$2 bss=$3 text=$4
			peak=$(sed -n 's/.*stack_peak=\([0-9]*\).*/\1/p' "$dir/run/fw.log")
			ctext=$(core_text "$dir/fw.map" "$lib")
			ram=$((data + bss + ${peak:-0}))
			arena=$(sed -n 's/.* arena=\([0-9]*\).*/\1/p' "$dir/run/fw.log" | head -1)
			echo "firmware: $tag: ${iw}x$ih flash=$flash (text=$text, core text=$ctext) ram=$ram (data=$data bss=$bss of which arena=${arena:-?}${pdef:+ in PSRAM}, stack_peak=${peak:-?}) in $(( $(now_s) - t0 )) s"
			echo "$tag size $flash $ram $data $bss ${peak:-0} $ctext ${iw}x$ih ${arena:-0}" >> "$SUMMARY"
			modules "$dir/fw.map" > "$dir/modules.txt"
			sh tests/firmware/profile.sh "$dir/fw.elf" "$dir/run/prof.txt" 25 $sz-nm > "$dir/profile.txt" 2>/dev/null &&
				[ $target = m3 ] && echo "firmware: $tag: profile (whole run, by function) in $dir/profile.txt: $(head -3 "$dir/profile.txt" | awk '{ printf "%s%s %s", (NR > 1 ? ", " : ""), $3, $2 }')"
			if [ $target = m3 ] && [ "${iw}x$ih" = ${W}x$H ]; then
				case $method in hybrid|watkins) ram_parts "$tag" "$method" "$data" "$bss" "${arena:-0}" "${peak:-0}" ;; esac
			fi
		fi
		[ $v = BITEXACT ] || { ok=0; case $target in m3) verdict_m3=DIFFERS ;; m4) verdict_m4=DIFFERS ;; rv32) verdict_rv=DIFFERS ;; esac; }
	done
done

# ---- oled: lm3s6965evb, SSD0323 over SPI ----------------------------------------
# The first method (streaming ones first) whose 128x64 gray4 image fits the
# board's 64 KiB of SRAM; with none, the test pattern proves the SPI chain.
verdict_oled=DIFFERS
oled_method=
streaming=
for m in $(awk '$4 == 1 { print $1 }' "$FW_DIR/methods.txt" 2>/dev/null); do
	case " $METHODS " in *" $m "*) streaming="$streaming $m" ;; esac
done
for m in $streaming $METHODS pattern; do
	[ "$m" = pattern ] && [ "$FW_PATTERN" != 1 ] && echo "firmware: oled: no method of this build fits the lm3s6965's 64 KiB of SRAM at ${OLED_W}x$OLED_H gray4; showing the test pattern"
	fit_and_run oled-$m oled "$m" $OLED_W $OLED_H gray4 2 run_oled -DFW_HOLD
	r=$?
	[ $r -eq 0 ] && { oled_method=$m; break; }
done
if [ -n "$oled_method" ]; then
	tag=oled-$oled_method
	dir=$FW_DIR/img/$tag
	if [ "$oled_method" = pattern ]; then
		# fwref built for pl_render cannot draw the pattern: build a pattern one
		cc -std=c99 -O2 $CPPFLAGS -I$F -I"$FW_DIR/scene" -DFW_PATTERN tests/firmware/fwref.c $F/frame.c $F/pattern.c \
			"$FW_DIR/scene/fw_scene.c" "$BUILD/libpatchline.a" -o "$dir/fwref-pattern" || exit 1
		oref=$dir/fwref-pattern
	else
		oref=$FWREF
	fi
	"$oref" --method "$oled_method" --size ${OLED_W}x$OLED_H --format gray4 --order interlaced $(mopts "$oled_method") \
		--oled-ppm "$dir/run/ref.ppm" -o "$dir/run/ref.raw"
	if grep -q "^fw: frame sent" "$dir/run/fw.log" && cmp -s "$dir/run/ref.ppm" "$dir/run/oled.ppm"; then
		verdict_oled=MATCH
	else
		tail -3 "$dir/run/fw.log"
	fi
	set -- $(sizes "$dir/fw.elf" arm-none-eabi)
	peak=$(sed -n 's/.*stack_peak=\([0-9]*\).*/\1/p' "$dir/run/fw.log")
	echo "firmware: $tag (lm3s6965evb, SSD0323 over SSI0, interlaced): $verdict_oled; flash=$1 ram=$(($2 + $3 + ${peak:-0}))"
else
	echo "firmware: oled: no image could be built"
fi
[ $verdict_oled = MATCH ] || ok=0

# ---- core .text per module, Cortex-M4 -Os -----------------------------------------
printf 'firmware: core .text per module (Cortex-M4 -Os):'
for o in "$BUILD"/cross-arm/obj/*.o; do
	n=$(basename "$o" .o | sed 's/^src_//; s/^ports_mem_mem$/ports-mem/; s/_/\//')
	printf ' %s=%s' "$n" "$(arm-none-eabi-size "$o" | awk 'NR == 2 { print $1 }')"
done
echo

# ---- figures for the final line -------------------------------------------------
fps() {  # fps METHOD: frames/s at 72 MHz from the m3 raster frame, or n/a
	awk -v t="m3-$1" -v mhz=$MHZ -v sz=${W}x$H '$1 == t && $2 == "raster" && $5 == sz && $4 ~ /^[0-9]+$/ && $4 > 0 { printf "%.2f", mhz * 1e6 / $4; f = 1 }
		END { if (!f) printf "n/a" }' "$SUMMARY"
}
for method in $METHODS; do
	echo "firmware: m3-$method: $(fps "$method") frames/s at $MHZ MHz (assuming 1 instruction = 1 cycle; QEMU counts instructions, not cycles)"
done
# flash/ram of the hybrid image; until hybrid exists, of the first streaming
# method, else the first method (said so).
fig=
for m in hybrid $(awk '$4 == 1 { print $1 }' "$FW_DIR/methods.txt" 2>/dev/null) $METHODS; do
	if awk -v t="m3-$m" -v sz=${W}x$H '$1 == t && $2 == "size" && $9 == sz { f = 1 } END { exit !f }' "$SUMMARY"; then fig=$m; break; fi
done
# The budgets of issue 6 (M3 at 72 MHz, 1 instruction = 1 cycle), reported here,
# not enforced: budget METHOD FLASH_MAX RAM_MAX FPS_MIN CORE_TEXT_MAX (- = none).
budget() {
	line=$(awk -v t="m3-$1" -v sz=${W}x$H '$1 == t && $2 == "size" && $9 == sz { print $3, $4, $8 }' "$SUMMARY")
	[ -n "$line" ] || { echo "firmware: budget $1: n/a (no such method in this build)"; return; }
	set -- "$1" "$2" "$3" "$4" "$5" $line "$(fps "$1")"
	awk -v m="$1" -v how="$(mopts "$1")" -v fmax="$2" -v rmax="$3" -v pmin="$4" -v tmax="$5" -v f="$6" -v r="$7" -v t="$8" -v p="$9" 'BEGIN {
		printf "firmware: budget %s (m3, 320x240 rgb565, %s):", m, how == "" ? "default settings" : how
		if (fmax != "-") printf " flash=%d/%d %s", f, fmax, f <= fmax ? "ok" : "OVER"
		if (rmax != "-") printf " ram=%d/%d %s", r, rmax, r <= rmax ? "ok" : "OVER"
		if (pmin != "-") printf " fps=%s/%s %s", p, pmin, (p != "n/a" && p + 0 >= pmin) ? "ok" : "UNDER"
		if (tmax != "-") printf " core_text=%d/%d %s", t, tmax, t < tmax ? "ok" : "OVER"
		printf "\n" }'
}
budget hybrid 65536 20480 4 -
budget watkins - 32768 10 8192
[ -n "$fig" ] && [ "$fig" != hybrid ] && echo "firmware: no hybrid in this build: flash/ram below are the m3-$fig image's"
set -- $(awk -v t="m3-$fig" '$1 == t && $2 == "size" { print $3, $4 }' "$SUMMARY") 0 0
flash=$1 ram=$2
echo "firmware: m4=$verdict_m4"
echo "firmware: m3=$verdict_m3 rv32=$verdict_rv oled=$verdict_oled flash=$flash ram=$ram fps_watkins=$(fps watkins) fps_hybrid=$(fps hybrid)"
[ $ok = 1 ]
