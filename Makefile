# gridscan: the two set-up commands are `make demo` and `make test` (see README.md).
SHELL := /bin/bash
SUITE ?=
BENCH_SUITES := memory sim grid decode

.PHONY: deps deps-bench release demo test bench format clean

deps:
	@scripts/install-deps

deps-bench:
	@scripts/install-deps --bench

release: deps
	cmake --preset release
	cmake --build --preset release

# Builds release and runs the main job on the embedded default rig.
demo: release
	build/release/bin/gridscan demo --out out

# Every test, every label, first under ASan+UBSan, then in release.
test: deps
	set -e; for preset in asan release; do \
	  cmake --preset $$preset; \
	  cmake --build --preset $$preset; \
	  ctest --preset $$preset; \
	done

# make bench [SUITE=name]: writes build/bench/<suite>.json for each suite run.
bench: deps-bench
	cmake --preset bench
	cmake --build --preset bench
	set -e; for suite in $(if $(SUITE),$(SUITE),$(BENCH_SUITES)); do \
	  test -x build/bench-release/bin/bench_$$suite || { echo "make bench: no suite '$$suite' (have: $(BENCH_SUITES))" >&2; exit 2; }; \
	  build/bench-release/bin/bench_$$suite build/bench/$$suite.json; \
	done

format:
	git ls-files '*.cpp' '*.h' | xargs clang-format -i

clean:
	rm -rf build out
