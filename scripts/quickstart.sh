#!/usr/bin/env bash
# Quick reproduction on a small embedded default: installs what is missing, builds, generates
# small DS1/DS2/DS3 datasets, trains experiments 1-3 (Table I) and runs the paper's
# validation-loss test on them. Minutes on a laptop. Outputs under out/quickstart/.
# Sizes can be raised: QUICK_SAMPLES=25000 QUICK_REPS=10 QUICK_EPOCHS=10 bash scripts/quickstart.sh
# QUICK_VARIANT=as-coded trains the authors' step instead of the paper's. At the small default
# every run's output stays dead (it predicts no flow; the summary lists such runs): learning
# needs the full size, and even then a quarter of the runs stay dead (src/nn/VARIANTS.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset default >/dev/null
cmake --build --preset default -j "$(nproc)"

samples=${QUICK_SAMPLES:-3000}
reps=${QUICK_REPS:-2}
epochs=${QUICK_EPOCHS:-5}
variant=${QUICK_VARIANT:-paper}
out=out/quickstart
mkdir -p "$out"
efference=build/efference

for ds in ds1 ds2 ds3; do
  n=$samples
  [ "$ds" = ds1 ] || n=$(( samples / 3 > 200 ? samples / 3 : 200 ))
  "$efference" generate "datasets/$ds.toml" --samples "$n" --out "$out/$ds.h5"
done

metrics="$out/metrics.csv"
rm -f "$metrics.tmp"
for exp in 1 2 3; do
  test_ds=ds$exp
  "$efference" train jobs/quickstart.toml --out "$out/exp$exp" --reps "$reps" \
    --set train.experiment=$exp --set train.epochs="$epochs" --set train.variant="\"$variant\"" \
    --set train.phases="[\"$out/ds1.h5\"]" --set train.test="$out/$test_ds.h5"
  if [ ! -f "$metrics.tmp" ]; then head -n 1 "$out/exp$exp/metrics.csv" > "$metrics.tmp"; fi
  tail -n +2 "$out/exp$exp/metrics.csv" >> "$metrics.tmp"
done
mv "$metrics.tmp" "$metrics"

"$efference" analyse "$metrics" --out "$out/analysis"
echo
echo "== summary ($out/analysis/tables/summary.txt)"
cat "$out/analysis/tables/summary.txt"
