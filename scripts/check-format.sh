#!/usr/bin/env bash
# Fails if any C++ source differs from the project's .clang-format style.
# Fix with: clang-format -i $(find model integrators control planning identification studies tests examples python -name '*.cc' -o -name '*.h')
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
mapfile -t files < <(find model integrators control planning identification studies tests examples python \( -name '*.cc' -o -name '*.h' \) | sort)
clang-format --dry-run --Werror "${files[@]}"
echo "check-format: ${#files[@]} files follow .clang-format"
