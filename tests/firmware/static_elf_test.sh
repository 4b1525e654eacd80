#!/usr/bin/env bash
# The Atom flight image is one 32-bit, statically linked i386 ELF.
set -u
desc="$(file -b "$1")"
echo "$desc"
grep -q "ELF 32-bit LSB executable, Intel 80386" <<<"$desc" || grep -q "ELF 32-bit LSB pie executable, Intel 80386" <<<"$desc" || { echo "FAIL: not a 32-bit i386 ELF"; exit 1; }
grep -q "statically linked" <<<"$desc" || { echo "FAIL: not statically linked"; exit 1; }
echo PASS
