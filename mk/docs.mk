# make docs-check (included by the top Makefile): every figure that docs/*.md and
# README.md quote with a check comment is measured again by the command the comment
# gives, and compared with its stated tolerance; a drift fails. Grammar and tolerance
# rule: docs/figures.md. The programs the commands run are built first (the tool lists
# them: tools/docs_check --programs).
#   make docs-check                      every check, DOCS_CHECK_JOBS at once (default nproc)
#   make docs-check DOCS_CHECK_FILES=docs/params.md

DOCS_CHECK       := /usr/bin/python3 tools/docs_check
DOCS_CHECK_JOBS  ?=
DOCS_CHECK_FILES ?=
# Set by docs-check for the sub-make only: empty in every other make run.
DOCS_CHECK_PROGS ?=

.PHONY: docs-check docs-check-run
docs-check: deps-test
	@$(DOCS_CHECK) --self-test
	@$(MAKE) --no-print-directory docs-check-run \
	  DOCS_CHECK_PROGS="$$(BUILD=$(BUILD) $(DOCS_CHECK) --programs $(DOCS_CHECK_FILES))"

docs-check-run: $(DOCS_CHECK_PROGS)
	@BUILD=$(BUILD) $(DOCS_CHECK) $(if $(DOCS_CHECK_JOBS),-j $(DOCS_CHECK_JOBS)) $(DOCS_CHECK_FILES)
