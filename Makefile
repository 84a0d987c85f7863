# Thin developer wrapper; ./run.sh and ./test.sh are the supported entry points.
.PHONY: deps build test bench run clean
deps:
	scripts/install-deps
build:
	cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
	cmake --build build -j$$(nproc)
test: build
	cd build && ctest --output-on-failure -j$$(nproc)
bench: build
	build/bench/pdlee_bench --benchmark_min_time=1
run: build
	build/pdlee run scenarios/blade/leading_edge_pd_impact.yaml
clean:
	rm -rf build
