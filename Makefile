# patchline — one non-recursive Makefile.
#
#   make              core library, memory port, host tools, examples, tests
#   make test         run the host tests
#   make check        tests under ASan+UBSan, clang build, cross builds
#   make cross        core for Cortex-M4 and RV32, sizes, no-float / no-libc check
#   make bench        instruction counts (callgrind) table
#   make demo         install what is missing, build, write teapot.png
#   make install      PREFIX=/usr/local DESTDIR=

# ---- settings ---------------------------------------------------------------
CC       ?= cc
BUILD    ?= build
OPT      ?= -O2 -g
PREFIX   ?= /usr/local
DESTDIR  ?=
SAN      ?=
WARN     := -std=c99 -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes \
            -Wmissing-prototypes -Wold-style-definition -Wundef -Wcast-align \
            -Wcast-qual -Wwrite-strings -Wvla -Wformat=2 -Werror
# The core and the ports also promise -Wconversion and -Wdouble-promotion;
# tests and host tools compute references in double and are spared them.
STRICT   := -Wconversion -Wdouble-promotion
CPPFLAGS := -Iinclude -D_POSIX_C_SOURCE=200809L
CFLAGS_CORE := $(WARN) $(STRICT) $(OPT) $(SAN)
CFLAGS_HOST := $(WARN) $(OPT) $(SAN)
PNG_CFLAGS := $(shell pkg-config --cflags libpng 2>/dev/null)
PNG_LIBS   := $(shell pkg-config --libs libpng 2>/dev/null || echo -lpng)
HOST_LIBS  := $(PNG_LIBS) -lm -pthread

CROSS_ARM   := arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -Os -ffreestanding -ffunction-sections -fdata-sections
CROSS_RV32  := riscv64-unknown-elf-gcc -march=rv32imac -mabi=ilp32 -Os -ffreestanding -ffunction-sections -fdata-sections

# ---- sources ----------------------------------------------------------------
CORE_SRC  := $(sort $(wildcard src/*/*.c))
MEM_SRC   := $(sort $(wildcard ports/mem/*.c))
FILE_SRC  := $(sort $(wildcard ports/file/*.c))
TCOM_SRC  := $(sort $(wildcard tests/common/*.c))
TEST_SRC  := $(sort $(wildcard tests/test_*.c))
EXAMPLES  := plrender

CORE_OBJ  := $(CORE_SRC:%.c=$(BUILD)/obj/%.o)
MEM_OBJ   := $(MEM_SRC:%.c=$(BUILD)/obj/%.o)
FILE_OBJ  := $(FILE_SRC:%.c=$(BUILD)/obj/%.o)
TCOM_OBJ  := $(TCOM_SRC:%.c=$(BUILD)/obj/%.o)
TESTS     := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)

LIB       := $(BUILD)/libpatchline.a
FILELIB   := $(BUILD)/libplfile.a
BINS      := $(EXAMPLES:%=$(BUILD)/bin/%)

VERSION   := $(shell sed -n 's/^\#define PL_VERSION "\(.*\)"/\1/p' include/patchline.h)

.PHONY: all lib test check cross bench demo install install-check clean
all: $(LIB) $(FILELIB) $(BINS) $(TESTS)
lib: $(LIB)

# ---- rules ------------------------------------------------------------------
$(BUILD)/obj/src/%.o: src/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS_CORE) -MMD -MP -c $< -o $@

$(BUILD)/obj/ports/mem/%.o: ports/mem/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS_CORE) -MMD -MP -c $< -o $@

$(BUILD)/obj/ports/file/%.o: ports/file/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(PNG_CFLAGS) $(CFLAGS_CORE) -MMD -MP -c $< -o $@

$(BUILD)/obj/tests/%.o: tests/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) -Itests -Iports $(CFLAGS_HOST) -MMD -MP -c $< -o $@

$(BUILD)/obj/examples/%.o: examples/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) -Iports $(CFLAGS_HOST) -MMD -MP -c $< -o $@

$(LIB): $(CORE_OBJ) $(MEM_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && $(AR) rcs $@ $^

$(FILELIB): $(FILE_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && $(AR) rcs $@ $^

# examples/<prog>/*.c -> build/bin/<prog>, linked with the device ports too
# (plrender --port); the rules are made at the end of this file, once every
# section has added its programs to EXAMPLES and defined PORTSLIB.
define example_rule
$(BUILD)/bin/$(1): $(patsubst %.c,$(BUILD)/obj/%.o,$(sort $(wildcard examples/$(1)/*.c))) $(PORTSLIB) $(FILELIB) $(LIB)
	@mkdir -p $$(dir $$@)
	$$(CC) $$(SAN) $$(filter %.o,$$^) $$(filter %.a,$$^) $$(HOST_LIBS) $$(PORTS_LIBS) -o $$@
endef

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(TCOM_OBJ) $(FILELIB) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(SAN) $^ $(HOST_LIBS) -o $@

-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)

# ---- test -------------------------------------------------------------------
# Each test program prints "N passed, N failed"; the summary line adds them up.
test: $(TESTS) $(BINS)
	@pass=0; fail=0; bad=""; \
	for t in $(TESTS); do \
	  out=$$(PL_BIN=$(BUILD)/bin $$t 2>&1); rc=$$?; \
	  line=$$(printf '%s\n' "$$out" | grep -E '^[0-9]+ passed, [0-9]+ failed' | tail -1); \
	  printf '%-40s %s\n' "$$(basename $$t)" "$${line:-no result line}"; \
	  if [ $$rc -ne 0 ] || [ -z "$$line" ]; then printf '%s\n' "$$out" | grep -E 'FAIL|rror' | head -20; bad="$$bad $$t"; fi; \
	  p=$$(echo "$$line" | sed -E 's/^([0-9]+) passed.*/\1/'); f=$$(echo "$$line" | sed -E 's/.* ([0-9]+) failed.*/\1/'); \
	  pass=$$((pass + $${p:-0})); fail=$$((fail + $${f:-0})); \
	  if [ -z "$$line" ] || [ $$rc -ne 0 ]; then [ $${f:-0} -eq 0 ] && fail=$$((fail + 1)); fi; \
	done; \
	echo "tests: $$pass passed, $$fail failed"; \
	[ -z "$$bad" ]

# ---- cross builds -----------------------------------------------------------
CROSS_FORBID := '__aeabi_f|__aeabi_d|__aeabi_[a-z0-9]*2f|__aeabi_[a-z0-9]*2d|__(add|sub|mul|div|neg)(s|d)f3|__float|__fix|__extend|__trunc|__(eq|ne|lt|le|gt|ge|un)(s|d)f2|^malloc$$|^free$$|^calloc$$|^realloc$$|printf|^fopen$$|^puts$$'
define cross_rule
$(BUILD)/cross-$(1)/libpatchline.a: $(CORE_SRC) $(MEM_SRC) $(wildcard include/*.h include/patchline/*.h src/*.h)
	@mkdir -p $(BUILD)/cross-$(1)/obj
	@set -e; objs=""; for f in $(CORE_SRC) $(MEM_SRC); do \
	  o=$(BUILD)/cross-$(1)/obj/$$$$(echo $$$$f | tr / _ | sed 's/\.c$$$$/.o/'); \
	  $(2) $(CPPFLAGS) $(WARN) $(STRICT) -c $$$$f -o $$$$o; objs="$$$$objs $$$$o"; done; \
	rm -f $$@; $(3)-ar rcs $$@ $$$$objs
endef
$(eval $(call cross_rule,arm,$(CROSS_ARM),arm-none-eabi))
$(eval $(call cross_rule,rv32,$(CROSS_RV32),riscv64-unknown-elf))

# The lean firmware figure (issue 6: Watkins + Gouraud under 8 KiB of text):
# the core for Cortex-M4 -Os with the optional features off (config.h), a tiny
# program that renders with Watkins + Gouraud (tests/lean/watkins_gouraud.c)
# linked with --gc-sections (rgb565 only, no error diffusion); prints its text
# and the core's share of it.
LEAN_KNOBS := -DPL_WITH_AA=0 -DPL_WITH_TRANSPARENCY=0 -DPL_WITH_PHONG=0 -DPL_WITH_MESHES=0 \
              -DPL_WITH_FORMATS=0x10u -DPL_WITH_DIFFUSION=0
$(eval $(call cross_rule,lean,$(CROSS_ARM) $(LEAN_KNOBS),arm-none-eabi))
$(BUILD)/cross-lean/lean.elf: tests/lean/watkins_gouraud.c $(BUILD)/cross-lean/libpatchline.a
	$(CROSS_ARM) $(CPPFLAGS) $(LEAN_KNOBS) $(WARN) -c $< -o $(BUILD)/cross-lean/lean.o
	$(CROSS_ARM) -nostartfiles -Wl,--gc-sections -Wl,-Map=$(BUILD)/cross-lean/lean.map \
	  $(BUILD)/cross-lean/lean.o $(BUILD)/cross-lean/libpatchline.a -o $@
.PHONY: lean
lean: $(BUILD)/cross-lean/lean.elf
	@arm-none-eabi-size $< | awk 'NR == 2 {t = $$1} END {printf "lean: Watkins + Gouraud firmware (Cortex-M4 -Os, gc-sections, %s): text+rodata=%d B", "$(LEAN_KNOBS)", t}'
	@awk 'function hex(s, i, v, c) { v = 0; s = tolower(s); sub(/^0x/, "", s); for (i = 1; i <= length(s); i++) { c = index("0123456789abcdef", substr(s, i, 1)) - 1; v = v * 16 + c } return v } \
	  /^Linker script and memory map/ {m = 1} !m {next} \
	  /^ \.text/ { if (NF >= 4) { sz = hex($$3); f = $$4 } else { getline; sz = hex($$2); f = $$3 } \
	    if (f ~ /libpatchline\.a/) core += sz; else other += sz } \
	  END {printf " (code: core %d B, libgcc/libc/main %d B)\n", core, other}' $(BUILD)/cross-lean/lean.map

cross: $(BUILD)/cross-arm/libpatchline.a $(BUILD)/cross-rv32/libpatchline.a
	@set -e; for t in arm:arm-none-eabi rv32:riscv64-unknown-elf; do \
	  d=$${t%%:*}; p=$${t#*:}; lib=$(BUILD)/cross-$$d/libpatchline.a; \
	  echo "== $$d ($$p) =="; $$p-size -t $$lib | awk 'NR>1 && $$6 != "(TOTALS)" {sub(/.*\//,"",$$6); printf "  %-22s text=%6s data=%s bss=%s\n",$$6,$$1,$$2,$$3} $$6=="(TOTALS)" {printf "text=%s data=%s bss=%s (total)\n",$$1,$$2,$$3}'; \
	  bad=$$($$p-nm -u $$lib | awk '{print $$2}' | grep -E $(CROSS_FORBID) | sort -u || true); \
	  if [ -n "$$bad" ]; then echo "cross: $$d references forbidden symbols:"; echo "$$bad"; exit 1; fi; \
	  rw=$$($$p-size $$lib | awk 'NR>1 && ($$2 + $$3) > 0 {print $$6}'); \
	  if [ -n "$$rw" ]; then echo "cross: $$d has mutable static data (.data/.bss) in:"; echo "$$rw"; exit 1; fi; \
	done; echo "cross: OK (no floating-point helpers, no malloc/free/printf/fopen, no .data/.bss)"
	@$(MAKE) --no-print-directory lean

# ---- check: everything CI runs ----------------------------------------------
check:
	$(MAKE) test BUILD=build/asan OPT="-O1 -g -fno-omit-frame-pointer" \
	  SAN="-fsanitize=address,undefined -fno-sanitize-recover=all"
	$(MAKE) all CC=clang BUILD=build/clang
	$(MAKE) test CC=clang BUILD=build/clang
	$(MAKE) cross
	$(MAKE) install-check
	$(MAKE) firmware-test
	@# the ports against the kernel's own drivers in a VM; its waits are bounded
	@# but independent of host load, so no retry (tests/vm/README.md)
	$(MAKE) vm-test

# ---- demo, bench, install ---------------------------------------------------
demo:
	@sh .ci/deps.sh
	$(MAKE) all
	$(BUILD)/bin/plrender teapot -o teapot.png
	@echo "wrote teapot.png"

bench: all
	sh tests/bench.sh $(BUILD)

install: $(LIB) $(FILELIB) $(BUILD)/bin/plrender
	install -d $(DESTDIR)$(PREFIX)/include/patchline $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/bin
	install -m 644 include/patchline.h $(DESTDIR)$(PREFIX)/include/
	install -m 644 include/patchline/*.h $(DESTDIR)$(PREFIX)/include/patchline/
	install -m 644 $(LIB) $(FILELIB) $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(BUILD)/bin/plrender $(DESTDIR)$(PREFIX)/bin/
	for pc in patchline patchline-file; do \
	  sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|$(VERSION)|g' $$pc.pc.in \
	    > $(DESTDIR)$(PREFIX)/lib/pkgconfig/$$pc.pc; done

# installs into a scratch DESTDIR and builds a program against it with pkg-config
install-check:
	rm -rf $(BUILD)/stage && $(MAKE) install DESTDIR=$(CURDIR)/$(BUILD)/stage PREFIX=/usr
	printf '#include <patchline.h>\n#include <stdio.h>\nint main(void){puts(pl_err_str(PL_ERR_NOMEM));return 0;}\n' > $(BUILD)/stage/t.c
	PKG_CONFIG_SYSROOT_DIR=$(CURDIR)/$(BUILD)/stage PKG_CONFIG_LIBDIR=$(CURDIR)/$(BUILD)/stage/usr/lib/pkgconfig \
	  sh -c '$(CC) $(BUILD)/stage/t.c $$(pkg-config --cflags --libs patchline) -o $(BUILD)/stage/t'
	$(BUILD)/stage/t | grep -q "arena too small" && test -x $(BUILD)/stage/usr/bin/plrender && echo "install-check: OK"

clean:
	rm -rf build

# ---- ports (issue 5) ------------------------------------------------------------
# Linux device ports (ports/fbdev, v4l2, gud, spi, open.c) in libplports.a, the
# fbdemo program, the ports' host tests (tests/test_ports_*.c) and the VM test
# against the kernel's own drivers (tests/vm/, see tests/vm/run.sh). Needs
# libusb-1.0-0-dev, liblz4-dev and libgpiod-dev (v1); vm-test also installs what
# it misses.
PORTS_SRC   := $(sort $(wildcard ports/fbdev/*.c ports/v4l2/*.c ports/gud/*.c ports/spi/*.c ports/open.c))
PORTS_OBJ   := $(PORTS_SRC:%.c=$(BUILD)/obj/%.o)
PORTSLIB    := $(BUILD)/libplports.a
USB_CFLAGS  := $(shell pkg-config --cflags libusb-1.0 2>/dev/null || echo -I/usr/include/libusb-1.0)
PORTS_LIBS  := $(if $(wildcard ports/gud/*.c),-lusb-1.0 -llz4) $(if $(wildcard ports/spi/*.c),-lgpiod) -lpthread
FBDEMO      := $(BUILD)/bin/fbdemo
FBDEMO_OBJ  := $(patsubst %.c,$(BUILD)/obj/%.o,$(sort $(wildcard examples/fbdemo/*.c)))
# fbdemo takes plrender's options: its parser, scene setup and built-in teapot are linked in.
FBDEMO_PLR  := $(patsubst %.c,$(BUILD)/obj/%.o,examples/plrender/options.c examples/plrender/scene.c examples/plrender/teapot_bpt.c examples/plrender/analysis.c)
VM_DIR      := $(BUILD)/vm
VM_COMMON   := $(patsubst %.c,$(BUILD)/obj/%.o,tests/vm/frames.c tests/vm/vmlink.c tests/vm/gudctl.c)
VM_PLVM_OBJ := $(patsubst %.c,$(BUILD)/obj/%.o,tests/vm/plvm.c tests/vm/spimodel.c $(sort $(wildcard tests/vm/t_*.c)))
VM_BINS     := $(VM_DIR)/bin/plvm $(VM_DIR)/bin/vmhost \
               $(if $(wildcard tests/vm/plvm_usb.c),$(VM_DIR)/bin/plvm-usb) \
               $(if $(wildcard tests/vm/gudev.c),$(VM_DIR)/bin/gudev) \
               $(if $(FBDEMO_OBJ),$(VM_DIR)/bin/fbdemo) $(VM_DIR)/bin/plrender

.PHONY: ports vm-test vm-bins
all: $(PORTSLIB) $(if $(FBDEMO_OBJ),$(FBDEMO))
ports: $(PORTSLIB)

# ports/<port>/*.c (the mem and file rules above are more specific and win).
$(BUILD)/obj/ports/%.o: ports/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(USB_CFLAGS) $(CFLAGS_CORE) -MMD -MP -c $< -o $@

$(BUILD)/obj/tests/vm/%.o: tests/vm/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) -Itests -Iports $(USB_CFLAGS) $(CFLAGS_HOST) -MMD -MP -c $< -o $@

$(PORTSLIB): $(PORTS_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && $(AR) rcs $@ $^

$(FBDEMO): $(FBDEMO_OBJ) $(FBDEMO_PLR) $(PORTSLIB) $(FILELIB) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(SAN) $^ $(HOST_LIBS) $(PORTS_LIBS) -o $@

# Host tests of the ports link the port library too.
$(BUILD)/tests/test_ports_%: $(BUILD)/obj/tests/test_ports_%.o $(TCOM_OBJ) $(PORTSLIB) $(FILELIB) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(SAN) $(filter %.o,$^) $(filter %.a,$^) $(HOST_LIBS) $(PORTS_LIBS) -o $@

# The SPI test feeds the controller model the VM test uses too.
$(BUILD)/tests/test_ports_spi: $(BUILD)/obj/tests/vm/spimodel.o $(BUILD)/obj/tests/vm/frames.o

# Guest programs: static, except the libusb one (libusb-1.0.a needs libudev.a,
# which Debian does not ship); initramfs.sh copies its libraries.
$(VM_DIR)/bin/plvm: $(VM_PLVM_OBJ) $(VM_COMMON) $(PORTSLIB) $(FILELIB) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) -static $^ $(if $(wildcard ports/spi/*.c),-lgpiod) $(if $(wildcard ports/gud/*.c),-llz4) -lpthread -lm -o $@

$(VM_DIR)/bin/plvm-usb: $(BUILD)/obj/tests/vm/plvm_usb.o $(VM_COMMON) $(PORTSLIB) $(FILELIB) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $^ $(PORTS_LIBS) -lm -o $@

$(VM_DIR)/bin/gudev: $(BUILD)/obj/tests/vm/gudev.o
	@mkdir -p $(dir $@)
	$(CC) -static $^ -llz4 -lpthread -lm -o $@

$(VM_DIR)/bin/fbdemo: $(FBDEMO_OBJ) $(FBDEMO_PLR) $(PORTSLIB) $(FILELIB) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) -static $^ $(shell pkg-config --static --libs libpng 2>/dev/null || echo -lpng16 -lz) -lpthread -lm -o $@

# plrender in the guest (--port against the real drivers): the host build's
# objects, linked without sanitizers, dynamic like plvm-usb (libusb).
$(VM_DIR)/bin/plrender: $(patsubst %.c,$(BUILD)/obj/%.o,$(sort $(wildcard examples/plrender/*.c))) $(PORTSLIB) $(FILELIB) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(filter %.o,$^) $(filter %.a,$^) $(HOST_LIBS) $(PORTS_LIBS) -o $@

$(VM_DIR)/bin/vmhost: $(BUILD)/obj/tests/vm/vmhost.o $(VM_COMMON) $(FILELIB) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $^ $(HOST_LIBS) -o $@

vm-bins: $(VM_BINS)

# Boots Debian's kernel in QEMU (TCG) and tests every port against real drivers;
# ends with "vm-test: fbdev=... v4l2=... usb=... gpio=... spi=..." (see tests/vm/).
vm-test: $(VM_BINS) $(BUILD)/bin/plrender
	@bash tests/vm/run.sh $(BUILD)

# ---- firmware (issue 6) ---------------------------------------------------------
# The core on emulated boards (examples/firmware/, tests/firmware/run.sh): Cortex-M3
# mps2-an385, Cortex-M4 mps2-an386, RV32 qemu virt, lm3s6965evb with its SSD0323
# OLED. `make firmware-test` builds the core for each target, links the images,
# runs them under QEMU with a time limit, compares every frame byte for byte with
# the host's and ends with one line "firmware: m3=... rv32=... oled=... flash=...
# ram=... fps_watkins=... fps_hybrid=...". Needs qemu-system-arm, qemu-system-misc,
# gcc-arm-none-eabi (+ libnewlib-arm-none-eabi) and gcc-riscv64-unknown-elf.
# FW_PATTERN=1 runs the interim test pattern instead of pl_render (the chain
# without the core); FW_METHODS="watkins hybrid" tests only those methods.
# `make check` runs it with every method (about 8 minutes on 2 cores).
FW_PATTERN  ?= 0
FW_DIR      := $(BUILD)/firmware$(if $(filter 1,$(FW_PATTERN)),-pattern)
FW_TIMEOUT  ?= 900
# The m3 and OLED images link the core built lean (examples/firmware/fw_config.h:
# the PL_WITH_ knobs of config.h) with per-function stack figures (.su, .ci) for
# tests/firmware/stack.sh; the m4 and rv32 images link the full core.
CROSS_M3    := arm-none-eabi-gcc -mcpu=cortex-m3 -mthumb -Os -ffreestanding -ffunction-sections -fdata-sections \
               -include examples/firmware/fw_config.h -fstack-usage -fcallgraph-info=su
# Debian's RV32 toolchain has no libc headers: the firmware's own string.h;
# -misa-spec=2.2 keeps CSR instructions in the base ISA with the rv32imac libgcc.
CROSS_FWRV  := $(CROSS_RV32) -misa-spec=2.2 -Iexamples/firmware/libc
FW_HOSTDEF  := $(if $(filter 1,$(FW_PATTERN)),-DFW_PATTERN)
FW_TOOLS    := $(BUILD)/bin/scene2c $(FW_DIR)/fwref $(FW_DIR)/libinsn.so $(FW_DIR)/lean-check
FW_LIBS     := $(BUILD)/cross-m3/libpatchline.a $(BUILD)/cross-m3g/libpatchline.a $(BUILD)/cross-arm/libpatchline.a \
               $(BUILD)/cross-fwrv32/libpatchline.a

.PHONY: firmware firmware-test
$(eval $(call example_rule,scene2c))
all: $(BUILD)/bin/scene2c
$(eval $(call cross_rule,m3,$(CROSS_M3),arm-none-eabi))
$(BUILD)/cross-m3/libpatchline.a: examples/firmware/fw_config.h
# the Watkins + Gouraud image's core: no per-pixel shading in the polygon methods;
# -fconserve-stack: the lean build inlines more (enter_cell 264 -> 2120 B of frame),
# this keeps its static stack path at 6,064 B instead of 6,856
$(eval $(call cross_rule,m3g,$(CROSS_M3) -DFW_GOURAUD_ONLY -fconserve-stack,arm-none-eabi))
$(BUILD)/cross-m3g/libpatchline.a: examples/firmware/fw_config.h
$(eval $(call cross_rule,fwrv32,$(CROSS_FWRV),riscv64-unknown-elf))

# The teapot as const data; the per-image arena headers are made by run.sh.
$(FW_DIR)/scene/fw_scene.c: tests/data/teapot.bpt $(BUILD)/bin/scene2c
	@mkdir -p $(dir $@)
	$(BUILD)/bin/scene2c $< -o $@ --header $(FW_DIR)/scene/fw_scene.h --name fw

$(FW_DIR)/fwref: tests/firmware/fwref.c examples/firmware/frame.c examples/firmware/pattern.c \
                 examples/firmware/frame.h $(FW_DIR)/scene/fw_scene.c $(LIB)
	$(CC) $(CPPFLAGS) -Iexamples/firmware -I$(FW_DIR)/scene $(CFLAGS_HOST) $(FW_HOSTDEF) \
	  $(filter %.c,$^) $(LIB) -o $@

# The lean core (examples/firmware/fw_config.h) on the host, under the sanitizers:
# tests/firmware/lean.c checks that what it leaves out is refused cleanly.
FW_SANFLAGS := -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all
FW_LEAN_OBJ := $(patsubst %.c,$(FW_DIR)/lean/%.o,$(CORE_SRC) $(MEM_SRC))
$(FW_DIR)/lean/%.o: %.c examples/firmware/fw_config.h $(wildcard include/*.h include/patchline/*.h src/*.h src/*/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(WARN) $(STRICT) $(FW_SANFLAGS) -include examples/firmware/fw_config.h -c $< -o $@

$(FW_DIR)/lean-check: tests/firmware/lean.c $(FW_DIR)/scene/fw_scene.c $(FW_LEAN_OBJ)
	$(CC) $(CPPFLAGS) -I$(FW_DIR)/scene $(WARN) $(FW_SANFLAGS) -include examples/firmware/fw_config.h \
	  $(filter %.c,$^) $(FW_LEAN_OBJ) -o $@

# The instruction-counting QEMU plugin (declares the few plugin API calls it uses).
$(FW_DIR)/libinsn.so: tests/firmware/insn.c
	@mkdir -p $(dir $@)
	$(CC) -std=c99 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -shared -fPIC \
	  -fvisibility=hidden $< -o $@

firmware: $(FW_TOOLS) $(FW_LIBS)

firmware-test: firmware
	@BUILD=$(BUILD) FW_DIR=$(FW_DIR) FW_PATTERN=$(FW_PATTERN) FW_TIMEOUT=$(FW_TIMEOUT) FW_METHODS="$(FW_METHODS)" \
	  CROSS_M3="$(CROSS_M3)" CROSS_M4="$(CROSS_ARM)" CROSS_RV="$(CROSS_FWRV)" \
	  CPPFLAGS="$(CPPFLAGS)" sh tests/firmware/run.sh

# ---- example programs (after every section has named its own) ----------------
$(foreach e,$(EXAMPLES),$(eval $(call example_rule,$(e))))
