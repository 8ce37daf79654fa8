# gridscan: the two set-up commands are `make demo` and `make test` (see README.md).
SHELL := /bin/bash
SUITE ?=
BENCH_SUITES := memory sim grid merge decode camera calib stream scan
RUN_SUITES = $(if $(SUITE),$(SUITE),$(BENCH_SUITES))

.PHONY: deps deps-bench release demo test bench format clean

deps:
	@scripts/install-deps

deps-bench:
	@scripts/install-deps --bench

release: deps
	cmake --preset release
	cmake --build --preset release

# Builds the three programs it runs, then a real 8-view scan through gridscand: gridscan-simcam
# as a GigE Vision camera on loopback, the daemon reaching it through Aravis, the CLI pulling each
# view into out/ (scripts/demo; docs/cli.md "make demo").
demo: deps
	cmake --preset release
	cmake --build --preset release --target gridscan gridscand gridscan-simcam
	scripts/demo --out out

# The layering check first; then every test, every label, under ASan+UBSan, in release, and in
# release without the optional parts (the simulated devices and the hardware backends); last the
# decoder's SIMD target tests of the aarch64 cross build, under qemu-aarch64 (arm64).
test: deps
	scripts/check-layers
	set -e; for preset in asan release minimal arm64; do \
	  cmake --preset $$preset; \
	  cmake --build --preset $$preset; \
	  ctest --preset $$preset; \
	done

# make bench [SUITE=name]: builds only the suites it runs, and writes build/bench/<suite>.json for
# each.
bench:
	@for suite in $(RUN_SUITES); do \
	  case " $(BENCH_SUITES) " in *" $$suite "*) ;; *) echo "make bench: no suite '$$suite' (have: $(BENCH_SUITES))" >&2; exit 2 ;; esac; \
	done
	@scripts/install-deps --bench
	cmake --preset bench
	cmake --build --preset bench --target $(addprefix bench_,$(RUN_SUITES))
	set -e; for suite in $(RUN_SUITES); do \
	  build/bench-release/bin/bench_$$suite build/bench/$$suite.json; \
	done

format:
	git ls-files '*.cpp' '*.h' | xargs clang-format -i

clean:
	rm -rf build out
