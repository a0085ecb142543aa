# Host build of the r_mini firmware reference and its unit tests (no board needed).
#   make test     build and run test/test_rmini against the shared vectors
CC ?= cc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Werror
SOURCES := rmini_crc16.c rmini_cobs.c rmini_protocol.c rmini_arm.c
BUILD ?= build

.PHONY: test clean
test: $(BUILD)/test_rmini
	$(BUILD)/test_rmini

$(BUILD)/test_rmini: $(SOURCES) $(SOURCES:.c=.h) test/test_rmini.c test/test_vectors.h
	@mkdir -p $(BUILD)
	$(CC) $(CFLAGS) -I. -Itest -o $@ $(SOURCES) test/test_rmini.c -lm

clean:
	rm -rf $(BUILD)
