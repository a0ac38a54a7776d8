#!/usr/bin/env bash
# The ctest FuzzSeeds.AreTheEncodersOutput: regenerates the binary seed corpora with
# fuzz_make_seeds and compares them with the committed ones (tests/fuzz/corpus/*/seed_*.bin).
# To refresh them after a deliberate wire change: fuzz_make_seeds tests/fuzz/corpus
# Usage: seeds_current.sh MAKE_SEEDS CORPUS_ROOT OUT_DIR
set -euo pipefail
make_seeds=$1 corpus=$2 out=$3
rm -rf "$out"
"$make_seeds" "$out"
status=0
count=0
for made in "$out"/*/seed_*.bin; do
  relative=${made#"$out"/}
  count=$((count + 1))
  if ! cmp -s "$made" "$corpus/$relative"; then
    echo "seeds_current.sh: $corpus/$relative is not what the encoders make now (regenerate: $make_seeds $corpus)"
    status=1
  fi
done
[ "$count" -gt 0 ] || { echo "seeds_current.sh: fuzz_make_seeds wrote nothing"; exit 1; }
echo "seeds_current.sh: $count seeds compared"
exit "$status"
