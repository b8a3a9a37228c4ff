# faust: plain GNU make. `make help` lists the targets.
#
#   make            release build: build/release/faust
#   make debug      debug build (poisoned arenas, -O0 -g): build/debug/faust
#   make asan       tests built with ASan+UBSan, and run
#   make test       lint, unit, lavapipe GPU (validation on), CLI and virtual-board tests
#   make board-test the virtual-board (QEMU) tests alone
#   make bench      performance figures (never part of test)
#   make accuracy-docs  every table and plot of docs/accuracy.md (never part of test)
#   make run        render the showcase through SVGF to faust.png
#   make lint       the layer rule (make layers), cppcheck, clang-tidy, gcc -fanalyzer
#   make fuzz       libFuzzer targets (clang)
#   make fuzz-long  each fuzz target for 10^6 executions
#   make install    PREFIX=/usr/local DESTDIR= (make uninstall: the same files removed)
#   make deb        the Debian package (dpkg-deb); make deb-test installs it in a fresh chroot
#   make docs       board/README.md's key table from the settings table (make man: faust(1))
#   make clean

CC       ?= cc
BUILD    ?= release
PREFIX   ?= /usr/local
BINDIR   ?= $(PREFIX)/bin
MANDIR   ?= $(PREFIX)/share/man
O        := build/$(BUILD)
SHO      := build/shaders
GLSLANG  ?= glslangValidator
SPIRVVAL ?= spirv-val

WARN     := -Wall -Wextra -Werror -Wsign-conversion -Wstrict-prototypes -Wshadow \
            -Wmissing-prototypes -Wvla -Wformat=2 -Wno-missing-field-initializers
CSTD     := -std=c11 -D_DEFAULT_SOURCE -D_POSIX_C_SOURCE=200809L
PKGS     := libpng libdrm gbm libsystemd
PKG_CFLAGS := $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
PKG_LIBS   := $(shell pkg-config --libs $(PKGS) 2>/dev/null)
# -l:libvulkan.so.1: the loader's soname, so a machine with only libvulkan1 links too
LIBS     := -l:libvulkan.so.1 $(PKG_LIBS) -lm

ifeq ($(BUILD),release)
  OPT := -O2 -DNDEBUG
else ifeq ($(BUILD),debug)
  OPT := -O0 -g3 -DFAUST_POISON
else ifeq ($(BUILD),asan)
  OPT := -O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -DFAUST_POISON
  LDFLAGS += -fsanitize=address,undefined
endif

CFLAGS  ?=
# no install path is compiled in: the board profiles are found beside the binary (board.h)
CPPFLAGS += -Isrc -Ishaders -I$(SHO) -Ibuild $(PKG_CFLAGS)
ALL_CFLAGS = $(CSTD) $(WARN) $(OPT) $(CFLAGS)

SRCS     := $(sort $(wildcard src/*.c))
OBJS     := $(SRCS:src/%.c=$(O)/obj/%.o)
LIB_OBJS := $(filter-out $(O)/obj/main.o,$(OBJS))
SHADER_SRCS := $(sort $(wildcard shaders/*.rgen shaders/*.rchit shaders/*.rmiss shaders/*.rahit \
                shaders/*.comp shaders/*.vert shaders/*.frag))
# shaders/pt.rgen -> build/shaders/pt_rgen.h with array pt_rgen_spv
shader_id = $(subst .,_,$(notdir $(1)))
SHADER_HDRS := $(foreach s,$(SHADER_SRCS),$(SHO)/$(call shader_id,$(s)).h)
UNIT_SRCS := $(sort $(wildcard tests/unit/test_*.c))
GPU_SRCS  := $(sort $(wildcard tests/gpu/test_*.c))
TEST_BINS := $(UNIT_SRCS:tests/unit/%.c=$(O)/tests/%) $(GPU_SRCS:tests/gpu/%.c=$(O)/tests/%)
TEST_SUPPORT := $(O)/obj/tests_support.o $(O)/obj/tests_svgf_ref.o

.PHONY: fuzz-long lint-tools all deps-test debug asan test unit-test board-test bench accuracy-docs run layers lint fuzz install uninstall deb deb-test clean help deps shaders docs man
all: $(O)/faust $(O)/faust.1

help:
	@sed -n '2,18p' Makefile | sed 's/^# \{0,1\}//'

# Missing tools or libraries: install them (Debian) or say what is needed.
deps:
	@tools/install-deps --check >/dev/null 2>&1 || tools/install-deps

# make test also boots the virtual board (QEMU, busybox, cpio, kmod) and
# renders the showcase (its meshes come from Debian: tools/fetch-assets)
deps-test:
	@tools/install-deps --board --check >/dev/null 2>&1 || tools/install-deps --board
	@tools/fetch-assets

$(O)/faust: $(OBJS)
	$(CC) $(LDFLAGS) -o $@ $^ $(LIBS)

# >>version: VERSION and the commit, rewritten only when they change (help.c)
VERSION  := $(shell cat VERSION)
GIT_REV  := $(shell git rev-parse --short HEAD 2>/dev/null)
FAUST_VERSION_TEXT := $(VERSION)$(if $(GIT_REV), (git $(GIT_REV)),)
build/version.h: FORCE
	@mkdir -p build
	@echo '#define FAUST_VERSION "$(FAUST_VERSION_TEXT)"' > $@.tmp
	@cmp -s $@.tmp $@ && rm -f $@.tmp || mv $@.tmp $@
FORCE:
$(O)/obj/help.o: build/version.h

$(O)/obj/%.o: src/%.c | $(SHO)/shaders_all.h
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(ALL_CFLAGS) -MMD -MP -c -o $@ $<

# >>docs: faust(1) and board/README.md's key table, both printed by faust from its settings table
$(O)/faust.1: $(O)/faust
	$(O)/faust help --man > $@.tmp && mv $@.tmp $@
man: $(O)/faust.1

docs: $(O)/faust
	$(O)/faust help --board-keys > build/board-keys.md
	awk -v t=build/board-keys.md '/<!-- settings table: end -->/ { skip = 0 } !skip { print } \
	  /<!-- settings table: begin -->/ { while ((getline l < t) > 0) print l; skip = 1 }' \
	  board/README.md > board/README.md.tmp && mv board/README.md.tmp board/README.md

# >>shaders: GLSL -> SPIR-V (validated) -> uint32_t array header, baked into the binary
$(SHO)/%.h:
	@mkdir -p $(SHO)
	$(GLSLANG) --target-env vulkan1.2 --target-env spirv1.4 -DFAUST_GLSL -Ishaders \
	  --depfile $@.d -o $(SHO)/$*.spv $(SHADER_SRC_$*) >/dev/null
	$(SPIRVVAL) --target-env vulkan1.2 $(SHO)/$*.spv
	$(GLSLANG) --target-env vulkan1.2 --target-env spirv1.4 -DFAUST_GLSL -Ishaders \
	  --vn $*_spv -o $@ $(SHADER_SRC_$*) >/dev/null
	@sed -i 's|^$(SHO)/$*.spv:|$@:|' $@.d

$(foreach s,$(SHADER_SRCS),$(eval SHADER_SRC_$(call shader_id,$(s)) := $(s)))
$(foreach s,$(SHADER_SRCS),$(eval $(SHO)/$(call shader_id,$(s)).h: $(s)))

# One generated list, so adding a shader file is all it takes (src/shaders.c).
$(SHO)/shaders_all.h: $(SHADER_HDRS) Makefile
	@mkdir -p $(SHO)
	@{ echo '/* generated by the Makefile: every shader in shaders/ */'; \
	   for h in $(notdir $(SHADER_HDRS)); do echo "#include \"$$h\""; done; \
	   echo '#define SHADER_LIST(X) \'; \
	   for h in $(basename $(notdir $(SHADER_HDRS))); do echo "	X($$h) \\"; done; \
	   echo; } > $@.tmp && mv $@.tmp $@

shaders: $(SHO)/shaders_all.h

# >>tests (-MMD: a test, or the support code, is rebuilt when a src/ header it includes changes)
$(O)/obj/tests_%.o: tests/%.c tests/%.h | $(SHO)/shaders_all.h
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) -Itests $(ALL_CFLAGS) -Wno-missing-prototypes -MMD -MP -c -o $@ $<

$(O)/tests/%: tests/unit/%.c $(LIB_OBJS) $(TEST_SUPPORT)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) -Itests $(ALL_CFLAGS) -Wno-missing-prototypes -MMD -MP $(LDFLAGS) -o $@ $< $(LIB_OBJS) $(TEST_SUPPORT) $(LIBS)

$(O)/tests/%: tests/gpu/%.c $(LIB_OBJS) $(TEST_SUPPORT)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) -Itests $(ALL_CFLAGS) -Wno-missing-prototypes -MMD -MP $(LDFLAGS) -o $@ $< $(LIB_OBJS) $(TEST_SUPPORT) $(LIBS)

test: deps-test
	$(MAKE) lint
	$(MAKE) $(O)/faust $(TEST_BINS)
	O=$(O) tests/run-all

unit-test: $(O)/faust $(TEST_BINS)
	O=$(O) ONLY=unit tests/run-all

# the virtual board alone (QEMU): the KMS backend, then faust itself
board-test: deps-test
	$(MAKE) $(O)/faust
	O=$(O) ONLY=board tests/run-all

asan:
	$(MAKE) BUILD=asan build/asan/faust $(patsubst build/$(BUILD)/%,build/asan/%,$(TEST_BINS))
	O=build/asan ASAN=1 FAUST_BOARD_TEST=0 tests/run-all

debug:
	$(MAKE) BUILD=debug build/debug/faust

# run, test and bench install what is missing first, then build in a fresh
# make so that the pkg-config flags are read after the install
bench: deps
	$(MAKE) $(O)/faust
	O=$(O) tools/bench

# every table and plot of docs/accuracy.md (tens of minutes on lavapipe; not in make test)
accuracy-docs: deps
	$(MAKE) $(O)/faust
	O=$(O) tools/accuracy-docs

# the showcase (its armadillo from Debian: tools/fetch-assets) through SVGF:
# 24 frames of the moving scene, 2 spp, 3 bounces, light sampling
run: deps
	@tools/fetch-assets
	$(MAKE) $(O)/faust
	VK_DRIVER_FILES=$${VK_DRIVER_FILES:-/usr/share/vulkan/icd.d/lvp_icd.json} \
	  $(O)/faust render --scene scenes/showcase.scene --mode svgf --gbuffer trace --nee \
	  --size 400x300 --spp 2 --bounces 3 --frames 24 --out faust.png
	@echo "wrote faust.png: the showcase, SVGF over 2 spp with NEE, frame 24"

# >>lint: cppcheck, clang-tidy, clang's warnings (gcc's are the build's), gcc -fanalyzer; all clean.
# cppcheck 2.10 reads arrays passed as outputs (memcpy(dst, ...), vec3 out
# parameters) as uninitialised reads: uninitvar is left to -fanalyzer and
# clang-analyzer, which track them correctly.
# >>layers: what may include what (tools/check-layers, README "Layers")
layers:
	tools/check-layers src

CPPCHECK   ?= cppcheck
CLANG_TIDY ?= clang-tidy
LINT_TOOLS  = $(CPPCHECK) clang $(CLANG_TIDY) gcc
lint: layers $(SHO)/shaders_all.h build/version.h lint-tools
	$(CPPCHECK) --quiet --error-exitcode=1 --std=c11 --enable=warning,performance,portability \
	  --inline-suppr --suppress=missingIncludeSystem --suppress=uninitvar --suppress=arrayIndexThenCheck -Isrc -Ishaders -I$(SHO) src
	clang $(CSTD) $(WARN) $(CPPFLAGS) -fsyntax-only $(SRCS)
	@# clang-tidy and gcc -fanalyzer file by file, on both cores: always
	@# from scratch (a header change must re-lint every file that includes it)
	rm -rf build/tidy build/analyzer
	$(MAKE) -j2 --no-print-directory $(TIDY_LOGS) $(ANALYZER_OBJS)

# a linter that is missing or crashes fails lint: it does not pass by silence
lint-tools:
	@for t in $(LINT_TOOLS); do command -v $$t >/dev/null 2>&1 || \
	  { echo "make lint: $$t is not installed (tools/install-deps installs it)"; exit 1; }; done

TIDY_LOGS     := $(SRCS:src/%.c=build/tidy/%.log)
ANALYZER_OBJS := $(SRCS:src/%.c=build/analyzer/%.c.o)
build/tidy/%.log: src/%.c $(SHO)/shaders_all.h
	@mkdir -p build/tidy
	@$(CLANG_TIDY) --quiet $< -- $(CSTD) $(CPPFLAGS) >$@ 2>&1; rc=$$?; \
	  if [ $$rc -ne 0 ]; then cat $@; echo "make lint: $(CLANG_TIDY) failed on $< (exit $$rc)"; rm -f $@; exit 1; fi
	@! grep -E 'warning:|error:' $@ || { rm -f $@; exit 1; }
build/analyzer/%.c.o: src/%.c $(SHO)/shaders_all.h
	@mkdir -p build/analyzer
	gcc $(CSTD) $(CPPFLAGS) -fanalyzer -Werror -c -o $@ $<

fuzz: $(SHO)/shaders_all.h
	$(MAKE) -f tests/fuzz/fuzz.mk

# each target 10^6 executions, one after another (CPU heavy: minutes)
fuzz-long:
	tools/fuzz-long

# >>install: PREFIX only decides where files go; faust finds its profiles
# beside its binary, so no install path is compiled in and nothing rebuilds
install: $(O)/faust $(O)/faust.1
	install -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(MANDIR)/man1
	install -m 755 $(O)/faust $(DESTDIR)$(BINDIR)/faust
	install -m 644 $(O)/faust.1 $(DESTDIR)$(MANDIR)/man1/faust.1
	tools/install-board "$(DESTDIR)" "$(PREFIX)"

uninstall:
	rm -f $(DESTDIR)$(BINDIR)/faust $(DESTDIR)$(MANDIR)/man1/faust.1
	tools/install-board --uninstall "$(DESTDIR)" "$(PREFIX)"

# the Debian package (dpkg-deb): build/faust-kiosk_VERSION_ARCH.deb
deb: $(O)/faust $(O)/faust.1
	tools/make-deb $(O) build

# the package in a fresh Debian 12 chroot (debootstrap; minutes, needs the
# mirror and root): installs it, runs faust selftest there (not in make test)
deb-test: deb
	tools/deb-test build/faust-kiosk_$(VERSION)_$$(dpkg --print-architecture).deb

clean:
	rm -rf build faust.png

-include $(OBJS:.o=.d)
-include $(TEST_SUPPORT:.o=.d) $(TEST_BINS:=.d)
-include $(wildcard $(SHO)/*.d)
