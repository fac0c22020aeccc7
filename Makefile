# The two commands a newcomer runs (see README.md):
#   make demo   installs what is missing, builds, and runs the main job on the built-in example
#   make test   installs what is missing and runs every test (Rust with and without GTSAM, C++)
CARGO ?= cargo
CMAKE ?= cmake
JOBS ?= 2
BUILD_DIR ?= build
DEMO_DIR ?= clamp-demo
PREFIX ?= /usr/local

# GPMP2's WAM example (reference/gpmp2_datasets.md): start and goal of the 7-dof WAM arm.
WAM_START := -0.8,-1.70,1.64,1.29,1.1,-0.106,2.2
WAM_GOAL := 0,0.94,0,1.6,0,-0.919,1.55

.PHONY: all deps build demo test test-rust test-rust-nogtsam test-cpp cpp install-cpp clean

all: build

deps:
	bash scripts/install-deps.sh

build: deps
	$(CARGO) build --release --locked

# CLAMP's box-closing reproduction (reference/gpmp2_datasets.md): the new end-effector start and
# the JACO2 configuration GPMP2/CLAMP initialise from (first joint negated into the model's
# convention).
BOX_START := 0.2054,-0.4722,0.2625
JACO2_SEED := -1.24,2.70,5.26,-1.10,-0.09,-1.83

demo: build
	mkdir -p $(DEMO_DIR)
	./target/release/clamp learn data/box_closing --align none --dt 0.16 --out $(DEMO_DIR)/box_closing.skill.json
	./target/release/clamp prior $(DEMO_DIR)/box_closing.skill.json --plot $(DEMO_DIR)/box_closing-prior.png
	./target/release/clamp reproduce --skill $(DEMO_DIR)/box_closing.skill.json --robot jaco2 \
	  --start-pos=$(BOX_START) --seed-conf=$(JACO2_SEED) \
	  --out $(DEMO_DIR)/box_closing-jaco2.csv --report $(DEMO_DIR)/box_closing-jaco2.json \
	  --plot $(DEMO_DIR)/box_closing-jaco2.png
	./target/release/clamp reproduce --skill $(DEMO_DIR)/box_closing.skill.json --robot jaco2 \
	  --start-pos=$(BOX_START) --seed-conf=$(JACO2_SEED) --scene data/scenes/box_closing_obstacle.json \
	  --out $(DEMO_DIR)/box_closing-jaco2-obstacle.csv --report $(DEMO_DIR)/box_closing-jaco2-obstacle.json \
	  --plot $(DEMO_DIR)/box_closing-jaco2-obstacle.png
	./target/release/clamp plan --start-conf=$(WAM_START) --goal-conf=$(WAM_GOAL) \
	  --total-time 2 --steps 10 --out $(DEMO_DIR)/wam-free-space.csv \
	  --report $(DEMO_DIR)/wam-free-space.json
	@echo "demo: outputs in $(DEMO_DIR)/ (skill, prior figure, JACO2 reproductions and their figures without and with the obstacle, WAM plan)"

test: deps test-rust test-rust-nogtsam test-cpp

test-rust:
	$(CARGO) test --locked

test-rust-nogtsam:
	$(CARGO) test --locked --no-default-features

cpp:
	$(CMAKE) -S cpp -B $(BUILD_DIR)/cpp -DCMAKE_BUILD_TYPE=Release
	$(CMAKE) --build $(BUILD_DIR)/cpp -j $(JOBS)

test-cpp: cpp
	ctest --test-dir $(BUILD_DIR)/cpp --output-on-failure

install-cpp: cpp
	$(CMAKE) --install $(BUILD_DIR)/cpp --prefix $(PREFIX)

clean:
	$(CARGO) clean
	rm -rf $(BUILD_DIR) $(DEMO_DIR)
