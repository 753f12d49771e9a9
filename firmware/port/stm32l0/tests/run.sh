#!/bin/sh
# Host test of the STM32L0 port's logic (simulated peripherals; see test_board.c).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
fw=$here/../../..
out=${TMPDIR:-/tmp}/bt_stm32l0_test_board
${CC:-cc} -std=c11 -O1 -g -Wall -Wextra -Werror -Wshadow -Wconversion -Wno-sign-conversion \
    -fsanitize=address,undefined -fno-sanitize-recover=all \
    -DBT_RECORD_MEMORY_BYTES=65536u -DBT_RECORD_PAGE_BYTES=128u \
    -I"$fw/core/include" -I"$here/.." "$here/test_board.c" -o "$out"
"$out"
