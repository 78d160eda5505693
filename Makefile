# brickfit: the two commands of the README.
#   make demo   set everything up, then run the main job (writes into out/demo)
#   make test   set everything up, then run the C++ tests (ctest) and the Python tests (pytest)
# Each step is skipped when its inputs have not changed, so a second run is quick.

SHELL    := /bin/bash
PYTHON   ?= python3
VENV     ?= .venv
PY       := $(VENV)/bin/python
JOBS     ?= 2
OUT      ?= out/demo
CORE_SRC := $(shell find cpp -name '*.cpp' -o -name '*.hpp' -o -name CMakeLists.txt -o -name '*.cmake') CMakeLists.txt
PY_BIND  := $(wildcard python/bindings/*.cpp python/bindings/*.hpp)

.PHONY: all demo sample trial test test-cpp test-python test-sanitize leak-check fuzz fuzz-smoke bench bench-cpp bench-python bench-visp stubs system venv install clean

all: install

system:
	@bash scripts/install_system_deps.sh

# The virtual environment with the build requirements (pyproject.toml's [build-system]); the
# run-time and test packages come with brickfit itself (.[test]). The lists live in pyproject.toml only.
REQS = $(PY) scripts/requirements.py
$(VENV)/.deps: pyproject.toml | system
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	reqs=$$($(REQS) build) && eval $(PY) -m pip install -q $$reqs
	touch $@
venv: system $(VENV)/.deps

# brickfit itself, editable: the Python files are used in place; the C++ module is rebuilt
# incrementally (scikit-build-core's build-dir is kept under build/) when a source changes.
$(VENV)/.installed: $(VENV)/.deps $(CORE_SRC) $(PY_BIND) pyproject.toml
	CMAKE_BUILD_PARALLEL_LEVEL=$(JOBS) $(PY) -m pip install -q --no-build-isolation -e ".[test,plots,rerun]"
	touch $@
install: venv $(VENV)/.installed

# The main job: one grasp trial of the improved (nonstop) strategy with its pictures and a
# video from the robot's camera (out/demo/trial), the tracking demo (out/demo/tracking), a
# stockpile tracked as the camera drives past (out/demo/stockpile), and one pick of a red
# brick out of a stockpile, on video (out/demo/stockpile_trial).
demo: install
	$(VENV)/bin/brickfit trials --n 1 --strategy nonstop --seed 2 --video --out $(OUT)/trial
	$(VENV)/bin/brickfit demo --out $(OUT)/tracking
	$(VENV)/bin/brickfit stockpile --duration 3 --out $(OUT)/stockpile
	$(VENV)/bin/brickfit trials --n 1 --scene stockpile --target red --seed 3 --video --out $(OUT)/stockpile_trial

# The package's sample recording (a ROS 2 MCAP bag rendered from the simulator, about 2 s) and
# `brickfit track` over it: the README's recordings example.
sample: install
	rm -rf out/sample out/track
	$(VENV)/bin/brickfit sample --out out/sample
	$(VENV)/bin/brickfit track out/sample --out out/track

trial: install
	$(VENV)/bin/brickfit trials --n 1 --strategy nonstop --seed 2 --video --out out/trial

# The C++ core and its GoogleTest tests, in their own build tree.
build/core/.configured: CMakeLists.txt cpp/CMakeLists.txt cpp/tests/CMakeLists.txt | system
	cmake -S . -B build/core -G Ninja -DCMAKE_BUILD_TYPE=Release -DBRICKFIT_BUILD_TESTS=ON
	touch $@
test-cpp: system build/core/.configured
	cmake --build build/core -j $(JOBS)
	ctest --test-dir build/core --output-on-failure --no-tests=error -j $(JOBS)

# The C++ core, its tests and the Python module built with AddressSanitizer +
# UndefinedBehaviorSanitizer (and LeakSanitizer, ASan's default on Linux, for the C++ tests):
# any report fails the run. Then the Python tests that exercise the binding, against that
# module (scripts/pytest_sanitized.py), with the ASan runtime and libstdc++ preloaded into the
# uninstrumented interpreter (libstdc++ too, or ASan cannot intercept C++ throws), leaks off
# there (CPython keeps its own allocations to the end by design).
SAN_PRELOAD = $(shell gcc -print-file-name=libasan.so) $(shell gcc -print-file-name=libstdc++.so)
SAN_TESTS   = tests/test_api.py tests/test_bad_inputs.py tests/test_pipeline_steps.py tests/test_moving_camera.py tests/test_ground_truth.py \
              tests/test_threads.py tests/test_multi_tracker.py
build/sanitize/.configured: CMakeLists.txt cpp/CMakeLists.txt cpp/tests/CMakeLists.txt | install
	cmake -S . -B build/sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBRICKFIT_BUILD_TESTS=ON -DBRICKFIT_SANITIZE=ON \
	  -DBRICKFIT_BUILD_PYTHON=ON -DPython_EXECUTABLE=$(CURDIR)/$(PY) -Dpybind11_DIR=$$($(PY) -m pybind11 --cmakedir)
	touch $@
test-sanitize: install build/sanitize/.configured
	cmake --build build/sanitize -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:halt_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/scripts/sanitizer.supp:print_suppressions=0 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir build/sanitize --output-on-failure --no-tests=error -j $(JOBS)
	LD_PRELOAD="$(SAN_PRELOAD)" ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:halt_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  $(PY) scripts/pytest_sanitized.py build/sanitize -q $(SAN_TESTS); rc=$$?; \
	  if [ $$rc -eq 5 ]; then echo "error: pytest collected no tests" >&2; fi; exit $$rc

# 10,000 Tracker::update calls in the sanitizer build: LeakSanitizer fails the run on any
# leak ("0 bytes lost" is printed when it finds none). Not part of the tests (about a minute).
leak-check: test-sanitize
	ASAN_OPTIONS=detect_leaks=1:halt_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/scripts/sanitizer.supp:print_suppressions=0 \
	  build/sanitize/cpp/tests/brickfit_leak_check 10000 && echo "LeakSanitizer: 0 bytes lost"

# Coverage-guided fuzzing of the public Python API (atheris, the fuzz extra): tests/fuzz/fuzz_api.py.
# `make fuzz` runs FUZZ_RUNS inputs (default 100,000; about 3 minutes here) or FUZZ_TIME
# seconds, whichever ends first; `make fuzz-smoke` (in .ci/run) 5,000. The corpus grows in
# build/fuzz-corpus (kept between runs); a finding stops the run with its input written to
# build/fuzz-findings/ (replay: python tests/fuzz/fuzz_api.py FILE).
FUZZ_RUNS ?= 100000
FUZZ_TIME ?= 1800
$(VENV)/.fuzz-deps: $(VENV)/.deps pyproject.toml
	reqs=$$($(REQS) fuzz) && eval $(PY) -m pip install -q $$reqs
	touch $@
FUZZ_REPORT ?= bench/results/fuzz.json
FUZZ_SEED   ?= 0
# (seed 0: libFuzzer picks one; the smoke fixes it, so that CI is reproducible)
fuzz: install $(VENV)/.fuzz-deps
	mkdir -p build/fuzz-corpus build/fuzz-findings
	set -o pipefail; $(PY) tests/fuzz/fuzz_api.py -atheris_runs=$(FUZZ_RUNS) -max_total_time=$(FUZZ_TIME) -timeout=30 \
	  -rss_limit_mb=4096 -seed=$(FUZZ_SEED) -artifact_prefix=build/fuzz-findings/ -print_final_stats=1 build/fuzz-corpus 2>&1 \
	  | grep -v "^INFO: Instrumenting" | tee build/fuzz.log | grep -v "^#[0-9]*.*\(NEW\|REDUCE\|pulse\)"
	$(PY) tests/fuzz/summary.py build/fuzz.log build/fuzz-findings $(FUZZ_REPORT)
fuzz-smoke:
	$(MAKE) fuzz FUZZ_RUNS=5000 FUZZ_TIME=300 FUZZ_SEED=1 FUZZ_REPORT=build/fuzz-smoke.json

# pytest exits 5 when it collects no test: that is a failure here, not a pass.
test-python: install
	@$(PY) -m pytest; rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "error: pytest collected no tests" >&2; fi; exit $$rc

test: test-cpp test-python

# Benchmarks (not part of the tests): Google Benchmark microbenchmarks into JSON, and the
# Python experiments (E1-E3, the tracking rate, the peers) with their extras: pip install .[bench]
build/bench/.configured: CMakeLists.txt cpp/CMakeLists.txt bench/cpp/CMakeLists.txt | system
	cmake -S . -B build/bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DBRICKFIT_BUILD_BENCHMARKS=ON
	touch $@
bench-cpp: system build/bench/.configured
	cmake --build build/bench -j $(JOBS)
	mkdir -p bench/results
	build/bench/bench/cpp/brickfit_microbench --benchmark_min_time=0.3 --benchmark_repetitions=3 \
	  --benchmark_report_aggregates_only=true --benchmark_out=bench/results/cpp_microbench.json \
	  --benchmark_out_format=json

$(VENV)/.bench-deps: $(VENV)/.deps pyproject.toml
	reqs=$$($(REQS) bench) && eval $(PY) -m pip install -q $$reqs
	touch $@
bench-python: install $(VENV)/.bench-deps
	$(PY) bench/run_all.py

bench: bench-cpp bench-python

# The optional peer against ViSP's model-based tracker (Debian's libvisp-dev, installed here;
# not part of bench, the tests or the default build): bench/results/visp_peer.json.
bench-visp: system
	dpkg -s libvisp-dev >/dev/null 2>&1 || { apt-get update -qq && apt-get install -y -qq --no-install-recommends libvisp-dev >/dev/null; }
	cmake -S . -B build/visp -G Ninja -DCMAKE_BUILD_TYPE=Release -DBRICKFIT_BUILD_BENCHMARKS=ON -DBRICKFIT_BUILD_VISP_PEER=ON
	cmake --build build/visp -j $(JOBS) --target brickfit_visp_peer
	OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 build/visp/bench/cpp/brickfit_visp_peer --out bench/results/visp_peer.json
	$(PY) bench/report.py

# Regenerates the typed stub of the binding (python/brickfit/_core.pyi) with pybind11-stubgen
# (the dev extra); tests/test_api.py checks it against the module, signatures included.
stubs: install
	reqs=$$($(REQS) dev) && eval $(PY) -m pip install -q $$reqs
	$(VENV)/bin/pybind11-stubgen brickfit._core -o build/stubs
	cp build/stubs/brickfit/_core.pyi python/brickfit/_core.pyi

clean:
	rm -rf build $(VENV) out
