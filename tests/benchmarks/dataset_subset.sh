#!/usr/bin/env bash
# A subset of a dataset as links: the first N views of every category.
# Usage: dataset_subset.sh DATASET OUT N   (OUT/CATEGORY/CATEGORY_I.pcd)
set -euo pipefail
dataset=$1
out=$2
n=$3
for category in "$dataset"/*/; do
  name=$(basename "$category")
  mkdir -p "$out/$name"
  for i in $(seq 0 $((n - 1))); do
    ln -s "$(realpath "$category")/${name}_$i.pcd" "$out/$name/"
  done
done
