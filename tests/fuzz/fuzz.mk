# fuzz.mk: libFuzzer targets (make fuzz runs $(MAKE) -f tests/fuzz/fuzz.mk).
# clang with -fsanitize=fuzzer,address,undefined; the parsers' src/ files
# are compiled again with the sanitizers into build/fuzz/obj.
#   build/fuzz/fuzz_scene build/fuzz/fuzz_off build/fuzz/fuzz_obj build/fuzz/fuzz_ply
#   build/fuzz/fuzz_board
# Run one: build/fuzz/fuzz_off -max_total_time=60 tests/fuzz/corpus/off
# make fuzz-long (tools/fuzz-long): each target 10^6 runs, one after another.
FUZZ_CC  ?= clang
FO       := build/fuzz
SAN      := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
# -MMD: an object is rebuilt when a header it includes changes (a stale
# settings.o against a grown struct cli read as a stack overflow)
FCFLAGS  := -std=c11 -D_DEFAULT_SOURCE -D_POSIX_C_SOURCE=200809L -g -O1 $(SAN) -Isrc -Ishaders -MMD -MP
FUZZ_SRCS := arena err text mesh_load mesh_off mesh_obj mesh_ply scene_parse scene_anim
# what the scene parser builds once it has read a mesh (generators, Loop
# subdivision, the triangle order): sanitizers on, no coverage feedback,
# -O2. It is not parsing, and instrumented it took 3/4 of the scene target's
# time (SAH binning), for branches no input steers.
BUILD_SRCS := bvh mesh_order meshgen subdivide teapot
BUILD_OBJS := $(BUILD_SRCS:%=$(FO)/build/%.o)
FUZZ_OBJS := $(FUZZ_SRCS:%=$(FO)/obj/%.o) $(BUILD_OBJS)
# the board profile parser and the settings table it reads (no Vulkan)
BOARD_SRCS := arena err board settings cli kms_select
BOARD_OBJS := $(BOARD_SRCS:%=$(FO)/obj/%.o)
TARGETS  := scene off obj ply board

.PHONY: all
all: $(TARGETS:%=$(FO)/fuzz_%)

$(FO)/obj/%.o: src/%.c tests/fuzz/fuzz.mk
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FCFLAGS) -fsanitize=fuzzer-no-link -c -o $@ $<

$(BUILD_OBJS): $(FO)/build/%.o: src/%.c tests/fuzz/fuzz.mk
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FCFLAGS) -O2 -c -o $@ $<

$(FO)/fuzz_board: tests/fuzz/fuzz_board.c tests/fuzz/fuzz_arena.h $(BOARD_OBJS)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FCFLAGS) -fsanitize=fuzzer -o $@ $< $(BOARD_OBJS) -lm

$(FO)/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_mesh.h tests/fuzz/fuzz_arena.h $(FUZZ_OBJS)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FCFLAGS) -fsanitize=fuzzer -o $@ $< $(FUZZ_OBJS) -lm
.SECONDARY: $(FUZZ_OBJS) $(BOARD_OBJS)
-include $(wildcard $(FO)/obj/*.d $(FO)/build/*.d $(FO)/*.d)
