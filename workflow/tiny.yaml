# The tiny grid: 4 cells (2 structures x 2 noise scales, 6 scans each), run by
# scripts/sweep-check.sh locally and through a single-node Slurm, whose merged tables must
# be the same bytes.
out: sweep/tiny
title: "pipescan tiny grid"
structures:
  seeds: [3, 4]
  objects: 5
scans: 6
seeds: [1]
noise_scale: [1.0, 2.0]
deskew: [none]
database: [ideal]
descriptor: [all]
association: [ijcbb]
setup: [paper]
threads: {cell: 1, database: 2, confusion: 2}
mem_mb: {cell: 1000, database: 2000, confusion: 2000, structure: 200, merge: 200}
runtime_min: {cell: 20, database: 20, confusion: 20, structure: 5, merge: 5}
