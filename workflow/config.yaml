# The default grid (README.md, "Sweeps"): 20 random structures, each with an orbit mission,
# at three scanner noise scales. Its merged table and figures are committed in study/.
#   snakemake -s workflow/Snakefile --configfile workflow/config.yaml --cores 2
out: sweep/default          # cells, databases and logs (relative to the working directory)
merged: study               # table.csv, by-range.csv, by-class.csv, report.md, figures
title: "pipescan study: 20 random structures, three noise scales"
structures:
  seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
scans: 30                   # scans of each orbit (the whole lap); 0 or null: all
seeds: [1]                  # the mission's and the recognition's seed
noise_scale: [0.5, 1.0, 2.0]
deskew: [none]              # none, navigation, truth
database: [ideal]           # ideal, scanner, crops, scanner-crops (views cut like crops)
descriptor: [all]           # cvfh, ourcvfh, all
association: [ijcbb]        # ijcbb, icnn, truth
setup: [paper]              # paper, improved (improved calibrates P(Z|X) in every cell: slow)
threads: {cell: 1, database: 2, confusion: 2}
mem_mb: {cell: 1000, database: 2000, confusion: 2000, structure: 200, merge: 200}
runtime_min: {cell: 30, database: 30, confusion: 30, structure: 5, merge: 5}
