# hpfc: plain make. Honours CC, CFLAGS, CROSS_COMPILE, and for make install PREFIX,
# DESTDIR, BINDIR, LIBDIR, INCLUDEDIR, PKGCONFIGDIR, INSTALL_SIM.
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
# The GNU installation directories, each settable alone (LIBDIR=/usr/lib/x86_64-linux-gnu).
# DESTDIR stages the tree (a package build) and never enters an installed file.
EXEC_PREFIX  ?= $(PREFIX)
BINDIR       ?= $(EXEC_PREFIX)/bin
LIBDIR       ?= $(EXEC_PREFIX)/lib
INCLUDEDIR   ?= $(PREFIX)/include
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig
INSTALL      ?= install
INSTALL_PROGRAM ?= $(INSTALL) -m 755
INSTALL_DATA    ?= $(INSTALL) -m 644
BUILD    ?= build
CFLAGS   ?= -O2 -g

# The core's warning set is part of its contract: never relax it here.
WARN     := -std=c99 -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wdouble-promotion -Werror
CPPFLAGS_CORE := -Iinclude
# The core never reads errno: without it sqrt compiles to the one instruction it is, not
# to a call kept for a domain error that cannot occur there (docs/timing.md). Before
# CFLAGS, so that a user's -fmath-errno wins.
CORE_FPFLAGS  := -fno-math-errno
CORE_CFLAGS   := $(WARN) $(CORE_FPFLAGS) $(CFLAGS) -fstack-usage -fcallgraph-info=su
# Test and tool code: same warnings, POSIX for the host programs.
HOST_CFLAGS   := $(WARN) $(CFLAGS) -D_POSIX_C_SOURCE=200809L
# Header dependencies: every compile writes the headers it read (system headers aside)
# into a .d file beside its output: x.o -> x.d, and for a program compiled and linked in
# one command from one source, prog -> prog.d. -MP adds an empty rule per header, so a
# header that is removed does not stop the build. The .d files are read at the end of
# this file and of each mk/*.mk; on a first build there are none and nothing needs them.
DEPFLAGS := -MMD -MP
# dep_files LIST: the .d files of LIST's objects (x.o -> x.d) and programs (prog ->
# prog.d) that exist. dep_missing LIST: those of LIST that exist without theirs (built
# by a Makefile that wrote none): they are rebuilt once, or no header change reaches them.
dep_file    = $(if $(filter %.o,$(1)),$(1:.o=.d),$(1).d)
dep_files   = $(wildcard $(foreach t,$(1),$(call dep_file,$(t))))
dep_missing = $(foreach t,$(wildcard $(1)),$(if $(wildcard $(call dep_file,$(t))),,$(t)))
.PHONY: hpfc-dep-force
hpfc-dep-force: ;
# The rule above is this file's first: without this, a plain 'make' would build only it.
.DEFAULT_GOAL := all

# The layers, each depending only on those above it in this list (README, folder map):
#   core      include/ src/   libhpfc.a        nothing
#   port      port/           libhpfc_port.a   the core
#   host      host/           libhpfc_host.a   core, port: scenario, parameter-file and
#                                              CSV readers, JSON output, command line,
#                                              PRNG, the job, metrics, the fault port
#   plants    sim/            libhpfc_sim.a    core, port, host; ODE, SUNDIALS, libccd
#             sim/toy/        libhpfc_toy.a    core, host headers: the ideal plant, no package
#   programs  programs/ tools/ bench/          any of the above
# Each layer's compile sees only its own folder and those below it (-I), so an include
# that points upwards fails to compile.
SRC  := $(wildcard src/*.c)
OBJ  := $(patsubst src/%.c,$(BUILD)/obj/src/%.o,$(SRC))
LIB  := $(BUILD)/libhpfc.a

TEST_SRC  := $(wildcard tests/unit/test_*.c)
TEST_BIN  := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(TEST_SRC))
TSUP_SRC  := $(wildcard tests/support/*.c)
TSUP_OBJ  := $(patsubst tests/support/%.c,$(BUILD)/obj/tests/support/%.o,$(TSUP_SRC))
# Only the pseudoinverse and priority tests link LAPACK: the oracle, never a dependency.
LAPACK_LIBS := -llapack -lblas
# -pthread: the port layer's log writer thread (port/logwriter.c)
TEST_LIBS   := -lcmocka -lm -pthread

# The port layer (sockets, SocketCAN, clocks, the real-time loop): its own library,
# never part of libhpfc.a.
PORT_SRC  := $(wildcard port/*.c)
PORT_OBJ  := $(patsubst port/%.c,$(BUILD)/obj/port/%.o,$(PORT_SRC))
PORT_LIB  := $(BUILD)/libhpfc_port.a
PORT_INC  := -Iport
# nanopb's runtime (Debian's libprotobuf-nanopb.a): the EGM codec (port/egm.c,
# docs/egm.md). Static: only programs that use EGM pull its members in.
NANOPB_LIBS := -lprotobuf-nanopb
PORTT_SRC := $(wildcard tests/port/test_*.c)
PORTT_BIN := $(patsubst tests/port/%.c,$(BUILD)/tests/port_%,$(PORTT_SRC))

# The host layer: what the programs share, for the robot and the simulator alike.
HOST_SRC  := $(wildcard host/*.c)
HOST_OBJ  := $(patsubst host/%.c,$(BUILD)/obj/host/%.o,$(HOST_SRC))
HOST_LIB  := $(BUILD)/libhpfc_host.a
HOST_INC  := $(PORT_INC) -Ihost
# expat: the URDF reader (host/urdf.c, docs/urdf.md); ADMesh: the STL reader (host/shape_file.c)
HOST_LIBS := -lexpat -ladmesh
HOSTT_SRC := $(wildcard tests/host/test_*.c)
HOSTT_BIN := $(patsubst tests/host/%.c,$(BUILD)/tests/host_%,$(HOSTT_SRC))
# Only tests/host/test_urdf_oracle.c runs the KDL oracle: Debian's urdfdom, kdl_parser and
# orocos-kdl read the same URDF files (C++14); like LAPACK, an oracle, never linked into a
# library. Built beside the test, which runs it from there (docs/urdf.md, Tests).
KDL_ORACLE       := $(BUILD)/tests/kdl-oracle
ORACLE_CXXFLAGS  ?= -std=c++14 -O2 -g
ORACLE_WARN      := -Wall -Wextra -Wpedantic -Wshadow -Werror
ORACLE_INC       := -isystem /usr/include/eigen3
ORACLE_LIBS      := -lkdl_parser -lorocos-kdl -lurdfdom_model

# The plants. sim/toy/ (the ideal plant of the closed-loop tests, the WCET tool and the
# bench) is plain C; sim/ links the simulator packages, which only its users link.
TOY_SRC   := $(wildcard sim/toy/*.c)
TOY_OBJ   := $(patsubst sim/toy/%.c,$(BUILD)/obj/sim/toy/%.o,$(TOY_SRC))
TOY_LIB   := $(BUILD)/libhpfc_toy.a
TOY_INC   := -Ihost -Isim/toy
TOYT_SRC  := $(wildcard tests/toy/test_*.c)
TOYT_BIN  := $(patsubst tests/toy/%.c,$(BUILD)/tests/toy_%,$(TOYT_SRC))
SIM_SRC   := $(wildcard sim/*.c)
SIM_OBJ   := $(patsubst sim/%.c,$(BUILD)/obj/sim/%.o,$(SIM_SRC))
SIM_LIB   := $(BUILD)/libhpfc_sim.a
SIM_INC   := $(HOST_INC) -Isim
SIM_LIBS  := -lode -lccd -lsundials_cvode -lsundials_nvecserial -lsundials_sunlinsoldense \
             -lsundials_sunmatrixdense -lm -pthread
SIMT_SRC  := $(wildcard tests/sim/test_*.c)
SIMT_BIN  := $(patsubst tests/sim/%.c,$(BUILD)/tests/sim_%,$(SIMT_SRC))

# The programs. Those of TOOLS_CORE need no simulator package: hpfc-run is the
# controller on a robot and links no plant.
TOOLS_CORE := $(BUILD)/hpfc-replay $(BUILD)/hpfc-toy-demo $(BUILD)/hpfc-run $(BUILD)/hpfc-tune
TOOLS := $(TOOLS_CORE) $(BUILD)/hpfc-sim $(BUILD)/hpfc-plant $(BUILD)/hpfc-ident
# Programs only the shell tests of tests/tools/ run (a hostile second controller).
TEST_HELPERS := $(BUILD)/tests/hpj-peer $(BUILD)/tests/egm-codec

.PHONY: all lib port-lib host-lib test demo compare rt-bench toy-demo install clean help deps deps-sim deps-test check-static tools
# Objects are kept between links (every test binary shares them).
.SECONDARY: $(TSUP_OBJ) $(PORT_OBJ) $(HOST_OBJ) $(TOY_OBJ) $(SIM_OBJ)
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
	@echo "  demo     the whole job (approach, patch, retract) on both plants, E1, a curved part: results/"
	@echo "  compare  all ten commutation variants on E1, both plants: results/compare.md"
	@echo "  rt-bench loop wake-up latency at 1 ms (SCHED_FIFO) beside cyclictest, 60 s each"
	@echo "  toy-demo the ten variants on the ideal toy plant (no simulator needed)"
	@echo "  wcet     hpfc_step timing and callgrind worst case (WCET_BUDGET_NS, WCET_MAX_INSN)"
	@echo "  bench    hpfc against Eigen JacobiSVD implementations, same inputs, same run"
	@echo "  cross-test  core tests for aarch64 under qemu (CROSS_COMPILE=aarch64-linux-gnu-)"
	@echo "  cortex-m7   freestanding core for a Cortex-M7 with FPU, size report"
	@echo "  port-lib $(BUILD)/libhpfc_port.a (sockets, CAN, the real-time loop)"
	@echo "  host-lib $(BUILD)/libhpfc_host.a (scenario and file readers, the programs' shared code)"
	@echo "  install  both libraries, their headers, hpfc.pc and hpfc-port.pc, the programs"
	@echo "           into \$$(DESTDIR)\$$(PREFIX) (INSTALL_SIM=auto|yes|no: the simulator's programs)"
	@echo "  clean    remove $(BUILD)/"
	@echo "variables: CC CFLAGS CROSS_COMPILE BUILD; install: PREFIX DESTDIR BINDIR LIBDIR"
	@echo "           INCLUDEDIR PKGCONFIGDIR INSTALL_SIM"

# ---- core
$(BUILD)/obj/src/%.o: src/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(CORE_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(LIB): $(OBJ)
	@rm -f $@
	$(AR) rcs $@ $^

$(BUILD)/obj/tests/support/%.o: tests/support/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Itests/support $(HOST_CFLAGS) $(DEPFLAGS) -c $< -o $@

# The core's unit tests: the core, its private headers and tests/support, nothing else.
$(BUILD)/tests/test_pinv: LDLIBS_EXTRA := $(LAPACK_LIBS)
$(BUILD)/tests/test_priority: LDLIBS_EXTRA := $(LAPACK_LIBS)
$(BUILD)/tests/%: tests/unit/%.c $(LIB) $(TSUP_OBJ)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Isrc -Itests/support $(HOST_CFLAGS) $(DEPFLAGS) $< $(TSUP_OBJ) $(LIB) $(LDLIBS_EXTRA) $(TEST_LIBS) -o $@

# ---- port
$(BUILD)/obj/port/%.o: port/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(PORT_INC) $(HOST_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(PORT_LIB): $(PORT_OBJ)
	@rm -f $@
	$(AR) rcs $@ $^

port-lib: $(PORT_LIB)

# The EGM messages' nanopb code, generated from proto/egm.proto and proto/egm.options
# and committed (docs/egm.md: the build needs no Python, protoc or generator; make
# test regenerates them into a scratch folder and compares, tests/tools/test_egm.sh).
NANOPB_GEN ?= /usr/bin/nanopb_generator.py
.PHONY: egm-proto
egm-proto:
	cd proto && $(NANOPB_GEN) -q -f egm.options -D $(abspath $(or $(EGM_PB_DIR),port)) egm.proto

# The EGM test counts realloc and free calls (none may come from the codec).
$(BUILD)/tests/port_test_egm: LDLIBS_EXTRA := -Wl,--wrap=realloc -Wl,--wrap=free
$(BUILD)/tests/port_%: tests/port/%.c $(PORT_LIB) $(LIB) $(TSUP_OBJ)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(PORT_INC) -Itests/support $(HOST_CFLAGS) $(DEPFLAGS) $< $(TSUP_OBJ) $(PORT_LIB) $(LIB) $(NANOPB_LIBS) $(LDLIBS_EXTRA) $(TEST_LIBS) -o $@

$(BUILD)/tests/hpj-peer: tests/tools/hpj_peer.c $(PORT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(PORT_INC) $(HOST_CFLAGS) $(DEPFLAGS) $< $(PORT_LIB) -lm -o $@

# The EGM codec on a pipe, for the Python peer's interop checks (tests/tools/test_egm.sh).
$(BUILD)/tests/egm-codec: tests/tools/egm_codec.c $(PORT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(PORT_INC) $(HOST_CFLAGS) $(DEPFLAGS) $< $(PORT_LIB) $(NANOPB_LIBS) -lm -o $@

# ---- host
$(BUILD)/obj/host/%.o: host/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(HOST_INC) $(HOST_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(HOST_LIB): $(HOST_OBJ)
	@rm -f $@
	$(AR) rcs $@ $^

host-lib: $(HOST_LIB)

$(BUILD)/tests/host_%: tests/host/%.c $(HOST_LIB) $(PORT_LIB) $(LIB) $(TSUP_OBJ)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(HOST_INC) -Itests/support $(HOST_CFLAGS) $(DEPFLAGS) $< $(TSUP_OBJ) $(HOST_LIB) $(PORT_LIB) $(LIB) $(HOST_LIBS) $(NANOPB_LIBS) $(TEST_LIBS) -o $@

# The oracle: no hpfc header, no hpfc library. CXX, not CC: make check's sanitizer flags
# ride in CC and never reach it (a C++ oracle need not run under ASan).
$(BUILD)/tests/host_test_urdf_oracle: $(KDL_ORACLE)
$(KDL_ORACLE): tests/host/kdl_oracle.cpp
	@mkdir -p $(dir $@)
	$(CXX) $(ORACLE_CXXFLAGS) $(ORACLE_WARN) $(ORACLE_INC) $(DEPFLAGS) $< $(ORACLE_LIBS) -o $@

# ---- plants
$(BUILD)/obj/sim/toy/%.o: sim/toy/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(TOY_INC) $(HOST_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(TOY_LIB): $(TOY_OBJ)
	@rm -f $@
	$(AR) rcs $@ $^

$(BUILD)/tests/toy_%: tests/toy/%.c $(TOY_LIB) $(LIB) $(TSUP_OBJ)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(TOY_INC) -Itests/support $(HOST_CFLAGS) $(DEPFLAGS) $< $(TSUP_OBJ) $(TOY_LIB) $(LIB) $(TEST_LIBS) -o $@

$(BUILD)/obj/sim/%.o: sim/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(SIM_INC) $(HOST_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(SIM_LIB): $(SIM_OBJ)
	@rm -f $@
	$(AR) rcs $@ $^

# Linked in the order of the layers: an archive's members find what they need after it.
SIM_LINK := $(SIM_LIB) $(HOST_LIB) $(PORT_LIB) $(LIB) $(HOST_LIBS) $(NANOPB_LIBS) $(SIM_LIBS)
$(BUILD)/tests/sim_%: tests/sim/%.c $(SIM_LIB) $(HOST_LIB) $(PORT_LIB) $(LIB) $(TSUP_OBJ)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(SIM_INC) -Itests/support $(HOST_CFLAGS) $(DEPFLAGS) $< $(TSUP_OBJ) $(SIM_LINK) $(TEST_LIBS) -o $@

# ---- programs
HOST_LINK := $(HOST_LIB) $(PORT_LIB) $(LIB) $(HOST_LIBS) $(NANOPB_LIBS) -lm -pthread
$(BUILD)/hpfc-replay $(BUILD)/hpfc-tune $(BUILD)/hpfc-run: $(BUILD)/hpfc-%: programs/hpfc_%.c $(HOST_LIB) $(PORT_LIB) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(HOST_INC) $(HOST_CFLAGS) $(DEPFLAGS) $< $(HOST_LINK) -o $@

$(BUILD)/hpfc-sim $(BUILD)/hpfc-plant $(BUILD)/hpfc-ident: $(BUILD)/hpfc-%: programs/hpfc_%.c $(SIM_LIB) $(HOST_LIB) $(PORT_LIB) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(SIM_INC) $(HOST_CFLAGS) $(DEPFLAGS) $< $(SIM_LINK) -o $@

$(BUILD)/hpfc-toy-demo: programs/hpfc_toy_demo.c $(TOY_LIB) $(HOST_LIB) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(TOY_INC) $(HOST_CFLAGS) $(DEPFLAGS) $< $(TOY_LIB) $(HOST_LIB) $(LIB) $(HOST_LIBS) -lm -o $@

tools: $(TOOLS)

deps:
	@sh tools/deps.sh build

deps-test:
	@sh tools/deps.sh test

test: deps-test
	@$(MAKE) --no-print-directory test-run

.PHONY: test-run
test-run: $(LIB) $(TEST_BIN) $(PORTT_BIN) $(HOSTT_BIN) $(TOYT_BIN) $(SIMT_BIN) $(TOOLS) $(TEST_HELPERS)
	@$(MAKE) --no-print-directory check-static
	@sh tools/run_tests.sh $(BUILD) $(TEST_BIN) $(PORTT_BIN) $(HOSTT_BIN) $(TOYT_BIN) $(SIMT_BIN)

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

# ------------------------------------------------------------------ install
# Installed: libhpfc.a and libhpfc_port.a into LIBDIR; the core's headers into
# INCLUDEDIR/hpfc/ and the port layer's into INCLUDEDIR/hpfc/port/, included as
# <hpfc/port/rtloop.h> (their own "port.h" includes are found beside them, "hpfc/..."
# through the -I of hpfc.pc); hpfc.pc and hpfc-port.pc into PKGCONFIGDIR; the programs
# into BINDIR. tests/tools/test_install.sh builds the README's example from such a tree.
#
# A user of libhpfc_port.a needs every port header. The host layer and the plants are
# the programs' own: neither is installed.
PORT_HDR := $(wildcard port/*.h)
#
# The programs: hpfc-run, hpfc-replay, hpfc-tune and hpfc-toy-demo (the ten variants on
# the toy plant: what shows the controller at work where the simulators are not
# installed) need the libraries only. hpfc-sim, hpfc-plant and hpfc-ident link ODE and
# SUNDIALS: INSTALL_SIM=auto (default) installs them when a program
# using those packages compiles and links here (tools/deps.sh sim installs them),
# else says that it leaves them out; yes builds and installs them or fails; no never.
INSTALL_SIM ?= auto
TOOLS_SIM   := $(filter-out $(TOOLS_CORE),$(TOOLS))
# Probed only when installing: no compiler run for any other target. (\043 is printf's
# "#": make before 4.3 reads a "#" inside $(shell) as a comment, 4.3 keeps a "\#".)
ifneq ($(filter install,$(MAKECMDGOALS)),)
ifeq ($(INSTALL_SIM),auto)
INSTALL_SIM_PROBE := $(shell printf '\043include <ode/ode.h>\n\043include <cvode/cvode.h>\n\043include <ccd/ccd.h>\nint main(void) { return 0; }\n' | \
                       $(CC) -x c - $(SIM_LIBS) -o /dev/null 2>/dev/null && echo yes)
INSTALL_SIM_ON := $(if $(INSTALL_SIM_PROBE),yes)
else ifeq ($(INSTALL_SIM),yes)
INSTALL_SIM_ON := yes
else ifneq ($(INSTALL_SIM),no)
$(error INSTALL_SIM=$(INSTALL_SIM): auto, yes or no)
endif
endif
INSTALL_PROGS := $(TOOLS_CORE) $(if $(INSTALL_SIM_ON),$(TOOLS_SIM))
#
# The .pc files are written at every install, for the PREFIX and directories of that
# install (never DESTDIR); a directory below PREFIX is written as ${prefix}/..., so that
# pkg-config --define-prefix can relocate the tree. The version is hpfc.h's.
HPFC_VERSION = $(shell sed -n 's/^.define HPFC_VERSION_[A-Z]* \([0-9]*\).*/\1/p' include/hpfc/hpfc.h | \
                 paste -sd. -)
pc_dir = $(patsubst $(PREFIX)/%,$${prefix}/%,$(1))
pc_gen = sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@LIBDIR@|$(call pc_dir,$(LIBDIR))|' \
           -e 's|@INCLUDEDIR@|$(call pc_dir,$(INCLUDEDIR))|' -e 's|@VERSION@|$(HPFC_VERSION)|' \
           $(1) > $(2)

install: $(LIB) $(PORT_LIB) $(INSTALL_PROGS)
	$(INSTALL) -d "$(DESTDIR)$(INCLUDEDIR)/hpfc/port" "$(DESTDIR)$(LIBDIR)" \
	  "$(DESTDIR)$(PKGCONFIGDIR)" "$(DESTDIR)$(BINDIR)"
	$(INSTALL_DATA) $(wildcard include/hpfc/*.h) "$(DESTDIR)$(INCLUDEDIR)/hpfc/"
	$(INSTALL_DATA) $(PORT_HDR) "$(DESTDIR)$(INCLUDEDIR)/hpfc/port/"
	$(INSTALL_DATA) $(LIB) $(PORT_LIB) "$(DESTDIR)$(LIBDIR)/"
	@mkdir -p $(BUILD)/pkgconfig
	$(call pc_gen,mk/hpfc.pc.in,$(BUILD)/pkgconfig/hpfc.pc)
	$(call pc_gen,mk/hpfc-port.pc.in,$(BUILD)/pkgconfig/hpfc-port.pc)
	$(INSTALL_DATA) $(BUILD)/pkgconfig/hpfc.pc $(BUILD)/pkgconfig/hpfc-port.pc "$(DESTDIR)$(PKGCONFIGDIR)/"
	$(INSTALL_PROGRAM) $(INSTALL_PROGS) "$(DESTDIR)$(BINDIR)/"
	@$(if $(INSTALL_SIM_ON),:,echo "install: $(notdir $(TOOLS_SIM)) left out (INSTALL_SIM=$(INSTALL_SIM)$(if \
	  $(filter auto,$(INSTALL_SIM)),: no simulator packages; make deps-sim)); INSTALL_SIM=yes installs them" >&2)

clean:
	rm -rf $(BUILD)

# The header dependencies of the objects and programs compiled above (DEPFLAGS).
DEP_TARGETS := $(OBJ) $(TSUP_OBJ) $(PORT_OBJ) $(HOST_OBJ) $(TOY_OBJ) $(SIM_OBJ) \
               $(TEST_BIN) $(PORTT_BIN) $(HOSTT_BIN) $(TOYT_BIN) $(SIMT_BIN) $(TOOLS) \
               $(TEST_HELPERS) $(KDL_ORACLE)
-include $(call dep_files,$(DEP_TARGETS))
$(call dep_missing,$(DEP_TARGETS)): hpfc-dep-force

# Timing and WCET, the Eigen comparison, cross builds (issue 4): docs/timing.md.
-include mk/wcet.mk mk/bench.mk mk/cross.mk
# Robustness (issue 7): sanitizers and memcheck, fuzzing, static analysis; sweeps.
-include mk/check.mk mk/fuzz.mk mk/lint.mk mk/sweep.mk
# Figures quoted in docs/ and the README, measured again (issue 13): docs/figures.md.
-include mk/docs.mk
