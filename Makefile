# vinav: set-up and entry points. `make test` on a fresh Debian 12 machine installs, builds and tests.
BUILD_DIR ?= build
JOBS ?= 2
PACKAGES := $(shell grep -v '^\s*\#' config/debian-packages.txt | grep -v '^\s*$$')
SUDO := $(shell [ "$$(id -u)" = "0" ] || echo sudo)
SHARED_DATA ?= $(abspath ../shared/data)

.PHONY: all deps configure build test demo accuracy bench clean

all: build

# Install only what is missing; apt-get update only when something is.
deps:
	@missing=""; for p in $(PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "Installing missing packages:$$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq $$missing; \
	fi

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release -DVINAV_SHARED_DATA=$(SHARED_DATA) > $(BUILD_DIR).configure.log 2>&1 || { cat $(BUILD_DIR).configure.log; exit 1; }

build: configure
	cmake --build $(BUILD_DIR) -j$(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j$(JOBS) -LE "accuracy|bench"

demo: build
	bash eval/cli/demo.sh $(BUILD_DIR) $(SHARED_DATA)

# The accuracy runs and benchmarks are not in the default build (make test does not run them).
accuracy: build
	cmake --build $(BUILD_DIR) --target accuracy_programs -j$(JOBS)
	cd $(BUILD_DIR) && ctest --output-on-failure -L accuracy

bench: build
	cmake --build $(BUILD_DIR) --target bench_programs -j$(JOBS)
	cd $(BUILD_DIR) && ctest --output-on-failure -L bench -V

clean:
	rm -rf $(BUILD_DIR) $(BUILD_DIR).configure.log build-asan
