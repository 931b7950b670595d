# bambi_fw — build, test and run targets. `make help` lists them.
SHELL := /bin/bash
PY_BOOT ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
# Debian packages the tests need: the cross toolchain and emulator (cross-check),
# clang + its runtime (libFuzzer, sanitizers), valgrind (instruction counts).
APT_PACKAGES := gcc clang libclang-rt-14-dev gcc-arm-none-eabi libnewlib-arm-none-eabi \
                qemu-system-arm valgrind g++ git rsync libxml2-utils ccache bc \
                libstdc++-arm-none-eabi-newlib
CFLAGS_STRICT := -std=c99 -O2 -Wall -Wextra -Wdouble-promotion -Wconversion -Wfloat-conversion \
                 -Wfloat-equal -Wbad-function-cast -Wcast-align -Wnested-externs \
                 -Wshadow -Wstrict-prototypes -Werror -ffp-contract=off -fno-math-errno

.PHONY: help deps-apt venv install gen check-native demo test test-fast clean cross-check bench \
        fuzz fuzz-smoke campaign robustness conformance mutate px4-sitl px4-sitl-if-available px4-demo \
        px4-fmu px4-fmu-if-available

help:
	@echo "make demo          main job: the Bambi mission over MAVLink on the sample field (out/mission/)"
	@echo "make test          install everything needed (apt + venv) and run the test suite"
	@echo "make cross-check   module on emulated Cortex-M4F/M7 vs host, 100k vectors (build/cross/summary.json)"
	@echo "make bench         latency benchmarks: table on stdout, build/bench/bench.{json,png} (QUICK=1: ~1 min)"
	@echo "make fuzz          libFuzzer campaign over the C MAVLink path, ASan+UBSan (FUZZ_SECONDS=600)"
	@echo "make fuzz-smoke    CI smoke: planted-bug self-test, then 60 s campaign + differential"
	@echo "make campaign      full space, envelope-physics + 2 fixed envelopes, 10,000 encounters x 4 profiles each, 2-worker Dask LocalCluster (build/campaign/)"
	@echo "make robustness    full fault-injection suites: kill -9 of the companion in every state, 100 stateful"
	@echo "                   protocol sequences, 20 kill -9 rounds of a campaign (make test runs them at smoke size)"
	@echo "make mutate        mutation testing, C and Python, report per module (build/mutation/; hours on 2 cores)"
	@echo "make conformance   SITL scenarios on every backend (PX4 SITL too when built), README table"
	@echo "make px4-sitl      patched PX4 SITL (SIH): sources from shared/px4, PX4_SRC_DIR or PX4_GIT; prints the build time"
	@echo "make px4-fmu       px4_fmu-v6x + px4_fmu-v4, patched and unpatched: size deltas, stack, firmware objects in qemu (100k), CPU"
	@echo "make px4-demo      mission on PX4 vs bambi-fw sitl, house approach, ULog bit-exact check, MAVSDK (out/px4/)"
	@echo "make test-fast     run pytest in the existing venv"
	@echo "make check-native  compile native/ alone, freestanding, gcc and clang, -Werror"
	@echo "make gen           regenerate the mavgen bindings from mavlink_defs/bambi.xml"
	@echo "make clean         remove build products"

deps-apt:
	@missing=""; for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  if [ "$$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $$missing; \
	fi

$(VENV)/bin/activate:
	$(PY_BOOT) -m venv $(VENV)
	$(PIP) install -q --upgrade pip setuptools wheel

venv: $(VENV)/bin/activate

install: venv
	$(PIP) install -q cffi pymavlink lxml
	$(PIP) install -q --no-build-isolation -e ".[dev]"

gen: venv
	$(PY) bambi_fw/mavlink/_codegen.py --force

check-native: gen
	@for cc in gcc clang; do \
	  for f in native/src/*.c; do \
	    $$cc $(CFLAGS_STRICT) -ffreestanding -Inative/include -isystem native/generated -c $$f -o /tmp/bf_check_$$cc.o || exit 1; \
	    undef=$$(nm -u /tmp/bf_check_$$cc.o | awk '{print $$2}' | grep -v '^bf_' | grep -v -E '^(memcpy|memset|sqrtf)$$' || true); \
	    if [ -n "$$undef" ]; then echo "$$f ($$cc) uses external symbols: $$undef"; exit 1; fi; \
	  done; \
	  echo "native/ clean with $$cc (freestanding, -Werror)"; \
	done
	@# the Cortex-M compiler sees the scalar paths (no SSE2) and uint32_t as unsigned long, as in PX4's NuttX build
	@for f in native/src/*.c; do \
	  arm-none-eabi-gcc $(CFLAGS_STRICT) -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -ffreestanding \
	    -Inative/include -isystem native/generated -c $$f -o /tmp/bf_check_arm.o || exit 1; \
	done; echo "native/ clean with arm-none-eabi-gcc (freestanding, -Werror)"

# ~5 min on 2 cores: the avoidance table, the two simulator scenarios (~15 s), then the whole
# mission over MAVLink (SITL + companion + scripted ground station at 4x, report in out/mission/)
demo: install
	$(VENV)/bin/bambi-fw demo
	$(VENV)/bin/bambi-fw sim --scenario tracking --out out/sim/tracking
	$(VENV)/bin/bambi-fw sim --scenario avoidance --out out/sim/avoidance
	$(VENV)/bin/bambi-fw mission --out out/mission

cross-check: deps-apt install
	$(VENV)/bin/bambi-fw cross-check --target all --vectors 100000

bench: install
	$(VENV)/bin/bambi-fw bench --json build/bench/bench.json $(if $(QUICK),--quick)

# encounter campaigns (all four profiles on the same encounters): the full space (version 5),
# the declared physics envelope, and the two fixed envelopes of version 4; each resumes if its
# directory exists (CAMPAIGN_N, CAMPAIGN_SEED, PHYSICS_SEED, ENVELOPE_SEED, BENEWAKE_SEED)
CAMPAIGN_N ?= 10000
CAMPAIGN_SEED ?= 2026
PHYSICS_SEED ?= 2029
ENVELOPE_SEED ?= 2027
BENEWAKE_SEED ?= 2028
campaign: install
	$(VENV)/bin/bambi-fw campaign --scenario encounter --n $(CAMPAIGN_N) --seed $(CAMPAIGN_SEED) \
	  --scaling 400 --out build/campaign/encounter
	$(VENV)/bin/bambi-fw campaign --scenario encounter --n $(CAMPAIGN_N) --seed $(PHYSICS_SEED) \
	  --space envelope-physics --out build/campaign/envelope-physics
	$(VENV)/bin/bambi-fw campaign --scenario encounter --n $(CAMPAIGN_N) --seed $(ENVELOPE_SEED) \
	  --space envelope --out build/campaign/envelope
	$(VENV)/bin/bambi-fw campaign --scenario encounter --n $(CAMPAIGN_N) --seed $(BENEWAKE_SEED) \
	  --space envelope-benewake --out build/campaign/envelope-benewake

FUZZ_SECONDS ?= 600
fuzz: deps-apt install
	$(VENV)/bin/bambi-fw fuzz --seconds $(FUZZ_SECONDS) --differential 20000 --source-coverage

# CI smoke (part of `make test`): the pipeline must catch a planted bug, then a 60 s
# campaign (>= 100,000 executions here) and 2,000 differential streams must find nothing.
fuzz-smoke: deps-apt install
	$(VENV)/bin/bambi-fw fuzz --self-test --seconds 30 --artifacts build/fuzz/smoke
	$(VENV)/bin/bambi-fw fuzz --seconds 60 --differential 2000 --artifacts build/fuzz/smoke

# companion supervision and campaign crash safety at full size (~20 min on 2 cores)
robustness: install
	BAMBI_KILL_ALL=1 BAMBI_STATEFUL_EXAMPLES=100 BAMBI_STATEFUL_STEPS=20 BAMBI_CAMPAIGN_KILL_ROUNDS=20 \
	  $(VENV)/bin/pytest -q -s tests/integration/test_companion_supervision.py tests/integration/test_companion_kill.py \
	  tests/property/test_companion_protocol_stateful.py tests/integration/test_campaign_crash_safety.py

# mutation testing (tests/mutation/): the C operator set over native/src and mutmut over the
# Python packages, each on a copy of the tree; report per module in build/mutation/
# (c.md, python.md, summary.json). `make test` runs the fixed smoke set instead.
MUTATE_ARGS ?=
mutate: install
	nice -n 10 $(VENV)/bin/python -m tests.mutation.run $(MUTATE_ARGS)

# the conformance scenarios on every backend found (PX4 SITL when built: `make px4-sitl` or
# BAMBI_PX4_BINARY), then the README's table from build/conformance/<backend>.json
conformance: install
	$(VENV)/bin/pytest -q tests/conformance -p no:randomly
	$(VENV)/bin/python -m tests.conformance.table --readme README.md

# Real PX4 in the loop (bambi_fw/px4/): the module as a PX4 patch series (native/px4/patches)
# on the pinned PX4 tree, built into px4_sitl_bambi; tree and venv under build/px4/, ccache in
# ~/.cache/bambi_fw/px4-ccache (PX4_CCACHE_DIR), so a fresh clone on the same machine builds warm.
px4-sitl: deps-apt install
	$(VENV)/bin/bambi-fw px4 build

# `make test`: build PX4 when its sources can be had (the PX4 tests then must run), else the
# PX4 tests skip and say how to get the sources
px4-sitl-if-available: deps-apt install
	@if $(PY) -c "import sys; from bambi_fw.px4 import sources_available; sys.exit(0 if sources_available() else 1)"; then \
	  $(VENV)/bin/bambi-fw px4 build && touch build/px4/.required; \
	else echo "PX4 sources not available: PX4 tests will skip (see README, 'Real PX4 in the loop')"; rm -f build/px4/.required; fi

# The patch in flight-controller firmware (bambi_fw/px4/fmu.py): needs px4-nuttx-src.tar.gz (NuttX)
# besides the SITL sources; the unpatched trees are for the size deltas (build/px4/fmu/summary.md)
px4-fmu: deps-apt install
	$(VENV)/bin/bambi-fw px4 fmu --vectors 100000

# `make test`: the patched fmu-v6x only (CI time), then tests/integration/test_px4_fmu.py must run
px4-fmu-if-available: deps-apt install
	@if $(PY) -c "import sys; from bambi_fw.px4.build import fmu_sources_available; sys.exit(0 if fmu_sources_available() else 1)"; then \
	  $(VENV)/bin/bambi-fw px4 build --board fmu-v6x && touch build/px4/.fmu-required; \
	else echo "PX4 NuttX sources not available: firmware tests will skip (see README, 'PX4 flight-controller firmware')"; rm -f build/px4/.fmu-required; fi

px4-demo: px4-sitl
	$(VENV)/bin/bambi-fw px4 demo --out out/px4

test-fast:
	$(VENV)/bin/pytest -q

test: deps-apt install check-native fuzz-smoke px4-sitl-if-available px4-fmu-if-available
	BAMBI_PX4_REQUIRED=$$(test -f build/px4/.required && echo 1 || echo 0) \
	BAMBI_PX4_FMU_REQUIRED=$$(test -f build/px4/.fmu-required && echo 1 || echo 0) $(VENV)/bin/pytest -q

clean:
	rm -rf build dist *.egg-info bambi_fw/_native*.so bambi_fw/_native.c native/generated bambi_fw/mavlink/generated
