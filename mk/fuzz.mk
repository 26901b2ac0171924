# Fuzzing (included by the top Makefile; docs/fuzzing.md). libFuzzer harnesses in
# tests/fuzz/, one per parser: RDT records, the HPJ joint protocol, KUKA RSI XML, ABB EGM
# protobuf messages, CAN frames into the
# CiA 402 master and drive, scenario files, replay CSV, parameters files, URDF; and one for
# the controller's own boundary (hpfc_init, hpfc_step).
#   make fuzz                     each harness FUZZ_SECONDS (60) with clang, ASan, UBSan
#   make fuzz FUZZ_SECONDS=300 FUZZ_JOBS=2 FUZZ_TARGETS='cia402 jproto'
#   make fuzz FUZZ_RUNS=10000000 FUZZ_TARGETS=urdf   a count of executions, not a time
#   make fuzz-merge               new inputs of $(BUILD)/fuzz/new into the corpus (-merge=1)
#   make fuzz-replay              the corpora through gcc builds of the harnesses (make test)
#   make fuzz-corpus              regenerate the gen-* seeds of tests/fuzz/corpus/

FUZZ_NAMES   := rdt jproto rsi egm cia402 scenario csv params urdf step netft
FUZZ_TARGETS ?= $(FUZZ_NAMES)
FUZZ_SECONDS ?= 60
FUZZ_RUNS    ?=
FUZZ_JOBS    ?= 1
FUZZ_CC      ?= clang
FUZZ_DIR     := $(BUILD)/fuzz
FUZZ_REPLAY_DIR := $(BUILD)/fuzz-replay
FUZZ_CORPUS  := tests/fuzz/corpus
# clang's -fsanitize=undefined includes float-cast-overflow; every report aborts.
FUZZ_SAN     ?= -fsanitize=address,undefined -fno-sanitize-recover=all
FUZZ_CFLAGS  ?= -O1 -g -fno-omit-frame-pointer
# The tests' warnings, without -Werror: clang warns about things gcc does not, and the
# gcc build (fuzz-replay, in make test) is the one that enforces them.
FUZZ_ALLFLAGS := $(filter-out -Werror,$(WARN)) -D_POSIX_C_SOURCE=200809L $(FUZZ_CFLAGS) $(FUZZ_SAN)
FUZZ_INC := -Iinclude -Iport -Ihost -Itests/fuzz

# What each harness links, as sources (fuzz build) and as the main build's objects
# (replay build: the same objects make test links).
fuzz_src_rdt      := port/rdt.c
fuzz_src_jproto   := port/jproto.c
fuzz_src_rsi      := port/rsi.c
# egm: the generated descriptors too; nanopb's runtime is Debian's archive, built
# without the fuzzer's instrumentation (docs/fuzzing.md)
fuzz_src_egm      := port/egm.c port/egm.pb.c
fuzz_src_cia402   := port/canopen.c port/cia402.c port/cia402_drive_emu.c \
                     port/can_io_socketcan.c port/port.c
fuzz_src_csv      := host/csv.c
fuzz_src_params   := host/params_file.c host/csv.c host/input_file.c host/err_msg.c $(SRC)
fuzz_src_scenario := host/scenario.c host/params_file.c host/csv.c host/scene.c host/shape.c host/shape_file.c \
                     host/sensor_cfg.c host/cell.c host/cli.c host/arm.c host/urdf.c host/input_file.c \
                     host/err_msg.c $(SRC)
fuzz_src_urdf     := host/urdf.c host/input_file.c host/err_msg.c $(SRC)
fuzz_src_step     := $(SRC)
fuzz_obj_rdt      := $(PORT_LIB)
fuzz_obj_jproto   := $(PORT_LIB)
fuzz_obj_rsi      := $(PORT_LIB)
fuzz_obj_egm      := $(PORT_LIB)
fuzz_obj_cia402   := $(PORT_LIB)
fuzz_obj_csv      := $(HOST_LIB)
fuzz_obj_params   := $(HOST_LIB) $(LIB)
fuzz_obj_scenario := $(HOST_LIB) $(LIB)
fuzz_obj_urdf     := $(HOST_LIB) $(LIB)
# libraries beyond libm
fuzz_libs_urdf    := -lexpat
fuzz_libs_scenario := -lexpat -ladmesh
fuzz_libs_egm     := $(NANOPB_LIBS)
fuzz_obj_step     := $(LIB)
# the calibration page's HTTP and XML readers (docs/rdt.md)
fuzz_src_netft    := host/http_msg.c host/netft_page.c host/csv.c
fuzz_obj_netft    := $(HOST_LIB)
fuzz_libs_netft   := -lexpat

FUZZ_BIN   := $(patsubst %,$(FUZZ_DIR)/fuzz_%,$(FUZZ_NAMES))
FUZZ_OBJ   := $(patsubst %,$(FUZZ_DIR)/obj/%.o,$(sort $(basename $(foreach n,$(FUZZ_NAMES),$(fuzz_src_$(n)) tests/fuzz/fuzz_$(n).c))))
FUZZ_RBIN  := $(patsubst %,$(FUZZ_REPLAY_DIR)/fuzz-replay-%,$(FUZZ_NAMES))
# The replay builds' own objects: each harness and the main that feeds it files.
FUZZ_ROBJ  := $(patsubst %,$(FUZZ_REPLAY_DIR)/obj/fuzz_%.o,$(FUZZ_NAMES)) $(FUZZ_REPLAY_DIR)/obj/replay_main.o
FUZZ_GEN   := $(FUZZ_REPLAY_DIR)/gen_corpus

.PHONY: fuzz fuzz-build fuzz-run fuzz-merge fuzz-replay fuzz-replay-build fuzz-corpus deps-fuzz
.SECONDARY: $(FUZZ_OBJ)

deps-fuzz:
	@sh tools/deps.sh fuzz

fuzz: deps-fuzz
	@$(MAKE) --no-print-directory fuzz-build
	@$(MAKE) --no-print-directory fuzz-run

fuzz-build: $(patsubst %,$(FUZZ_DIR)/fuzz_%,$(FUZZ_TARGETS))

fuzz-run:
	@FUZZ_RUNS='$(FUZZ_RUNS)' sh tests/fuzz/run.sh $(FUZZ_DIR) $(FUZZ_SECONDS) $(FUZZ_JOBS) $(FUZZ_TARGETS)

# Library and harness sources under the fuzzer's coverage instrumentation. Header
# dependencies: DEPFLAGS of the top Makefile, read at the end of this file.
$(FUZZ_DIR)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_INC) $(FUZZ_ALLFLAGS) -fsanitize=fuzzer-no-link $(DEPFLAGS) -c $< -o $@

# The harnesses for the replay build, with gcc and the tests' warnings: objects, so that
# each source has its .d file (one compile of two sources would keep the last one's).
$(FUZZ_REPLAY_DIR)/obj/%.o: tests/fuzz/%.c
	@mkdir -p $(dir $@)
	$(CC) $(FUZZ_INC) $(HOST_CFLAGS) $(DEPFLAGS) -c $< -o $@
# Objects of another compiler are rebuilt (mk/cross.mk's stamp, as the main build's).
$(FUZZ_ROBJ): $(HPFC_TC_STAMP)

define fuzz_link
$(FUZZ_DIR)/fuzz_$(1): $(FUZZ_DIR)/obj/tests/fuzz/fuzz_$(1).o $(patsubst %.c,$(FUZZ_DIR)/obj/%.o,$(fuzz_src_$(1)))
	$$(FUZZ_CC) $$(FUZZ_ALLFLAGS) -fsanitize=fuzzer $$^ $(fuzz_libs_$(1)) -lm -o $$@

$(FUZZ_REPLAY_DIR)/fuzz-replay-$(1): $(FUZZ_REPLAY_DIR)/obj/fuzz_$(1).o $(FUZZ_REPLAY_DIR)/obj/replay_main.o $(fuzz_obj_$(1))
	$$(CC) $$(HOST_CFLAGS) $(FUZZ_REPLAY_DIR)/obj/fuzz_$(1).o $(FUZZ_REPLAY_DIR)/obj/replay_main.o \
	  $(fuzz_obj_$(1)) $(fuzz_libs_$(1)) -lm -o $$@
endef
$(foreach n,$(FUZZ_NAMES),$(eval $(call fuzz_link,$(n))))

# Merges what a run found into the committed corpus: only inputs that reach an edge
# the corpus does not (-use_counters=0: edges, not hit counts, or the corpus grows ten
# times). Review the result (count, sizes) before committing it.
FUZZ_MERGE_FLAGS ?= -use_counters=0
fuzz-merge: fuzz-build
	@for n in $(FUZZ_TARGETS); do \
	  [ -d $(FUZZ_DIR)/new/$$n ] || continue; \
	  echo "== merge $$n"; \
	  $(FUZZ_DIR)/fuzz_$$n -merge=1 $(FUZZ_MERGE_FLAGS) $(FUZZ_CORPUS)/$$n $(FUZZ_DIR)/new/$$n </dev/null 2>&1 | \
	    grep 'MERGE-OUTER: [0-9]* new files'; \
	done

fuzz-replay-build: $(FUZZ_RBIN)

# Every corpus file (and the real scenario, CSV and parameter files) through each
# harness, built with gcc and the tests' warnings; tests/tools/test_fuzz_replay.sh runs
# this in make test.
fuzz-replay: fuzz-replay-build
	@BUILD=$(BUILD) sh tests/tools/test_fuzz_replay.sh

$(FUZZ_GEN): tests/fuzz/gen_corpus.c $(PORT_LIB) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(FUZZ_INC) $(HOST_CFLAGS) $(DEPFLAGS) $< $(PORT_LIB) $(LIB) -lm -o $@

fuzz-corpus: $(FUZZ_GEN)
	@for n in $(FUZZ_NAMES); do mkdir -p $(FUZZ_CORPUS)/$$n; rm -f $(FUZZ_CORPUS)/$$n/gen-*; done
	$(FUZZ_GEN) $(FUZZ_CORPUS)

# Line and branch coverage of the parsers by a corpus (clang source-based coverage):
#   make fuzz-coverage [FUZZ_COV_SCRATCH=1: the scratch corpus of make fuzz too]
FUZZ_COV_DIR := $(FUZZ_DIR)/coverage
FUZZ_COV_SCRATCH ?= 0
FUZZ_PROFDATA ?= $(firstword $(shell command -v llvm-profdata llvm-profdata-14 2>/dev/null))
FUZZ_LLVM_COV ?= $(firstword $(shell command -v llvm-cov llvm-cov-14 2>/dev/null))
.PHONY: fuzz-coverage
fuzz-coverage: deps-fuzz
	@rm -rf $(FUZZ_COV_DIR); mkdir -p $(FUZZ_COV_DIR)
	@for n in $(FUZZ_TARGETS); do \
	  case $$n in \
	    rdt) s="$(fuzz_src_rdt)";; jproto) s="$(fuzz_src_jproto)";; \
	    rsi) s="$(fuzz_src_rsi)";; egm) s="$(fuzz_src_egm) $(NANOPB_LIBS)";; cia402) s="$(fuzz_src_cia402)";; csv) s="$(fuzz_src_csv)";; \
	    params) s="$(fuzz_src_params)";; scenario) s="$(fuzz_src_scenario) -lexpat -ladmesh";; \
	    urdf) s="$(fuzz_src_urdf) -lexpat";; step) s="$(fuzz_src_step)";; \
	    netft) s="$(fuzz_src_netft) -lexpat";; esac; \
	  $(FUZZ_CC) $(FUZZ_INC) -std=c99 -D_POSIX_C_SOURCE=200809L -O0 -g \
	    -fprofile-instr-generate -fcoverage-mapping tests/fuzz/fuzz_$$n.c tests/fuzz/replay_main.c \
	    $$s -lm -o $(FUZZ_COV_DIR)/cov_$$n || exit 1; \
	  extra=""; [ "$(FUZZ_COV_SCRATCH)" = 1 ] && [ -d $(FUZZ_DIR)/new/$$n ] && extra=$(FUZZ_DIR)/new/$$n; \
	  LLVM_PROFILE_FILE=$(FUZZ_COV_DIR)/$$n-%p.profraw $(FUZZ_COV_DIR)/cov_$$n -q \
	    $(FUZZ_CORPUS)/$$n $$extra > $(FUZZ_COV_DIR)/$$n.replay.txt 2>&1; \
	  tail -1 $(FUZZ_COV_DIR)/$$n.replay.txt; \
	  $(FUZZ_PROFDATA) merge -o $(FUZZ_COV_DIR)/$$n.profdata $(FUZZ_COV_DIR)/$$n-*.profraw && \
	  rm -f $(FUZZ_COV_DIR)/$$n-*.profraw && \
	  $(FUZZ_LLVM_COV) report $(FUZZ_COV_DIR)/cov_$$n -instr-profile=$(FUZZ_COV_DIR)/$$n.profdata \
	    $$(echo $$s | tr ' ' '\n' | grep -v '^src/') | sed "s/^/$$n: /"; \
	done

-include $(call dep_files,$(FUZZ_OBJ) $(FUZZ_ROBJ) $(FUZZ_GEN))
$(call dep_missing,$(FUZZ_OBJ) $(FUZZ_ROBJ) $(FUZZ_GEN)): hpfc-dep-force
