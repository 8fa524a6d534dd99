#!/usr/bin/env bash
# Regenerates configs/default.yaml from the options' field lists
# (apps/option_fields.h) with a built bundlekit: the checked-in file is what
# `bundlekit config --dump-defaults` prints, and tests/apps/option_fields_test
# fails when the two differ. Usage: scripts/update_default_config.sh [BUILD_DIR]
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$repo/build}
"$build/bundlekit" config --dump-defaults > "$repo/configs/default.yaml.tmp"
mv "$repo/configs/default.yaml.tmp" "$repo/configs/default.yaml"
echo "wrote $repo/configs/default.yaml (rebuild to embed it)"
