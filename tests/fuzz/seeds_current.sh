#!/usr/bin/env bash
# The ctest FuzzSeeds.AreTheEncodersOutput: regenerates the binary seed corpora with
# fuzz_make_seeds into a temporary folder of its own and compares them with the committed ones
# (tests/fuzz/corpus/*/seed_*.bin). To refresh them after a deliberate wire change:
# fuzz_make_seeds tests/fuzz/corpus
# Usage: seeds_current.sh CORPUS_ROOT [EMULATOR...] MAKE_SEEDS
set -euo pipefail
corpus=$1
shift
make_seeds=("$@")
[ -d "$corpus" ] || { echo "seeds_current.sh: no corpus folder $corpus"; exit 1; }
out=$(mktemp -d /tmp/teleloco-seeds.XXXXXX)
trap 'rm -rf "$out"' EXIT
"${make_seeds[@]}" "$out"
status=0
count=0
for made in "$out"/*/seed_*.bin; do
  [ -f "$made" ] || continue
  relative=${made#"$out"/}
  count=$((count + 1))
  if ! cmp -s "$made" "$corpus/$relative"; then
    echo "seeds_current.sh: $corpus/$relative is not what the encoders make now (regenerate: ${make_seeds[*]} $corpus)"
    status=1
  fi
done
[ "$count" -gt 0 ] || { echo "seeds_current.sh: ${make_seeds[*]} wrote nothing"; exit 1; }
echo "seeds_current.sh: $count seeds compared"
exit "$status"
