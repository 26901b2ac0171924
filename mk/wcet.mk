# make wcet (included by the top Makefile): timing and worst-case instruction count of
# hpfc_step over a recorded run and adversarial states, stack bound and struct sizes.
# Bounds are variables: make wcet WCET_BUDGET_NS=2000 WCET_MAX_INSN=30000. docs/timing.md.

WCET_BUDGET_NS ?= 2000
WCET_MAX_INSN  ?= 30000
WCET_MAX_RATIO ?= 2.0
WCET_CALLS     ?= 1000000
# periods of the recorded E1 run (50 s at Ts = 20 ms)
WCET_STEPS     ?= 2500

WCET_DIR    := $(BUILD)/wcet
WCET_BIN    := $(WCET_DIR)/hpfc-wcet
WCET_CG_BIN := $(WCET_DIR)/hpfc-wcet-cg
WCET_STATES := $(WCET_DIR)/e1_run.states
# The states it times are the toy plant's (sim/toy/timing_states.c, shared with the bench).
WCET_HOST_OBJ := $(WCET_DIR)/obj/wcet.o $(WCET_DIR)/obj/timing_states.o $(WCET_DIR)/obj/toy_plant.o

# The callgrind binary compiles the core again with fixed flags, so the instruction
# counts do not follow CFLAGS; valgrind 3.19 cannot decode AVX-512, hence no AVX-512
# even when CFLAGS says -march=native. -z now: the dynamic linker's lazy binding would
# otherwise be counted inside the first hpfc_step.
WCET_X86 := $(filter x86_64 i386 i486 i586 i686,$(shell uname -m))
WCET_CG_CFLAGS ?= -O2 -g $(if $(WCET_X86),-mno-avx512f)
WCET_CG_OBJ := $(patsubst src/%.c,$(WCET_DIR)/cg/src/%.o,$(SRC)) \
               $(patsubst $(WCET_DIR)/obj/%,$(WCET_DIR)/cg/%,$(WCET_HOST_OBJ))

.PHONY: wcet
.SECONDARY: $(WCET_HOST_OBJ) $(WCET_CG_OBJ)

# Header dependencies: DEPFLAGS of the top Makefile, read at the end of this file.
$(WCET_DIR)/obj/%.o: sim/toy/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(TOY_INC) $(HOST_CFLAGS) $(DEPFLAGS) -c $< -o $@

# -Isrc: hpfc-wcet times the private stages of hpfc_step (src/priority.h) alone.
$(WCET_DIR)/obj/%.o: tools/wcet/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Isrc $(TOY_INC) $(HOST_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(WCET_BIN): $(WCET_HOST_OBJ) $(LIB)
	$(CC) $(HOST_CFLAGS) $(WCET_HOST_OBJ) $(LIB) -lm -o $@

$(WCET_DIR)/cg/src/%.o: src/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(WARN) $(CORE_FPFLAGS) $(WCET_CG_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(WCET_DIR)/cg/%.o: sim/toy/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(TOY_INC) $(WARN) $(WCET_CG_CFLAGS) -D_POSIX_C_SOURCE=200809L $(DEPFLAGS) -c $< -o $@

$(WCET_DIR)/cg/%.o: tools/wcet/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Isrc $(TOY_INC) $(WARN) $(WCET_CG_CFLAGS) -D_POSIX_C_SOURCE=200809L $(DEPFLAGS) -c $< -o $@

$(WCET_CG_BIN): $(WCET_CG_OBJ)
	$(CC) $(WCET_CG_CFLAGS) $(WCET_CG_OBJ) -lm -Wl,-z,now -o $@

# The recorded run's inputs, replayed by every timing and by the Eigen bench.
$(WCET_STATES): $(WCET_BIN)
	$(WCET_BIN) record $@ $(WCET_STEPS)

wcet: $(LIB) $(WCET_BIN) $(WCET_CG_BIN) $(WCET_STATES)
	@CC="$(CC)" sh tools/wcet/run_wcet.sh $(WCET_BIN) $(WCET_CG_BIN) $(WCET_STATES) \
	  $(BUILD)/obj/src $(WCET_DIR) $(WCET_CALLS) $(WCET_BUDGET_NS) $(WCET_MAX_INSN) \
	  $(WCET_MAX_RATIO) $(STACK_BOUND)

-include $(call dep_files,$(WCET_HOST_OBJ) $(WCET_CG_OBJ))
$(call dep_missing,$(WCET_HOST_OBJ) $(WCET_CG_OBJ)): hpfc-dep-force
