# Cross builds (included by the top Makefile): CROSS_COMPILE builds for another target,
# `make cross-test` runs the core unit tests for aarch64 under qemu, `make cortex-m7`
# builds the core freestanding for a Cortex-M7. docs/timing.md.

# ------------------------------------------------------------------ toolchain stamp
# Objects record the compiler that made them: after `make` then
# `make CROSS_COMPILE=aarch64-linux-gnu-` in the same BUILD, every object is rebuilt
# for the new target instead of an x86 library being archived as an ARM one.
HPFC_TOOLCHAIN := $(CC) $(shell $(CC) -dumpmachine 2>/dev/null)
HPFC_TC_STAMP  := $(BUILD)/.toolchain

.PHONY: hpfc-toolchain-force
hpfc-toolchain-force: ;

$(HPFC_TC_STAMP): hpfc-toolchain-force
	@mkdir -p $(dir $@)
	@echo '$(HPFC_TOOLCHAIN)' | cmp -s - $@ 2>/dev/null || \
	  { echo '$(HPFC_TOOLCHAIN)' > $@.$$$$ && mv -f $@.$$$$ $@; }

$(OBJ) $(TSUP_OBJ) $(PORT_OBJ) $(HOST_OBJ) $(TOY_OBJ) $(SIM_OBJ) \
  $(WCET_HOST_OBJ) $(WCET_CG_OBJ): $(HPFC_TC_STAMP)

# ------------------------------------------------------------------ aarch64 + qemu
CROSS_TEST_TRIPLE := $(if $(CROSS_COMPILE),$(patsubst %-,%,$(CROSS_COMPILE)),aarch64-linux-gnu)
# A BUILD of its own unless one is given, so host and cross objects never meet.
CROSS_TEST_BUILD  := $(if $(filter command line,$(origin BUILD)),$(BUILD),$(BUILD)/$(CROSS_TEST_TRIPLE))
CROSS_QEMU        ?= qemu-$(firstword $(subst -, ,$(CROSS_TEST_TRIPLE)))
CROSS_LD_PREFIX   ?= /usr/$(CROSS_TEST_TRIPLE)
# The core unit tests, less test_pinv (its oracle is LAPACK), and the toy plant's
# closed loop (tests/toy/: the toy plant is plain C, so it runs on the target too).
CROSS_TEST_EXCLUDE := test_pinv
CROSS_TEST_BIN     := $(filter-out $(addprefix $(BUILD)/tests/,$(CROSS_TEST_EXCLUDE)),$(TEST_BIN)) $(TOYT_BIN)

.PHONY: cross-test cross-test-run
cross-test:
	@sh tools/cross/deps.sh $(CROSS_TEST_TRIPLE)
	@$(MAKE) --no-print-directory CROSS_COMPILE=$(CROSS_TEST_TRIPLE)- BUILD=$(CROSS_TEST_BUILD) \
	  $(if $(filter command line,$(origin CC)),,CC=$(CROSS_TEST_TRIPLE)-gcc) cross-test-run

# Run inside the sub-make above (CC, AR and BUILD are the target's there).
cross-test-run: $(LIB) $(if $(PORT_SRC),$(PORT_LIB)) $(CROSS_TEST_BIN)
	@if [ -n "$(PORT_SRC)" ]; then echo "cross-test: port layer built: $(PORT_LIB)"; \
	  else echo "cross-test: no port/*.c yet, no port layer to build"; fi
	@sh tools/cross/run_qemu.sh $(CROSS_QEMU) $(CROSS_LD_PREFIX) $(LIB) $(CROSS_TEST_BIN)

# ------------------------------------------------------------------ Cortex-M7
M7_PREFIX ?= arm-none-eabi-
M7_ARCH   := -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb
M7_CFLAGS ?= -O2 -g -ffunction-sections -fdata-sections
M7_WARN   := $(WARN)
M7_DIR    := $(BUILD)/cortex-m7
M7_OBJ    := $(patsubst src/%.c,$(M7_DIR)/obj/%.o,$(SRC))
M7_LIB    := $(M7_DIR)/libhpfc.a
M7_ELF    := $(M7_DIR)/hpfc-m7.elf
M7_TWIN   := $(M7_DIR)/hpfc-m7-host

.PHONY: cortex-m7 cortex-m7-run
.SECONDARY: $(M7_OBJ)

# Header dependencies: DEPFLAGS of the top Makefile, read at the end of this file.
$(M7_DIR)/obj/%.o: src/%.c
	@mkdir -p $(dir $@)
	$(M7_PREFIX)gcc $(CPPFLAGS_CORE) $(M7_WARN) $(M7_ARCH) -ffreestanding $(CORE_FPFLAGS) $(M7_CFLAGS) \
	  -fstack-usage -fcallgraph-info=su $(DEPFLAGS) -c $< -o $@

$(M7_LIB): $(M7_OBJ)
	@rm -f $@
	$(M7_PREFIX)ar rcs $@ $^

$(M7_DIR)/%.o: tools/cross/%.c
	@mkdir -p $(dir $@)
	$(M7_PREFIX)gcc $(CPPFLAGS_CORE) $(M7_WARN) $(M7_ARCH) -ffreestanding $(M7_CFLAGS) $(DEPFLAGS) -c $< -o $@

# No crt0 and no syscalls: the image's own vector table and reset handler; newlib-nano
# only for memcpy/memset/strcmp and libm.
$(M7_ELF): $(M7_DIR)/m7_startup.o $(M7_DIR)/m7_main.o $(M7_LIB) tools/cross/m7.ld
	$(M7_PREFIX)gcc $(M7_ARCH) -nostartfiles -T tools/cross/m7.ld --specs=nano.specs \
	  -Wl,--gc-sections -Wl,-Map=$(M7_DIR)/hpfc-m7.map $(M7_DIR)/m7_startup.o $(M7_DIR)/m7_main.o \
	  $(M7_LIB) -lm -o $@

# The same program on the host, to compare its output with the emulated Cortex-M7's.
$(M7_TWIN): tools/cross/m7_main.c $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(HOST_CFLAGS) $(DEPFLAGS) -DM7_HOST $< $(LIB) -lm -o $@

cortex-m7:
	@sh tools/cross/deps.sh arm-none-eabi run
	@$(MAKE) --no-print-directory cortex-m7-run

cortex-m7-run: $(M7_LIB) $(M7_ELF) $(M7_TWIN)
	@sh tools/cross/m7_report.sh $(M7_PREFIX) $(M7_LIB) $(M7_DIR)/obj $(M7_ELF) \
	  $(M7_DIR)/hpfc-m7.map $(M7_TWIN)

M7_DEP := $(M7_OBJ) $(M7_DIR)/m7_startup.o $(M7_DIR)/m7_main.o $(M7_TWIN)
-include $(call dep_files,$(M7_DEP))
$(call dep_missing,$(M7_DEP)): hpfc-dep-force
