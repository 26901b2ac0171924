# hpfc: plain make. Honours CC, CFLAGS, CROSS_COMPILE, PREFIX, DESTDIR.
# `make help` lists the targets. Local overrides go in config.mak (not committed).
-include config.mak

CROSS_COMPILE ?=
CC       ?= cc
ifeq ($(origin CC),default)
CC       := $(CROSS_COMPILE)gcc
endif
AR       := $(CROSS_COMPILE)ar
NM       := $(CROSS_COMPILE)nm
PREFIX   ?= /usr/local
DESTDIR  ?=
BUILD    ?= build
CFLAGS   ?= -O2 -g

# The core's warning set is part of its contract: never relax it here.
WARN     := -std=c99 -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wdouble-promotion -Werror
CPPFLAGS_CORE := -Iinclude
CORE_CFLAGS   := $(WARN) $(CFLAGS) -fstack-usage -fcallgraph-info=su
# Test and tool code: same warnings, POSIX for the host programs.
HOST_CFLAGS   := $(WARN) $(CFLAGS) -D_POSIX_C_SOURCE=200809L

SRC  := $(wildcard src/*.c)
OBJ  := $(patsubst src/%.c,$(BUILD)/obj/src/%.o,$(SRC))
LIB  := $(BUILD)/libhpfc.a

TEST_SRC  := $(wildcard tests/unit/test_*.c)
TEST_BIN  := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(TEST_SRC))
TSUP_SRC  := $(wildcard tests/support/*.c)
TSUP_OBJ  := $(patsubst tests/support/%.c,$(BUILD)/obj/tests/support/%.o,$(TSUP_SRC))
SIMC_SRC  := $(wildcard sim/common/*.c)
SIMC_OBJ  := $(patsubst sim/common/%.c,$(BUILD)/obj/sim/common/%.o,$(SIMC_SRC))
# Only the pseudoinverse test links LAPACK: it is the oracle, never a dependency.
LAPACK_LIBS := -llapack -lblas
# -pthread: the port layer's log writer thread (port/logwriter.c)
TEST_LIBS   := -lcmocka -lm -pthread

# Simulated plants (ODE, SUNDIALS CVODE + libccd): only sim binaries and sim tests
# link them; the core never does.
SIMP_SRC  := $(wildcard sim/plants/*.c)
SIMP_OBJ  := $(patsubst sim/plants/%.c,$(BUILD)/obj/sim/plants/%.o,$(SIMP_SRC))
SIMA_SRC  := $(wildcard sim/app/*.c)
SIMA_OBJ  := $(patsubst sim/app/%.c,$(BUILD)/obj/sim/app/%.o,$(SIMA_SRC))
SIM_LIBS  := -lode -lccd -lsundials_cvode -lsundials_nvecserial -lsundials_sunlinsoldense \
             -lsundials_sunmatrixdense -lm -pthread
SIMT_SRC  := $(wildcard tests/sim/test_*.c)
SIMT_BIN  := $(patsubst tests/sim/%.c,$(BUILD)/tests/sim_%,$(SIMT_SRC))

# The port layer (sockets, SocketCAN, clocks, the real-time loop): its own library,
# never part of libhpfc.a.
PORT_SRC  := $(wildcard port/*.c)
PORT_OBJ  := $(patsubst port/%.c,$(BUILD)/obj/port/%.o,$(PORT_SRC))
PORT_LIB  := $(BUILD)/libhpfc_port.a
PORTT_SRC := $(wildcard tests/port/test_*.c)
PORTT_BIN := $(patsubst tests/port/%.c,$(BUILD)/tests/port_%,$(PORTT_SRC))

# The host layer of tools/replay is shared by hpfc-replay and the programs of sim/: the
# parameter-file and CSV readers, and the JSON writer and output check (output.h).
PFILE_OBJ := $(BUILD)/obj/tools/replay/params_file.o $(BUILD)/obj/tools/replay/csv.o \
             $(BUILD)/obj/tools/replay/output.o
SIMA_EXTRA := $(PFILE_OBJ)

# Host tools that need only the library; hpfc-sim also needs the simulator packages.
TOOLS_CORE := $(BUILD)/hpfc-replay $(BUILD)/hpfc-toy-demo
TOOLS := $(TOOLS_CORE) $(BUILD)/hpfc-sim $(BUILD)/hpfc-plant $(BUILD)/hpfc-run $(BUILD)/hpfc-ident $(BUILD)/hpfc-tune
# Programs only the shell tests of tests/tools/ run (a hostile second controller).
TEST_HELPERS := $(BUILD)/tests/hpj-peer

.PHONY: all lib port-lib test demo compare rt-bench toy-demo install clean help deps deps-sim deps-test check-static tools
# Support objects are shared by every test binary: keep them between links.
.SECONDARY: $(TSUP_OBJ) $(SIMC_OBJ) $(SIMP_OBJ) $(SIMA_OBJ) $(PFILE_OBJ) $(PORT_OBJ)
all: lib $(TOOLS_CORE)

lib: $(LIB)

help:
	@echo "hpfc targets:"
	@echo "  all      library and host tools (default)"
	@echo "  lib      $(LIB) from src/ alone"
	@echo "  test     install test deps if root, build and run every test, static checks"
	@echo "  check    every test again under ASan+UBSan, core tests under valgrind memcheck"
	@echo "  lint     cppcheck and clang-tidy on the core and the port (docs/static-analysis.md)"
	@echo "  fuzz     each parser's libFuzzer harness for FUZZ_SECONDS (docs/fuzzing.md)"
	@echo "  sweep    a parameter sweep: SPEC=tools/sweep/examples/variants.spec (docs/sweep.md)"
	@echo "  demo     the whole job (approach, patch, retract) on both plants, and E1: results/"
	@echo "  compare  all ten commutation variants on E1, both plants: results/compare.md"
	@echo "  rt-bench loop wake-up latency at 1 ms (SCHED_FIFO) beside cyclictest, 60 s each"
	@echo "  toy-demo the ten variants on the ideal toy plant (no simulator needed)"
	@echo "  wcet     hpfc_step timing and callgrind worst case (WCET_BUDGET_NS, WCET_MAX_INSN)"
	@echo "  bench    hpfc against Eigen JacobiSVD implementations, same inputs, same run"
	@echo "  cross-test  core tests for aarch64 under qemu (CROSS_COMPILE=aarch64-linux-gnu-)"
	@echo "  cortex-m7   freestanding core for a Cortex-M7 with FPU, size report"
	@echo "  port-lib $(BUILD)/libhpfc_port.a (sockets, CAN, the real-time loop)"
	@echo "  install  headers and library into \$$(DESTDIR)\$$(PREFIX)"
	@echo "  clean    remove $(BUILD)/"
	@echo "variables: CC CFLAGS CROSS_COMPILE PREFIX DESTDIR BUILD"

$(BUILD)/obj/src/%.o: src/%.c $(wildcard include/hpfc/*.h src/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(CORE_CFLAGS) -c $< -o $@

$(LIB): $(OBJ)
	@rm -f $@
	$(AR) rcs $@ $^

$(BUILD)/obj/tests/support/%.o: tests/support/%.c $(wildcard include/hpfc/*.h tests/support/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Itests/support $(HOST_CFLAGS) -c $< -o $@

$(BUILD)/obj/sim/common/%.o: sim/common/%.c $(wildcard include/hpfc/*.h sim/common/*.h port/prng.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Isim/common -Iport $(HOST_CFLAGS) -c $< -o $@

$(BUILD)/obj/sim/plants/%.o: sim/plants/%.c $(wildcard include/hpfc/*.h sim/common/*.h sim/plants/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Isim/common -Isim/plants $(HOST_CFLAGS) -c $< -o $@

$(BUILD)/obj/sim/app/%.o: sim/app/%.c $(wildcard include/hpfc/*.h sim/common/*.h sim/app/*.h tools/replay/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Isim/common -Isim/app -Itools/replay -Iport $(HOST_CFLAGS) -c $< -o $@

$(BUILD)/tests/sim_%: tests/sim/%.c $(LIB) $(PORT_LIB) $(TSUP_OBJ) $(SIMC_OBJ) $(SIMP_OBJ) $(SIMA_OBJ) $(PFILE_OBJ) $(wildcard tests/support/*.h sim/common/*.h sim/app/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Itests/support -Isim/common -Isim/plants -Isim/app -Itools/replay -Iport $(HOST_CFLAGS) $< $(TSUP_OBJ) $(SIMC_OBJ) $(SIMP_OBJ) $(SIMA_OBJ) $(SIMA_EXTRA) $(PORT_LIB) $(LIB) $(SIM_LIBS) $(TEST_LIBS) -o $@

$(BUILD)/obj/port/%.o: port/%.c $(wildcard include/hpfc/*.h port/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Iport $(HOST_CFLAGS) -c $< -o $@

$(PORT_LIB): $(PORT_OBJ)
	@rm -f $@
	$(AR) rcs $@ $^

port-lib: $(PORT_LIB)

$(BUILD)/tests/port_%: tests/port/%.c $(PORT_LIB) $(LIB) $(TSUP_OBJ) $(wildcard tests/support/*.h port/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Iport -Itests/support $(HOST_CFLAGS) $< $(TSUP_OBJ) $(PORT_LIB) $(LIB) $(TEST_LIBS) -o $@

$(BUILD)/tests/hpj-peer: tests/tools/hpj_peer.c $(PORT_LIB) $(wildcard port/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Iport $(HOST_CFLAGS) $< $(PORT_LIB) -lm -o $@

$(BUILD)/tests/test_pinv: LDLIBS_EXTRA := $(LAPACK_LIBS)
# The replay tool's parsers are host code outside the library; $(LIB) again after them.
$(BUILD)/tests/test_replay_io: LDLIBS_EXTRA := tools/replay/csv.c tools/replay/params_file.c \
                                tools/replay/output.c $(LIB) -lm
$(BUILD)/tests/test_replay_io: CPPFLAGS_CORE += -Itools/replay
$(BUILD)/tests/test_replay_io: $(wildcard tools/replay/*.c tools/replay/*.h)
$(BUILD)/tests/%: tests/unit/%.c $(LIB) $(TSUP_OBJ) $(SIMC_OBJ) $(wildcard tests/support/*.h sim/common/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Itests/support -Isim/common $(HOST_CFLAGS) $< $(TSUP_OBJ) $(SIMC_OBJ) $(LIB) $(LDLIBS_EXTRA) $(TEST_LIBS) -o $@

$(BUILD)/hpfc-replay: tools/replay/replay.c $(wildcard tools/replay/*.c tools/replay/*.h) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Itools/replay $(HOST_CFLAGS) $(filter %.c,$^) $(LIB) -lm -o $@

$(BUILD)/obj/tools/replay/%.o: tools/replay/%.c $(wildcard include/hpfc/*.h tools/replay/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Itools/replay $(HOST_CFLAGS) -c $< -o $@

# Programs of sim/: hpfc-sim (the sim loop), later hpfc-plant and hpfc-run.
$(BUILD)/hpfc-%: sim/hpfc_%.c $(SIMA_OBJ) $(SIMP_OBJ) $(SIMC_OBJ) $(PFILE_OBJ) $(PORT_LIB) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Isim/common -Isim/app -Itools/replay -Iport $(HOST_CFLAGS) $< $(SIMA_OBJ) $(SIMP_OBJ) $(SIMC_OBJ) $(PFILE_OBJ) $(PORT_LIB) $(LIB) $(SIM_LIBS) -o $@

$(BUILD)/hpfc-toy-demo: sim/toy_demo.c $(SIMC_OBJ) $(BUILD)/obj/tools/replay/output.o $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Isim/common -Itools/replay $(HOST_CFLAGS) $< $(SIMC_OBJ) \
	  $(BUILD)/obj/tools/replay/output.o $(LIB) -lm -o $@

tools: $(TOOLS)

deps:
	@sh tools/deps.sh build

deps-test:
	@sh tools/deps.sh test

test: deps-test
	@$(MAKE) --no-print-directory test-run

.PHONY: test-run
test-run: $(LIB) $(TEST_BIN) $(SIMT_BIN) $(PORTT_BIN) $(TOOLS) $(TEST_HELPERS)
	@$(MAKE) --no-print-directory check-static
	@sh tools/run_tests.sh $(BUILD) $(TEST_BIN) $(PORTT_BIN) $(SIMT_BIN)

# The core must never allocate or do I/O, and hpfc_step's stack must stay bounded.
STACK_BOUND ?= 8192
check-static: $(LIB)
	@sh tools/check_static.sh $(NM) $(LIB) $(BUILD)/obj/src $(STACK_BOUND)

demo: deps-sim
	@$(MAKE) --no-print-directory $(BUILD)/hpfc-sim
	@sh tools/demo.sh $(BUILD) results

compare: deps-sim
	@$(MAKE) --no-print-directory $(BUILD)/hpfc-sim
	@sh tools/compare.sh $(BUILD) results/compare.md

# Loop latency at 1 ms beside cyclictest (benchmark, not test): RT_BENCH_SECONDS=60
RT_BENCH_SECONDS ?= 60
rt-bench: deps-sim
	@$(MAKE) --no-print-directory $(BUILD)/hpfc-plant $(BUILD)/hpfc-run
	@sh tools/rt_bench.sh $(BUILD) $(RT_BENCH_SECONDS)

toy-demo: deps
	@$(MAKE) --no-print-directory $(BUILD)/hpfc-toy-demo
	$(BUILD)/hpfc-toy-demo

deps-sim:
	@sh tools/deps.sh sim

install: $(LIB)
	install -d $(DESTDIR)$(PREFIX)/include/hpfc $(DESTDIR)$(PREFIX)/lib
	install -m 644 include/hpfc/*.h $(DESTDIR)$(PREFIX)/include/hpfc/
	install -m 644 $(LIB) $(DESTDIR)$(PREFIX)/lib/

clean:
	rm -rf $(BUILD)

# Timing and WCET, the Eigen comparison, cross builds (issue 4): docs/timing.md.
-include mk/wcet.mk mk/bench.mk mk/cross.mk
# Robustness (issue 7): sanitizers and memcheck, fuzzing, static analysis; sweeps.
-include mk/check.mk mk/fuzz.mk mk/lint.mk mk/sweep.mk
# Figures quoted in docs/ and the README, measured again (issue 13): docs/figures.md.
-include mk/docs.mk
